/* bench_import.c - `make bench`, import part (import throughput).
 *
 * Over the shared C3D corpus and a generated batch of 2,000 trials, measured in one run with
 * the page cache warm for all of them:
 *   cat      reading the bytes with cat(1) into /dev/null (the floor of this machine);
 *   parse    reading + decoding every file with the C3D reader, one thread;
 *   import   `pitchlab import c3d` into a fresh database (parallel parsing, one writer);
 *   blob     inserting the same number of bytes as plain BLOBs in one transaction (the
 *            floor of the database).
 * Prints MB/s of each (best of three interleaved runs) and the ratios parse/cat and
 * import/blob against the targets.
 *
 * Memory: `pitchlab import c3d` of batches of large trials (42 markers at 250 Hz for 40 s and
 * 6 plate channels at 1 kHz, 7.7 MB each) in a child process, whose peak resident set
 * (getrusage of the child) is printed per MB imported and against the stated budget
 * (README, "Memory"): it must not grow with the number of files. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "c3d.h"
#include "c3d_write.h"
#include "base/db.h"
#include "ingest/ingest.h"
#include "base/progress.h"

typedef struct file_list {
    char **path;
    size_t n, cap;
    unsigned long long bytes;
} file_list;

static void add_file(file_list *l, const char *p, unsigned long long size)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 256;
        l->path = realloc(l->path, l->cap * sizeof *l->path);
        if (!l->path)
            exit(1);
    }
    l->path[l->n++] = strdup(p);
    l->bytes += size;
}

static void walk(file_list *l, const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char p[4400];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat sb;
        if (stat(p, &sb) != 0)
            continue;
        size_t n = strlen(e->d_name);
        if (S_ISDIR(sb.st_mode))
            walk(l, p);
        else if (n > 4 && strcasecmp(e->d_name + n - 4, ".c3d") == 0 && sb.st_size > 0)
            add_file(l, p, (unsigned long long)sb.st_size);
    }
    closedir(d);
}

/* A pitching-sized trial: 42 markers at 250 Hz for 1.6 s (nf = 400 frames; more for the
 * memory figures), 6 force-plate channels at 1 kHz. */
static int generate_frames(const char *dir, int n, int nf)
{
    enum { NP = 42, SPF = 4, NA = 6 };
    const int NF = nf;
    float *pts = malloc((size_t)NF * NP * 4 * sizeof *pts), *an = malloc((size_t)NF * SPF * NA * sizeof *an);
    if (!pts || !an)
        return -1;
    static char names[NP][8];
    static const char *labels[NP];
    for (int p = 0; p < NP; p++) {
        snprintf(names[p], sizeof names[p], "M%02d", p);
        labels[p] = names[p];
    }
    static const char *const alabels[NA] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    mkdir(dir, 0777);
    for (int t = 0; t < n; t++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/gen%05d.c3d", dir, t);
        struct stat sb;
        if (stat(path, &sb) == 0)
            continue; /* kept from an earlier run */
        for (int f = 0; f < NF; f++)
            for (int p = 0; p < NP; p++) {
                float *o = &pts[(f * NP + p) * 4];
                o[0] = (float)(1000 * sin(0.01 * f + p + t));
                o[1] = (float)(800 * cos(0.013 * f + p));
                o[2] = (float)(1200 + 300 * sin(0.02 * f + t));
                o[3] = 0.5f;
            }
        for (int k = 0; k < NF * SPF * NA; k++)
            an[k] = (float)(k % 997) * 0.1f;
        c3dw_trial tr = {.point_rate = 250, .n_frames = NF, .n_points = NP, .point_labels = labels,
                         .points = pts, .n_analog = NA, .analog_samples = SPF, .analog_labels = alabels,
                         .analog = an};
        c3dw_error e;
        if (c3dw_write_file(&tr, path, 0, &e) != 0) {
            fprintf(stderr, "bench: %s: %s\n", path, e.message);
            free(pts);
            free(an);
            return -1;
        }
    }
    free(pts);
    free(an);
    return 0;
}

static int generate(const char *dir, int n) { return generate_frames(dir, n, 400); }

static double mbs(unsigned long long bytes, double s) { return s > 0 ? (double)bytes / 1e6 / s : 0; }

