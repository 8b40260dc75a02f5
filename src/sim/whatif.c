/* whatif.c - parsing and applying what-if changes, and the peak comparison (MODEL.md 10).
 * See whatif.h for the grammar and the rules of application. */
#include "sim/whatif.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const whatif_messages[SIM_WHATIF_NSTATUS] = {
    [SIM_WHATIF_OK] = "success",
    [SIM_WHATIF_EINVAL] = "whatif: NULL pointer or non-finite input",
    [SIM_WHATIF_ESYNTAX] = "whatif: malformed change (expected NAME op NUMBER[unit])",
    [SIM_WHATIF_ENAME] = "whatif: unknown coordinate, muscle or property",
    [SIM_WHATIF_EOP] = "whatif: operator not allowed for this quantity",
    [SIM_WHATIF_EUNIT] = "whatif: missing, unknown or wrong unit",
    [SIM_WHATIF_EVALUE] = "whatif: value out of range",
    [SIM_WHATIF_ECOORD] = "whatif: coordinate not in the trajectory",
    [SIM_WHATIF_EWINDOW] = "whatif: window times not finite or not ordered",
    [SIM_WHATIF_EFULL] = "whatif: output capacity too small",
    [SIM_WHATIF_EMODEL] = "whatif: the arm does not build or its dynamics fail",
    [SIM_WHATIF_ENOMEM] = "whatif: out of memory",
};

const char *sim_whatif_strerror(int status)
{
    if (status < 0 || status >= SIM_WHATIF_NSTATUS) return "whatif: unknown status";
    return whatif_messages[status];
}

static const char *const coord_names[DYN_MODEL_ARM_NCOORD] = {
    "trunk_x",       "trunk_y",       "trunk_z",
    "trunk_tilt",    "trunk_lean",    "trunk_rotation",
    "gh_abduction",  "gh_horizontal_abduction", "gh_rotation",
    "elbow_flexion", "wrist_flexion", "wrist_ulnar_deviation",
    "wrist_pronation",
};

static const char *const muscle_names[DYN_MODEL_ARM_NMUSCLE] = {
    "biceps", "triceps", "deltoid", "pectoralis_major", "infraspinatus"};

static const char *const prop_names[] = {"stiffness", "damping", "rest_length"};

const char *sim_whatif_coord_name(size_t coord)
{
    return coord < DYN_MODEL_ARM_NCOORD ? coord_names[coord] : NULL;
}

/* Unit classes and their units (factor to SI). */
enum { U_ANGLE, U_RATE, U_MASS, U_LENGTH, U_DAMPING, U_NONE };
typedef struct {
    const char *name;
    int cls;
    double si;
} unit_def;

static const double DEG = 0.017453292519943295; /* pi / 180 */

static const unit_def units[] = {
    {"deg", U_ANGLE, DEG},   {"rad", U_ANGLE, 1.0},    {"dps", U_RATE, DEG},
    {"deg/s", U_RATE, DEG},  {"rad/s", U_RATE, 1.0},   {"kg", U_MASS, 1.0},
    {"lb", U_MASS, 0.45359237}, {"cm", U_LENGTH, 0.01}, {"mm", U_LENGTH, 0.001},
    {"m", U_LENGTH, 1.0},    {"Ns/m", U_DAMPING, 1.0},
};

static int is_name_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_';
}

static size_t skip_space(const char *s, size_t i)
{
    while (s[i] == ' ' || s[i] == '\t') i++;
    return i;
}

static int name_is(const char *s, size_t len, const char *name)
{
    return strlen(name) == len && memcmp(s, name, len) == 0;
}

/* The angle coordinates the language may change: the arm's rotations. */
static int find_coord(const char *s, size_t len, size_t *coord)
{
    for (size_t k = DYN_MODEL_ARM_TRUNK_TILT; k < DYN_MODEL_ARM_NCOORD; k++)
        if (name_is(s, len, coord_names[k])) {
            *coord = k;
            return 1;
        }
    return 0;
}

