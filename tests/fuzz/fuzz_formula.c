/* fuzz_formula.c - libFuzzer harness over the model-formula parser (src/stats/formula.h).
 *
 * The input, NUL-terminated, is parsed as an lme4 formula; a failure must say where and
 * what, a success must give a response and terms whose variables exist.  Crashes and hangs
 * are kept in tests/fuzz/regress/formula and replayed by test_fuzz_replay. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "stats/formula.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static volatile size_t formula_sink;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    stats_formula *f = NULL;
    stats_formula_error e;
    memset(&e, 0, sizeof e);
    int rc = stats_formula_parse(text, &f, &e);
    if (rc != STATS_FORMULA_OK) {
        if (f || (rc != STATS_FORMULA_E_NOMEM && !e.msg[0]))
            __builtin_trap();
    } else if (!f || !f->response || f->nvars > STATS_FORMULA_MAX_VARS) {
        __builtin_trap();
    } else {
        for (size_t t = 0; t < f->fixed.nterms; t++)
            for (size_t k = 0; k < f->fixed.terms[t].nvars; k++)
                if (f->fixed.terms[t].var[k] >= f->nvars || !f->fixed.terms[t].label)
                    __builtin_trap(); /* every term names variables that exist */
        for (size_t g = 0; g < f->nranef; g++)
            if (!f->ranef[g].ngroup || !f->ranef[g].group_label)
                __builtin_trap();
    }
    formula_sink = (size_t)rc + e.pos;
    stats_formula_free(f);
    free(text);
    return 0;
}
