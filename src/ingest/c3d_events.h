/* c3d_events.h - computed pitch events back into the lab's C3D file (`pitchlab c3d
 * write-events`), so Vicon Nexus and Visual3D show them beside the file's own events. */
#ifndef PITCHLAB_C3D_EVENTS_H
#define PITCHLAB_C3D_EVENTS_H
#include <sqlite3.h>
#include <stddef.h>

#include "base/err.h"

/* Writes to out_path (atomically) a copy of trial_id's C3D file (its stored path) holding, in
 * the EVENT group and the header's event block, the file's own events and the trial's
 * computed events: FC as "Foot Strike" with context the lead side ("Left" for a right-hander,
 * "Right" for a left-hander), MER as "MER", BR as "Ball Release" and MIR as "MIR" with
 * context "General", each with a description starting "pitchlab:", at time (first_frame +
 * frame - 1) / point rate, the C3D convention of frame 1 at time 0.  *n_written receives the
 * number of computed events written.  PL_ENOTFOUND for an unknown trial, PL_EDATA when it has
 * no computed events, PL_EUNSUPPORTED when it did not come from a C3D file, PL_EIO when the
 * file cannot be read or the copy written.  c3d_events.c says what the copy carries over. */
int ingest_c3d_events_write(sqlite3 *db, long long trial_id, const char *out_path, size_t *n_written, pl_err *err)
    __attribute__((warn_unused_result));

#endif
