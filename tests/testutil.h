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

#endif