/* A number by the grammar's rule, then strtod on exactly those characters. */
static int parse_number(const char *s, size_t i, size_t *end, double *v)
{
    size_t j = i;
    if (s[j] == '+' || s[j] == '-') j++;
    size_t digits = 0;
    while (s[j] >= '0' && s[j] <= '9') j++, digits++;
    if (s[j] == '.') {
        j++;
        while (s[j] >= '0' && s[j] <= '9') j++, digits++;
    }
    if (!digits) return 0;
    if (s[j] == 'e' || s[j] == 'E') {
        size_t k = j + 1;
        if (s[k] == '+' || s[k] == '-') k++;
        size_t ed = 0;
        while (s[k] >= '0' && s[k] <= '9') k++, ed++;
        if (ed) j = k; /* "2e" leaves the e to the unit, which then fails */
    }
    char buf[64];
    if (j - i >= sizeof buf) return 0;
    memcpy(buf, s + i, j - i);
    buf[j - i] = '\0';
    char *e = NULL;
    const double x = strtod(buf, &e);
    if (!e || *e != '\0' || !isfinite(x)) return 0;
    *v = x;
    *end = j;
    return 1;
}

int sim_whatif_parse(const char *text, sim_whatif_change *out, size_t *pos)
{
    size_t dummy;
    if (!pos) pos = &dummy;
    *pos = 0;
    if (!text || !out) return SIM_WHATIF_EINVAL;
    sim_whatif_change c;
    memset(&c, 0, sizeof c);
    size_t i = skip_space(text, 0);
    const size_t n0 = i;
    while (is_name_char(text[i])) i++;
    if (i == n0) {
        *pos = n0;
        return SIM_WHATIF_ESYNTAX;
    }
    int unit_cls;
    unsigned ops; /* allowed operators, bit per sim_whatif_op */
    const unsigned ALL = 0xf, ADDSUB = (1u << SIM_WHATIF_ADD) | (1u << SIM_WHATIF_SUB);
    const size_t len = i - n0;
    static const char VEL[] = "_velocity";
    const size_t vl = sizeof VEL - 1;
    if (text[i] == '.') {
        size_t mi = 0;
        while (mi < DYN_MODEL_ARM_NMUSCLE && !name_is(text + n0, len, muscle_names[mi])) mi++;
        if (mi == DYN_MODEL_ARM_NMUSCLE) {
            *pos = n0;
            return SIM_WHATIF_ENAME;
        }
        const size_t p0 = ++i;
        while (is_name_char(text[i])) i++;
        size_t pi = 0;
        while (pi < 3 && !name_is(text + p0, i - p0, prop_names[pi])) pi++;
        if (pi == 3) {
            *pos = p0;
            return SIM_WHATIF_ENAME;
        }
        c.target = SIM_WHATIF_MUSCLE;
        c.muscle = mi;
        c.prop = (int)pi;
        if (pi == SIM_WHATIF_STIFFNESS) {
            unit_cls = U_NONE;
            ops = 1u << SIM_WHATIF_MUL;
        } else {
            unit_cls = pi == SIM_WHATIF_DAMPING ? U_DAMPING : U_LENGTH;
            ops = ALL;
        }
    } else if (name_is(text + n0, len, "body_mass")) {
        c.target = SIM_WHATIF_BODY_MASS;
        unit_cls = U_MASS;
        ops = ALL;
    } else if (find_coord(text + n0, len, &c.coord)) {
        c.target = SIM_WHATIF_ANGLE;
        unit_cls = U_ANGLE;
        ops = ALL;
    } else if (len > vl && memcmp(text + n0 + len - vl, VEL, vl) == 0 &&
               find_coord(text + n0, len - vl, &c.coord)) {
        c.target = SIM_WHATIF_VELOCITY;
        unit_cls = U_RATE;
        ops = ADDSUB;
    } else {
        *pos = n0;
        return SIM_WHATIF_ENAME;
    }

    i = skip_space(text, i);
    const size_t o0 = i;
    if (text[i] == '=') {
        c.op = SIM_WHATIF_SET;
        i++;
    } else if ((text[i] == '+' || text[i] == '-' || text[i] == '*') && text[i + 1] == '=') {
        c.op = text[i] == '+' ? SIM_WHATIF_ADD : text[i] == '-' ? SIM_WHATIF_SUB : SIM_WHATIF_MUL;
        i += 2;
    } else {
        *pos = o0;
        return SIM_WHATIF_ESYNTAX;
    }
    if (!(ops & (1u << c.op))) {
        *pos = o0;
        return SIM_WHATIF_EOP;
    }
    i = skip_space(text, i);
    double v;
    size_t end;
    if (!parse_number(text, i, &end, &v)) {
        *pos = i;
        return SIM_WHATIF_ESYNTAX;
    }
    const size_t num0 = i;
    i = skip_space(text, end);
    const size_t u0 = i;
    while (text[i] && text[i] != ' ' && text[i] != '\t') i++;
    const size_t ulen = i - u0;
    if (c.op == SIM_WHATIF_MUL) {
        if (ulen) {
            *pos = u0;
            return SIM_WHATIF_EUNIT;
        }
        if (v < 0) {
            *pos = num0;
            return SIM_WHATIF_EVALUE;
        }
    } else {
        size_t ui = 0;
        const size_t nu = sizeof units / sizeof units[0];
        while (ui < nu && !(name_is(text + u0, ulen, units[ui].name) && units[ui].cls == unit_cls))
            ui++;
        if (ui == nu) {
            *pos = u0;
            return SIM_WHATIF_EUNIT;
        }
        v *= units[ui].si;
    }
    i = skip_space(text, i);
    if (text[i]) {
        *pos = i;
        return SIM_WHATIF_ESYNTAX;
    }
    c.value = v;
    *out = c;
    return SIM_WHATIF_OK;
}

