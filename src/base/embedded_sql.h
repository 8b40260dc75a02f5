/* embedded_sql.h - the .sql files of schema/, sql/ and reports/, compiled into the binary.
 *
 * The Makefile generates the table from the files at build time, so the binary needs no
 * installed data files.  Names are paths relative to the top of the tree, in sorted order
 * within each folder (schema/001_core.sql before schema/002_...). */
#ifndef PITCHLAB_EMBEDDED_SQL_H
#define PITCHLAB_EMBEDDED_SQL_H
#include <stddef.h>

struct embedded_sql {
    const char *name;   /* e.g. "schema/001_core.sql" */
    const char *text;   /* the whole file, NUL-terminated */
};

extern const struct embedded_sql embedded_sql_files[];
extern const size_t embedded_sql_count;

#endif