static double time_cat(const file_list *l)
{
    /* cat with many arguments at once, in chunks so the command line stays short. */
    double t0 = progress_now();
    for (size_t i = 0; i < l->n;) {
        char cmd[65536];
        size_t len = (size_t)snprintf(cmd, sizeof cmd, "cat");
        for (; i < l->n && len + strlen(l->path[i]) + 4 < sizeof cmd - 16; i++)
            len += (size_t)snprintf(cmd + len, sizeof cmd - len, " '%s'", l->path[i]);
        snprintf(cmd + len, sizeof cmd - len, " > /dev/null");
        if (system(cmd) != 0)
            fprintf(stderr, "bench: cat failed\n");
    }
    return progress_now() - t0;
}

static double time_parse(const file_list *l)
{
    double t0 = progress_now();
    for (size_t i = 0; i < l->n; i++) {
        c3d_file *f;
        c3d_error e;
        if (c3d_open_path(l->path[i], NULL, &f, &e) == C3D_OK)
            c3d_close(f);
    }
    return progress_now() - t0;
}

static double time_import(const char *dbpath, char *dir)
{
    unlink(dbpath);
    sqlite3 *db;
    pl_err err;
    if (db_open(dbpath, DB_OPEN_CREATE, &db, &err) != PL_OK) {
        fprintf(stderr, "bench: %s\n", err.msg);
        exit(1);
    }
    FILE *devnull = fopen("/dev/null", "w");
    ingest_options o = {.msg = devnull};
    ingest_stats st;
    char *paths[] = {dir};
    double t0 = progress_now();
    int rc = ingest_c3d(db, paths, 1, &o, &st, &err);
    if (rc != PL_OK && rc != PL_EPARTIAL)
        fprintf(stderr, "bench: import: %s\n", err.msg);
    db_close(db); /* the final WAL checkpoint is part of the work, for both figures */
    double dt = progress_now() - t0;
    fclose(devnull);
    return dt;
}

static double time_blob(const char *dbpath, const file_list *l)
{
    unlink(dbpath);
    sqlite3 *db;
    pl_err err;
    if (db_open(dbpath, DB_OPEN_CREATE, &db, &err) != PL_OK)
        exit(1);
    if (db_exec(db, "CREATE TABLE blob_floor(id INTEGER PRIMARY KEY, data BLOB)", "bench", &err))
        exit(1);
    size_t max = 0;
    for (size_t i = 0; i < l->n; i++) {
        struct stat sb;
        if (stat(l->path[i], &sb) == 0 && (size_t)sb.st_size > max)
            max = (size_t)sb.st_size;
    }
    unsigned char *buf = malloc(max ? max : 1);
    sqlite3_stmt *st;
    if (!buf || db_prepare(db, "INSERT INTO blob_floor(data) VALUES (?1)", &st, &err))
        exit(1);
    double t0 = progress_now();
    if (db_begin(db, &err))
        exit(1);
    for (size_t i = 0; i < l->n; i++) {
        FILE *f = fopen(l->path[i], "rb");
        size_t n = f ? fread(buf, 1, max, f) : 0;
        if (f)
            fclose(f);
        sqlite3_bind_blob(st, 1, buf, (int)n, SQLITE_STATIC);
        sqlite3_step(st);
        sqlite3_reset(st);
    }
    if (db_commit(db, &err))
        exit(1);
    sqlite3_finalize(st);
    db_close(db);
    double dt = progress_now() - t0;
    free(buf);
    return dt;
}

#define BENCH_REPEATS 3

static double min2(double a, double b) { return a < b ? a : b; }

/* Each figure is the best of BENCH_REPEATS runs, interleaved, so that disk and page-cache
 * noise (which dominates single runs of the two database figures) hits all of them alike. */
static void report(const char *name, file_list *l, char *dir, const char *dbpath)
{
    time_cat(l); /* warm the page cache for everyone */
    double cat = 1e30, parse = 1e30, import = 1e30, blob = 1e30;
    for (int r = 0; r < BENCH_REPEATS; r++) {
        cat = min2(cat, time_cat(l));
        parse = min2(parse, time_parse(l));
        import = min2(import, time_import(dbpath, dir));
        blob = min2(blob, time_blob(dbpath, l));
    }
    unlink(dbpath);
    printf("%s: %zu files, %.1f MB\n", name, l->n, (double)l->bytes / 1e6);
    printf("  cat     %8.1f MB/s   (floor of the machine)\n", mbs(l->bytes, cat));
    printf("  parse   %8.1f MB/s   = %5.1f %% of cat     (target >= 25 %%)\n", mbs(l->bytes, parse),
           100 * cat / parse);
    printf("  import  %8.1f MB/s   = %5.1f %% of blob    (target >= 50 %%)\n", mbs(l->bytes, import),
           100 * blob / import);
    printf("  blob    %8.1f MB/s   (floor of the database: same bytes as plain BLOBs, one transaction)\n",
           mbs(l->bytes, blob));
}