static double apply_op(int op, double old, double v)
{
    switch (op) {
    case SIM_WHATIF_ADD: return old + v;
    case SIM_WHATIF_SUB: return old - v;
    case SIM_WHATIF_MUL: return old * v;
    default: return v;
    }
}

int sim_whatif_apply_param(const sim_whatif_change *c, dyn_model_arm_param *p)
{
    if (!c || !p || !isfinite(c->value) || c->op < SIM_WHATIF_ADD || c->op > SIM_WHATIF_SET)
        return SIM_WHATIF_EINVAL;
    if (c->op == SIM_WHATIF_MUL && c->value < 0) return SIM_WHATIF_EVALUE;
    if (c->target == SIM_WHATIF_BODY_MASS) {
        const double m = apply_op(c->op, p->body_mass, c->value);
        if (!(m > 0) || !isfinite(m)) return SIM_WHATIF_EVALUE;
        p->body_mass = m;
        return SIM_WHATIF_OK;
    }
    if (c->target != SIM_WHATIF_MUSCLE) return c->target == SIM_WHATIF_ANGLE ||
                                              c->target == SIM_WHATIF_VELOCITY
                                          ? SIM_WHATIF_OK
                                          : SIM_WHATIF_EINVAL;
    if (c->muscle >= DYN_MODEL_ARM_NMUSCLE) return SIM_WHATIF_EINVAL;
    dyn_muscle_law law = p->muscle[c->muscle].law;
    switch (c->prop) {
    case SIM_WHATIF_STIFFNESS:
        if (c->op != SIM_WHATIF_MUL) return SIM_WHATIF_EINVAL;
        law.k1 *= c->value;
        law.k2 *= c->value;
        break;
    case SIM_WHATIF_DAMPING:
        law.mu = apply_op(c->op, law.mu, c->value);
        if (!(law.mu >= 0) || !isfinite(law.mu)) return SIM_WHATIF_EVALUE;
        break;
    case SIM_WHATIF_REST_LENGTH:
        law.e1 = apply_op(c->op, law.e1, c->value);
        law.e2 = apply_op(c->op, law.e2, c->value);
        if (!(law.e1 > 0) || !(law.e2 > 0) || !isfinite(law.e1) || !isfinite(law.e2))
            return SIM_WHATIF_EVALUE;
        break;
    default: return SIM_WHATIF_EINVAL;
    }
    p->muscle[c->muscle].law = law;
    return SIM_WHATIF_OK;
}

int sim_whatif_check_range(const double *q, const unsigned char *mask, size_t nframe, size_t ncoord, size_t coord,
                       double lo, double hi, size_t *frame, double *value)
{
    if (!q || coord >= ncoord || !(lo <= hi)) return SIM_WHATIF_EINVAL;
    double worst = 0;
    size_t at = nframe;
    for (size_t i = 0; i < nframe; i++) {
        if (mask && !mask[i]) continue;
        const double x = q[i * ncoord + coord];
        const double out = !isfinite(x) ? INFINITY : x < lo ? lo - x : x > hi ? x - hi : 0;
        if (out > worst) {
            worst = out;
            at = i;
            if (isinf(out)) break;
        }
    }
    if (at == nframe) return SIM_WHATIF_OK;
    if (frame) *frame = at;
    if (value) *value = q[at * ncoord + coord];
    return SIM_WHATIF_EVALUE;
}

int sim_whatif_window_cycle(double t_fc, double t_mir, double ramp, sim_whatif_window *w)
{
    if (!w || !isfinite(t_fc) || !isfinite(t_mir) || !isfinite(ramp)) return SIM_WHATIF_EINVAL;
    if (!(ramp > 0) || t_mir < t_fc) return SIM_WHATIF_EWINDOW;
    memset(w, 0, sizeof *w);
    w->rise_start = t_fc - ramp;
    w->rise_end = t_fc;
    w->fall_start = t_mir;
    w->fall_end = t_mir + ramp;
    return SIM_WHATIF_OK;
}

