/* cmd_c3d.c - `pitchlab c3d dump FILE [--json]`: what the C3D reader decoded from one file;
 * `pitchlab c3d write-events --trial ID --out FILE`: the trial's C3D with its computed events. */
#include <string.h>
#include <sys/stat.h>

#include "c3d.h"
#include "c3d_dump.h"
#include "ingest/c3d_events.h"
#include "cmd/cli.h"
#include "base/db.h"

int cmd_c3d(cmd_cli_ctx *ctx, int argc, char **argv, pl_err *err)
{
    if (argc < 2) {
        fputs(cmd_cli_find("c3d")->usage, ctx->out);
        return PL_EUSAGE;
    }
    if (!strcmp(argv[1], "write-events")) {
        const char *trial = NULL, *outpath = NULL;
        if (cmd_cli_take_value(&argc, argv, "--trial", &trial, err) < 0 ||
            cmd_cli_take_value(&argc, argv, "--out", &outpath, err) < 0)
            return PL_EUSAGE;
        int rc = cmd_cli_no_more_options(argc, argv, "c3d", err);
        if (rc)
            return rc;
        if (argc != 2 || !trial || !outpath)
            return pl_fail(err, PL_EUSAGE, "c3d write-events takes --trial ID --out FILE.c3d (see: pitchlab help c3d)");
        long long id;
        if ((rc = cmd_cli_parse_id("--trial", trial, &id, err)))
            return rc;
        sqlite3 *db;
        if ((rc = db_open(db_default_path(ctx->db_path), 0, &db, err)))
            return rc;
        size_t n = 0;
        rc = ingest_c3d_events_write(db, id, outpath, &n, err);
        db_close(db);
        if (!rc)
            fprintf(ctx->out, "%s: %zu pitch events written\n", outpath, n);
        return rc;
    }
    int json = cmd_cli_take_flag(&argc, argv, "--json");
    int rc = cmd_cli_no_more_options(argc, argv, "c3d", err);
    if (rc)
        return rc;
    cmd_cli_end_options(&argc, argv);
    if (strcmp(argv[1], "dump") != 0 || argc != 3)
        return pl_fail(err, PL_EUSAGE, "c3d takes `dump FILE [--json]` or `write-events --trial ID --out FILE` (see: pitchlab help c3d)");
    const char *path = argv[2];
    c3d_file *f;
    c3d_error cerr;
    if (c3d_open_path(path, NULL, &f, &cerr) != C3D_OK) {
        int code = cerr.code == C3D_E_TRUNCATED     ? PL_ETRUNCATED
                   : cerr.code == C3D_E_UNSUPPORTED ? PL_EUNSUPPORTED
                   : cerr.code == C3D_E_IO          ? PL_EIO
                   : cerr.code == C3D_E_NOMEM || cerr.code == C3D_E_LIMIT ? PL_ENOMEM
                                                    : PL_EMALFORMED;
        if (cerr.offset != C3D_NO_OFFSET)
            return pl_fail(err, code, "%s: offset %llu: %s", path, (unsigned long long)cerr.offset, cerr.message);
        return pl_fail(err, code, "%s: %s", path, cerr.message);
    }
    struct stat sb;
    c3d_dump_options opt = {.file = path, .file_bytes = stat(path, &sb) == 0 ? (uint64_t)sb.st_size : 0};
    rc = json ? c3d_dump_json(ctx->out, f, &opt) : c3d_dump_summary(ctx->out, f);
    c3d_close(f);
    return rc == C3D_OK ? PL_OK : pl_fail(err, PL_EIO, "%s: writing the dump failed", path);
}