/* Peak resident set (bytes) of a child process importing the npaths paths into a fresh
 * database at dbpath; *bytes receives the bytes of C3D read. */
static double import_peak_rss(const char *dbpath, char **paths, int npaths, unsigned long long *bytes)
{
    int fds[2];
    if (pipe(fds) != 0)
        return -1;
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        close(fds[0]);
#ifdef __GLIBC__
        mallopt(M_MMAP_THRESHOLD, 4 * 1024 * 1024); /* as pitchlab's main() does */
        mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
#endif
        unlink(dbpath);
        sqlite3 *db;
        pl_err err;
        if (db_open(dbpath, DB_OPEN_CREATE, &db, &err) != PL_OK)
            _exit(1);
        FILE *devnull = fopen("/dev/null", "w");
        ingest_options o = {.msg = devnull};
        ingest_stats st;
        int rc = ingest_c3d(db, paths, npaths, &o, &st, &err);
        db_close(db);
        unsigned long long b = st.bytes;
        if (write(fds[1], &b, sizeof b) != (ssize_t)sizeof b)
            _exit(1);
        _exit(rc == PL_OK ? 0 : 1);
    }
    close(fds[1]);
    unsigned long long b = 0;
    if (read(fds[0], &b, sizeof b) != (ssize_t)sizeof b)
        b = 0;
    close(fds[0]);
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return -1;
    *bytes = b;
    return (double)ru.ru_maxrss * 1024.0; /* Linux reports kilobytes */
}

/* Two halves of 24 large trials each: importing one half, then both, must reach the same
 * peak, since the window (INGEST_WINDOW_PER_JOB files per worker, INGEST_WINDOW_BYTES) and
 * not the number of files sets it; 24 files are well past the time the window fills. */
#define BENCH_LARGE_HALF 24
static void report_memory(const char *work, const char *dbpath)
{
    char a[2100], b[2100];
    snprintf(a, sizeof a, "%s/large/a", work);
    snprintf(b, sizeof b, "%s/large/b", work);
    char top[2100];
    snprintf(top, sizeof top, "%s/large", work);
    mkdir(top, 0777);
    if (generate_frames(a, BENCH_LARGE_HALF, 10000) != 0 || generate_frames(b, BENCH_LARGE_HALF, 10000) != 0)
        return;
    char *one[] = {a}, *both[] = {a, b};
    double first_peak = 0;
    for (int k = 0; k < 2; k++) {
        unsigned long long bytes = 0;
        double peak = import_peak_rss(dbpath, k ? both : one, k ? 2 : 1, &bytes);
        unlink(dbpath);
        if (peak < 0 || bytes == 0) {
            printf("memory: the import of %s failed\n", top);
            return;
        }
        int files = BENCH_LARGE_HALF * (k + 1);
        double file_mb = (double)bytes / files / 1e6;
        printf("memory: %d files of %.1f MB (%.0f MB): peak RSS %.0f MB = %.2f MB per MB imported, %.1f x one file\n",
               files, file_mb, (double)bytes / 1e6, peak / 1e6, peak / (double)bytes, peak / 1e6 / file_mb);
        if (k == 0)
            first_peak = peak;
        else
            printf("  %d -> %d files: peak x %.2f (target <= 1.1: the window, not the number of files, sets it)\n",
                   BENCH_LARGE_HALF, files, peak / first_peak);
    }
}

int main(int argc, char **argv)
{
    const char *shared = getenv("PITCHLAB_SHARED");
    char corpus[4096];
    snprintf(corpus, sizeof corpus, "%s/data/c3d", shared && *shared ? shared : "../shared");
    const char *work = argc > 1 ? argv[1] : "build/bench";
    mkdir(work, 0777);
    char gen[2048], dbpath[2048];
    snprintf(gen, sizeof gen, "%s/generated", work);
    snprintf(dbpath, sizeof dbpath, "%s/bench.db", work);

    if (argc > 2 && !strcmp(argv[2], "memory")) { /* bench_import DIR memory: that part alone */
        report_memory(work, dbpath);
        return 0;
    }
    file_list a = {0};
    walk(&a, corpus);
    if (a.n)
        report("shared corpus", &a, corpus, dbpath);
    else
        printf("shared corpus: %s not found, skipped\n", corpus);

    if (generate(gen, 2000) != 0)
        return 1;
    file_list b = {0};
    walk(&b, gen);
    report("generated batch", &b, gen, dbpath);
    report_memory(work, dbpath);
    return 0;
}