static int window_ok(const sim_whatif_window *w)
{
    if (w->constant) return 1;
    return isfinite(w->rise_start) && isfinite(w->fall_end) && w->rise_start < w->rise_end &&
           w->rise_end <= w->fall_start && w->fall_start < w->fall_end;
}

/* Smoothstep S and its derivatives in s, and its integral from 0. */
static void smooth(double s, double *S, double *S1, double *S2, double *I)
{
    const double s2 = s * s, s3 = s2 * s;
    *S = s3 * (10 - 15 * s + 6 * s2);
    *S1 = 30 * s2 * (1 - 2 * s + s2);
    *S2 = 60 * s * (1 - 3 * s + 2 * s2);
    *I = s2 * s2 * (2.5 - 3 * s + s2);
}

int sim_whatif_window_eval(const sim_whatif_window *w, double t0, double t, double *w0, double *w1,
                       double *w2, double *integral)
{
    if (!w || !isfinite(t) || !isfinite(t0)) return SIM_WHATIF_EINVAL;
    if (!window_ok(w)) return SIM_WHATIF_EWINDOW;
    double a = 0, b = 0, c = 0, W = 0;
    if (w->constant) {
        a = 1;
        W = t - t0;
    } else {
        const double dr = w->rise_end - w->rise_start, df = w->fall_end - w->fall_start;
        double S, S1, S2, I;
        if (t <= w->rise_start) {
            /* zero */
        } else if (t < w->rise_end) {
            smooth((t - w->rise_start) / dr, &S, &S1, &S2, &I);
            a = S;
            b = S1 / dr;
            c = S2 / (dr * dr);
            W = dr * I;
        } else if (t <= w->fall_start) {
            a = 1;
            W = 0.5 * dr + (t - w->rise_end);
        } else if (t < w->fall_end) {
            const double s = (t - w->fall_start) / df;
            smooth(s, &S, &S1, &S2, &I);
            a = 1 - S;
            b = -S1 / df;
            c = -S2 / (df * df);
            W = 0.5 * dr + (w->fall_start - w->rise_end) + df * (s - I);
        } else {
            W = 0.5 * dr + (w->fall_start - w->rise_end) + 0.5 * df;
        }
    }
    if (w0) *w0 = a;
    if (w1) *w1 = b;
    if (w2) *w2 = c;
    if (integral) *integral = W;
    return SIM_WHATIF_OK;
}

int sim_whatif_apply_motion(const sim_whatif_change *c, const sim_whatif_window *w, const double *t,
                        size_t nframe, size_t ncoord, double *q, double *qdot, double *qddot)
{
    if (!c || !w || !t || !q || !qdot || !qddot || !isfinite(c->value)) return SIM_WHATIF_EINVAL;
    if (c->target != SIM_WHATIF_ANGLE && c->target != SIM_WHATIF_VELOCITY)
        return c->target == SIM_WHATIF_BODY_MASS || c->target == SIM_WHATIF_MUSCLE ? SIM_WHATIF_OK
                                                                             : SIM_WHATIF_EINVAL;
    if (c->op < SIM_WHATIF_ADD || c->op > SIM_WHATIF_SET) return SIM_WHATIF_EINVAL;
    if (c->target == SIM_WHATIF_VELOCITY && c->op != SIM_WHATIF_ADD && c->op != SIM_WHATIF_SUB)
        return SIM_WHATIF_EINVAL;
    if (c->coord >= ncoord) return SIM_WHATIF_ECOORD;
    if (!window_ok(w)) return SIM_WHATIF_EWINDOW;
    for (size_t i = 0; i < nframe; i++)
        if (!isfinite(t[i]) || (i && !(t[i] > t[i - 1]))) return SIM_WHATIF_EINVAL;
    const size_t k = c->coord;
    for (size_t i = 0; i < nframe; i++) {
        double a, b, cc, W;
        if (sim_whatif_window_eval(w, t[0], t[i], &a, &b, &cc, &W)) return SIM_WHATIF_EWINDOW;
        double *x = &q[i * ncoord + k], *v = &qdot[i * ncoord + k], *acc = &qddot[i * ncoord + k];
        if (c->target == SIM_WHATIF_VELOCITY) {
            const double d = c->op == SIM_WHATIF_ADD ? c->value : -c->value;
            *x += d * W;
            *v += d * a;
            *acc += d * b;
            continue;
        }
        double D, D1, D2;
        switch (c->op) {
        case SIM_WHATIF_ADD: D = c->value, D1 = 0, D2 = 0; break;
        case SIM_WHATIF_SUB: D = -c->value, D1 = 0, D2 = 0; break;
        case SIM_WHATIF_MUL:
            D = (c->value - 1) * *x, D1 = (c->value - 1) * *v, D2 = (c->value - 1) * *acc;
            break;
        default: D = c->value - *x, D1 = -*v, D2 = -*acc; break;
        }
        *x += a * D;
        *v += b * D + a * D1;
        *acc += cc * D + 2 * b * D1 + a * D2;
    }
    return SIM_WHATIF_OK;
}

