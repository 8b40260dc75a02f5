/* testutil.h - helpers shared by the cmocka test programs.
 *
 * Tests run from the top of the tree.  Data in ../shared is found through $PITCHLAB_SHARED
 * (default "../shared"); a test that needs it and does not find it skips with a message
 * naming the path, so a fresh clone without ../shared still passes. */
#ifndef PITCHLAB_TESTUTIL_H
#define PITCHLAB_TESTUTIL_H
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

static inline const char *tu_shared_dir(void)
{
    const char *s = getenv("PITCHLAB_SHARED");
    return s && *s ? s : "../shared";
}

/* Writes "<shared>/<rel>" into buf and returns 1 when it exists, else 0. */
static inline int tu_shared_path(char *buf, size_t n, const char *rel)
{
    struct stat st;
    snprintf(buf, n, "%s/%s", tu_shared_dir(), rel);
    return stat(buf, &st) == 0;
}

/* Inside a cmocka test: skip with a clear message when ../shared/<rel> is missing. */
#define TU_REQUIRE_SHARED(buf, rel)                                                     \
    do {                                                                                \
        if (!tu_shared_path((buf), sizeof(buf), (rel))) {                               \
            fprintf(stderr, "SKIP: %s not found (set PITCHLAB_SHARED to the shared "    \
                            "folder)\n", (buf));                                        \
            skip();                                                                     \
        }                                                                               \
    } while (0)

/* The whole file at path, NUL-terminated, in a malloc'd buffer (*len its size when len is
 * not NULL), or NULL when it cannot be read. */
static inline char *tu_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *s = NULL;
    long n = -1;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0)
        s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    fclose(f);
    if (s) {
        s[n] = '\0';
        if (len)
            *len = (size_t)n;
    }
    return s;
}

/* A new scratch folder /tmp/pitchlab_<tag>_XXXXXX into buf (returns 0), removed again with
 * tu_rmtree. */
static inline int tu_mkdtemp(char *buf, size_t n, const char *tag)
{
    snprintf(buf, n, "/tmp/pitchlab_%s_XXXXXX", tag);
    return mkdtemp(buf) ? 0 : -1;
}

static inline int tu_rmtree(const char *dir)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

#ifdef cJSON__h
/* The JSON document at path (free with cJSON_Delete), or NULL. */
static inline cJSON *tu_read_json(const char *path)
{
    char *s = tu_read_file(path, NULL);
    cJSON *j = s ? cJSON_Parse(s) : NULL;
    free(s);
    return j;
}
#endif

#endif
