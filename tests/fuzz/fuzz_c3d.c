/* fuzz_c3d.c - libFuzzer harness over the C3D memory reader (c3d_open_mem): no input may crash it.
 *
 * Every input is decoded fully (data arrays included) and then walked through the public
 * accessors and both dump formats, so that a bad count or offset that slips past the
 * checks shows up under AddressSanitizer as an out-of-bounds read.  `make fuzz` builds
 * and runs it; inputs that crashed it are kept in tests/fuzz/crashes and replayed by
 * tests/test_c3d_malformed.c. */
#define _GNU_SOURCE /* fopencookie */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "c3d.h"
#include "c3d_dump.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static volatile double sink;

/* The dumps run for handles of up to this many points and channels.  Their code paths
 * (string escapes, the three number forms, the parameter listing, the frame picks) are the
 * same for 8 points as for 300, but the JSON dump prints each point of four frames with
 * "%.17g": for a Vicon file's 300 points it cost more than decoding the input, and half of
 * the harness's time went to printf.  The arrays themselves are walked above, whatever
 * their size. */
#define FUZZ_C3D_DUMP_POINTS 64

/* The dumps go to a stream that drops its bytes: opened once (not an fopen of /dev/null per
 * input, which cost a file descriptor, a buffer and two system calls each time), with a
 * buffer large enough that a dump is formatted without a write call. */
static ssize_t drop_bytes(void *cookie, const char *buf, size_t n)
{
    (void)cookie;
    (void)buf;
    return (ssize_t)n;
}

static FILE *dump_sink(void)
{
    static FILE *out;
    static char buf[1 << 16];
    if (!out) {
        out = fopencookie(NULL, "w", (cookie_io_functions_t){.write = drop_bytes});
        if (out)
            setvbuf(out, buf, _IOFBF, sizeof buf);
    }
    return out;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    c3d_file *f = NULL;
    c3d_error err;
    if (c3d_open_mem(data, size, NULL, &f, &err) != 0) {
        if (strlen(err.message) == 0)
            __builtin_trap(); /* every error must say what was wrong */
        return 0;
    }
    const c3d_info *in = c3d_get_info(f);
    size_t ns = in->n_frames * in->n_points;
    const float *xyz = c3d_point_xyz(f);
    const float *res = c3d_point_residual(f);
    double acc = 0;
    for (size_t i = 0; xyz && i < ns; i++)
        acc += xyz[3 * i] + xyz[3 * i + 2] + res[i];
    const float *an = c3d_analog_scaled(f);
    size_t nan = c3d_analog_sample_count(f) * in->n_analog;
    for (size_t i = 0; an && i < nan; i++)
        acc += an[i];
    for (size_t i = 0; i < c3d_param_count(f); i++) {
        const c3d_param *p = c3d_param_at(f, i);
        acc += (double)strlen(p->name) + (double)strlen(p->group);
        for (size_t k = 0; k < p->n_values; k++)
            acc += p->type == C3D_TYPE_CHAR ? (double)strlen(p->strings[k]) : p->values[k];
    }
    size_t n;
    const c3d_event *ev = c3d_events(f, &n);
    for (size_t i = 0; i < n; i++)
        acc += ev[i].time + (double)strlen(ev[i].label) + (double)strlen(ev[i].context);
    const c3d_force_plate *fp = c3d_force_plates(f, &n);
    for (size_t i = 0; i < n; i++)
        acc += fp[i].corners[3][2] + fp[i].cal_matrix[0];
    sink = acc;
    FILE *out = dump_sink();
    if (out && in->n_points <= FUZZ_C3D_DUMP_POINTS && in->n_analog <= FUZZ_C3D_DUMP_POINTS) {
        c3d_dump_options o = {.max_values = 4};
        if (c3d_dump_json(out, f, &o) != 0 || c3d_dump_summary(out, f) != 0)
            sink = 0;
        clearerr(out);
    }
    c3d_close(f);
    return 0;
}