static double component_value(const dyn_lagrange_result *r, size_t coord, int comp)
{
    if (comp == SIM_WHATIF_NET) return r->net[coord];
    if (comp == SIM_WHATIF_DRIVE) return r->drive[coord];
    return r->muscle_q[comp][coord];
}

/* Signed value of largest magnitude over [i0, i1); the first such frame on ties. */
static void peak_of(const dyn_lagrange_result *r, size_t nframe, size_t i0, size_t i1,
                    size_t coord, int comp, double *val, size_t *frame)
{
    *val = NAN;
    *frame = nframe;
    for (size_t i = i0; i < i1; i++) {
        const double x = component_value(&r[i], coord, comp);
        if (!isfinite(x)) continue;
        if (*frame == nframe || fabs(x) > fabs(*val)) {
            *val = x;
            *frame = i;
        }
    }
}

int sim_whatif_peaks(const dyn_model *m, const dyn_lagrange_result *base,
                 const dyn_lagrange_result *changed, size_t nframe, size_t i0, size_t i1,
                 sim_whatif_peak *rows, size_t cap, size_t *nrows)
{
    if (!m || !base || !changed || !nrows || (cap && !rows)) return SIM_WHATIF_EINVAL;
    if (i0 > i1 || i1 > nframe) return SIM_WHATIF_EINVAL;
    if (dyn_model_check(m) != DYN_MODEL_OK) return SIM_WHATIF_EINVAL;
    unsigned char spans[DYN_MODEL_MAX_MUSCLES][DYN_MODEL_MAX_COORDS];
    for (size_t j = 0; j < m->nmuscle; j++)
        if (dyn_model_muscle_spans(m, j, spans[j]) != DYN_MODEL_OK) return SIM_WHATIF_EINVAL;
    size_t nr = 0;
    for (size_t k = 0; k < m->ncoord; k++) {
        for (int comp = SIM_WHATIF_NET; comp < (int)m->nmuscle; comp++) {
            if (comp >= 0 && !spans[comp][k]) continue;
            if (nr < cap) {
                sim_whatif_peak *p = &rows[nr];
                p->coord = k;
                p->component = comp;
                peak_of(base, nframe, i0, i1, k, comp, &p->baseline, &p->baseline_frame);
                peak_of(changed, nframe, i0, i1, k, comp, &p->changed, &p->changed_frame);
            }
            nr++;
        }
    }
    *nrows = nr;
    return nr > cap ? SIM_WHATIF_EFULL : SIM_WHATIF_OK;
}

int sim_whatif_peak_name(const dyn_model *m, const sim_whatif_peak *row, char *buf, size_t n)
{
    if (!m || !row || !buf || !n) return SIM_WHATIF_EINVAL;
    if (row->coord >= m->ncoord || row->component < SIM_WHATIF_NET ||
        (row->component >= 0 && (size_t)row->component >= m->nmuscle))
        return SIM_WHATIF_EINVAL;
    char cbuf[32];
    const char *cn = m->ncoord == DYN_MODEL_ARM_NCOORD ? sim_whatif_coord_name(row->coord) : NULL;
    if (!cn) {
        snprintf(cbuf, sizeof cbuf, "q%zu", row->coord);
        cn = cbuf;
    }
    const char *comp = row->component == SIM_WHATIF_NET     ? "net"
                       : row->component == SIM_WHATIF_DRIVE ? "drive"
                                                        : m->muscle[row->component].name;
    const int len = snprintf(buf, n, "%s_%s", cn, comp);
    if (len < 0 || (size_t)len >= n) return SIM_WHATIF_EFULL;
    return SIM_WHATIF_OK;
}
