/* c3d_cut.c - makes a fuzzing seed of a C3D file: its header and parameter section whole,
 * and only the first few frames of its data (`make fuzz` seeds the two C3D harnesses with
 * the shared files this way).
 *
 *   c3d_cut FRAMES BYTES IN OUT
 *
 * A mutation of a seed mostly lands in the header and the parameters, where the reader's
 * branches are; frames past the first few are decoded by the same loop as the first ones,
 * so a seed of a whole file (or of its first 32 KiB, mostly data) spent an execution's time
 * decoding frames that add no coverage.  The seed keeps at most FRAMES frames and BYTES
 * bytes, and the header's last-frame word is set to the frames kept, so the seed is a
 * consistent file rather than a truncated one (mutations make truncated ones).  A file
 * whose parameters alone pass BYTES is skipped (exit 0, nothing written, a note on stderr:
 * it cannot be a seed within the harness's bound); one the reader refuses is cut at BYTES
 * as it is, since a refusal is a path worth starting from too.  Exit 1 on an I/O error. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "c3d.h"

static int write_all(const char *path, const unsigned char *p, size_t n)
{
    FILE *o = fopen(path, "wb");
    if (!o) {
        perror(path);
        return 1;
    }
    int bad = fwrite(p, 1, n, o) != n;
    bad |= fclose(o) != 0;
    if (bad)
        perror(path);
    return bad;
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: c3d_cut FRAMES BYTES IN OUT\n");
        return 2;
    }
    size_t max_frames = strtoul(argv[1], NULL, 10), max_bytes = strtoul(argv[2], NULL, 10);
    FILE *in = fopen(argv[3], "rb");
    if (!in) {
        perror(argv[3]);
        return 1;
    }
    size_t cap = 1 << 20, n = 0;
    unsigned char *buf = malloc(cap);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, in)) > 0;) {
        n += got;
        if (n == cap) {
            unsigned char *b = realloc(buf, cap * 2);
            if (!b) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap *= 2;
        }
    }
    int rerr = ferror(in);
    fclose(in);
    if (!buf || rerr) {
        fprintf(stderr, "%s: cannot read\n", argv[3]);
        free(buf);
        return 1;
    }
    c3d_file *f = NULL;
    c3d_error e;
    c3d_options mo = {.flags = C3D_OPEN_METADATA_ONLY};
    size_t keep = n < max_bytes ? n : max_bytes;
    if (c3d_open_mem(buf, n, &mo, &f, &e) == C3D_OK) {
        const c3d_info *info = c3d_get_info(f);
        const c3d_header *h = c3d_get_header(f);
        size_t frame = info->n_frames ? (size_t)(info->data_bytes / info->n_frames) : 0;
        if (info->data_offset >= max_bytes) {
            fprintf(stderr, "%s: parameters end at byte %llu, past the %zu-byte bound: skipped\n", argv[3],
                    (unsigned long long)info->data_offset, max_bytes);
            c3d_close(f);
            free(buf);
            return 0;
        }
        size_t k = info->n_frames < max_frames ? info->n_frames : max_frames;
        if (frame && k > (max_bytes - info->data_offset) / frame)
            k = (size_t)((max_bytes - info->data_offset) / frame);
        if (k > 0 || !frame) {
            keep = (size_t)info->data_offset + k * frame;
            unsigned last = h->first_frame + (unsigned)k - 1;
            if (k > 0 && h->last_frame != 0xFFFF && last <= 0xFFFE && keep >= 10) {
                int be = info->processor == C3D_PROC_MIPS;
                buf[8] = (unsigned char)(be ? last >> 8 : last & 0xFF);
                buf[9] = (unsigned char)(be ? last & 0xFF : last >> 8);
            }
        }
        c3d_close(f);
    }
    int rc = write_all(argv[4], buf, keep);
    free(buf);
    return rc;
}
