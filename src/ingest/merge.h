/* merge.h - combining shard databases into one (`pitchlab merge A.db B.db ... --into C.db`).
 *
 * A cohort too large for one machine is imported and computed as shards (shard.h), one
 * database each; merging copies every row of a shard into the target, table by table in
 * foreign-key order, giving rows new ids where the target's are taken and rewriting every
 * reference (declared foreign keys, and extra_value's (entity, entity_id)) to match.
 *
 * A row is the same as a target row when its natural key matches: the table's first UNIQUE
 * constraint (pitcher.code, trial.path, marker (trial_id, idx), ...), its primary key when
 * that is not a bare row id (cycle (trial_id, point), ...), or else all its columns.  A row
 * that matches and is equal in every column is not copied again, so merging a shard twice
 * changes nothing; one that matches but differs in any column is a conflict, and the whole
 * merge of that shard is rolled back with a message naming the table, the key and the
 * column.  Results that belong to the whole cohort, not to a shard (the fit tables and
 * meta), are not merged: fit the merged database.  Tables a shard has and the target lacks
 * (`pitchlab import table`) are created in the target first. */
#ifndef PITCHLAB_MERGE_H
#define PITCHLAB_MERGE_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"

typedef struct ingest_merge_stats {
    size_t tables;   /* tables merged */
    size_t copied;   /* rows inserted into the target */
    size_t matched;  /* rows already in the target, equal, not copied again */
} ingest_merge_stats;

/* Merges the pitchlab database at src_path into the open database `into`, in one
 * transaction.  The shard must be a pitchlab database at the same schema version as the
 * target (PL_ENOTDB otherwise; open it with this pitchlab once to migrate it); the shard
 * file is only read.  Returns PL_OK, or PL_EDATA (nothing of this shard kept) on a
 * conflicting duplicate, PL_EDB on a database error. */
int ingest_merge_database(sqlite3 *into, const char *src_path, ingest_merge_stats *st, pl_err *err)
    __attribute__((warn_unused_result));

#endif
