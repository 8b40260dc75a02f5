-- 019_import_error_category.sql - every import_error row says what kind of refusal it is,
-- so a lab can tell a damaged copy from a wrong file, a full disk or a typo in a CSV
-- (`pitchlab check` lists the errors by category).
--
-- Applied once by db.c when PRAGMA user_version < 19.
--
-- import_error.category, one of (set by ingest_record_error, src/ingest/ingest_c3d.c, for every
-- row; src/ingest/ingest.h names them INGEST_ERR_*):
--   'damaged'    data lost: a C3D file refused because data it declares is missing (a cut
--                copy, lost labels; `--accept-damaged` imports what is complete), a C3D file
--                that ends before its header or parameters, a TRC file cut inside its rows.
--   'format'     not a C3D or TRC file, or one pitchlab does not read: a bad key or processor
--                byte, contradictory structure, a size beyond the reader's caps, an unknown
--                length unit, a TRC header or value the reader refuses.
--   'io'         the system refused: a file that cannot be opened or read (or is not a
--                regular file, or was shortened by another process while it was read), a
--                database write that failed (a full disk, `ulimit -f`), memory that could not
--                be had.
--   'metadata'   what a trial is, as the lab gave it: a file name that does not match
--                `--name-pattern` or whose fields are refused, and the rows of a trials CSV
--                (a missing file, pitch_type, kind, pitch_number, session date; a trials CSV
--                without a `file` column).
--   'csv'        a CSV that cannot be read as CSV (quoting, encoding, a ragged row, a number
--                that is not one, in any CSV), and a refused value of a subjects, marker-map
--                or table CSV (an implausible height, a column without a unit, a date that is
--                not one), at its line and column.
--   'duplicate'  the same key twice in one CSV (a pitcher, a file), at the later line, naming
--                the earlier one.
--   NULL         a row recorded before this migration whose message does not tell (the
--                backfill below sets the category where the message's words do).
ALTER TABLE import_error ADD COLUMN category TEXT;

-- Backfill, most specific words first; each statement leaves categorised rows alone.
UPDATE import_error SET category = 'damaged'
 WHERE category IS NULL AND (message LIKE '%damaged, data lost:%' OR message LIKE 'offset %: file ends %'
        OR message LIKE 'offset %: file has % bytes, less than the 512-byte header%');
UPDATE import_error SET category = 'metadata' WHERE category IS NULL AND message LIKE 'metadata: %';
UPDATE import_error SET category = 'duplicate' WHERE category IS NULL AND message LIKE '%:%: % is already on line %';
UPDATE import_error SET category = 'io'
 WHERE category IS NULL AND (message LIKE 'cannot open: %' OR message = 'not a regular file'
        OR message LIKE 'cannot read %' OR message = 'out of memory while converting the trial');
UPDATE import_error SET category = 'format'
 WHERE category IS NULL AND (message LIKE 'offset %: %' OR message LIKE 'size % is not that of a motion trial'
        OR message LIKE 'POINT:UNITS % is not a length unit pitchlab knows' OR message LIKE 'line %, column %: %'
        OR message LIKE 'line 3: Units % is not a length unit pitchlab knows');

CREATE INDEX import_error_category ON import_error(category);
