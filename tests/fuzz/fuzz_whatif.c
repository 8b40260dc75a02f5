/* fuzz_whatif.c - libFuzzer harness over the what-if language (src/sim/whatif.h).
 *
 * Each input line (at most four) is parsed as a change; the changes that parse are
 * applied to a collegiate pitcher's arm with muscles (tests/dyn_fixtures.h) and to a short
 * smooth trajectory through the cycle window, the changed angles range-checked, and the
 * inverse dynamics of both arms and their peak rows computed for the first frame.  Errors are statuses, never crashes; a parsed change
 * never carries a non-finite value.  Crashes and hangs are kept in tests/fuzz/regress/whatif
 * and replayed by test_fuzz_replay. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../dyn_fixtures.h"
#include "sim/whatif.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static volatile double whatif_sink;

enum { WF_FRAMES = 6, WF_MAX_CHANGES = 4 };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096)
        return 0;
    char text[4097];
    memcpy(text, data, size);
    text[size] = '\0';
    sim_whatif_change ch[WF_MAX_CHANGES];
    size_t nch = 0;
    for (char *line = text, *next; line && nch < WF_MAX_CHANGES; line = next) {
        next = strchr(line, '\n');
        if (next)
            *next++ = '\0';
        size_t pos = 99999;
        int rc = sim_whatif_parse(line, &ch[nch], &pos);
        if (rc == SIM_WHATIF_OK) {
            if (!isfinite(ch[nch].value))
                __builtin_trap();
            nch++;
        } else if (pos > strlen(line) || rc >= SIM_WHATIF_NSTATUS) {
            __builtin_trap(); /* the error position lies inside the text */
        }
    }
    dyn_model_arm_param p = fx_arm(88.0, 0.145, 1);
    double t[WF_FRAMES], q[WF_FRAMES * DYN_MODEL_ARM_NCOORD], qd[WF_FRAMES * DYN_MODEL_ARM_NCOORD],
        qdd[WF_FRAMES * DYN_MODEL_ARM_NCOORD];
    for (size_t i = 0; i < WF_FRAMES; i++) {
        t[i] = 0.01 * (double)i;
        for (size_t k = 0; k < DYN_MODEL_ARM_NCOORD; k++) {
            q[i * DYN_MODEL_ARM_NCOORD + k] = 0.1 * sin(0.3 * (double)(k + 1) + t[i]);
            qd[i * DYN_MODEL_ARM_NCOORD + k] = 0.1 * cos(0.3 * (double)(k + 1) + t[i]);
            qdd[i * DYN_MODEL_ARM_NCOORD + k] = -q[i * DYN_MODEL_ARM_NCOORD + k];
        }
    }
    sim_whatif_window w;
    if (sim_whatif_window_cycle(0.015, 0.035, 0.01, &w) != SIM_WHATIF_OK)
        __builtin_trap();
    dyn_model_arm_param p2 = p;
    double acc = 0;
    for (size_t c = 0; c < nch; c++) {
        if (sim_whatif_apply_param(&ch[c], &p2) == SIM_WHATIF_OK && sim_whatif_apply_motion(&ch[c], &w, t, WF_FRAMES,
                                                                                   DYN_MODEL_ARM_NCOORD, q, qd, qdd) ==
                                                                SIM_WHATIF_OK) {
            size_t f;
            double v;
            if (ch[c].target == SIM_WHATIF_ANGLE || ch[c].target == SIM_WHATIF_VELOCITY)
                acc += sim_whatif_check_range(q, NULL, WF_FRAMES, DYN_MODEL_ARM_NCOORD, ch[c].coord, -M_PI, M_PI, &f, &v);
        }
    }
    /* The what-if's last steps as explore.c takes them: the base and the changed arm, the
     * inverse dynamics of the first frame, the peak rows and their names. */
    sim_whatif_peak rows[256];
    size_t nrows = 0;
    dyn_model m, m2;
    dyn_lagrange_result rb, rc2;
    if (nch && dyn_model_arm_build(&p, &m) == DYN_MODEL_OK && dyn_model_arm_build(&p2, &m2) == DYN_MODEL_OK &&
        dyn_lagrange_inverse(&m, q, qd, qdd, &rb) == DYN_LAGRANGE_OK &&
        dyn_lagrange_inverse(&m2, q, qd, qdd, &rc2) == DYN_LAGRANGE_OK &&
        sim_whatif_peaks(&m, &rb, &rc2, 1, 0, 1, rows, 256, &nrows) == SIM_WHATIF_OK)
        for (size_t i = 0; i < nrows; i++) {
            char name[64];
            if (sim_whatif_peak_name(&m, &rows[i], name, sizeof name) != SIM_WHATIF_OK)
                __builtin_trap();
            acc += rows[i].changed;
        }
    whatif_sink = acc;
    return 0;
}
