-- check_import_errors.sql - what `pitchlab check` lists of table import_error: per category
-- (schema/019_import_error_category.sql; NULL for old rows whose message does not tell), in a
-- fixed order, the number of rows and the latest five (file and message), newest first.
-- Columns: category, rows in the category, rank within it (1 = newest), file, message.
WITH e AS (
    SELECT coalesce(category, '') AS cat, file, message,
           count(*) OVER (PARTITION BY coalesce(category, '')) AS n,
           row_number() OVER (PARTITION BY coalesce(category, '') ORDER BY id DESC) AS k
      FROM import_error
)
SELECT cat, n, k, file, message FROM e WHERE k <= 5
 ORDER BY CASE cat WHEN 'damaged' THEN 1 WHEN 'format' THEN 2 WHEN 'io' THEN 3 WHEN 'metadata' THEN 4
                   WHEN 'csv' THEN 5 WHEN 'duplicate' THEN 6 ELSE 7 END, cat, k;
