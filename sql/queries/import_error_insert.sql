-- import_error_insert.sql - one rejected input (ingest_record_error, src/ingest/ingest_c3d.c):
-- ?1 file, ?2 byte offset, ?3 line, ?4 field (NULL when not known), ?5 the one-line message
-- that was printed, ?6 the time, ?7 the category (schema/019_import_error_category.sql).
INSERT INTO import_error(file, offset, line, field, message, time, category) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7);
