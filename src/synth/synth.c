/* synth.c - the synthetic pitching cohort (synth.h).
 *
 * Geometry: MODEL.md 2 (markers and segment frames), 3 (the angle sequences and their
 * clinical signs), 4 (bodies, Clauser masses), 7 (events).  The generator works on a
 * right-handed pitcher throwing along lab +X; a left-hander is that pitcher's mirror image
 * (lab Y negated, L/R names swapped), exactly what kinematics undoes (MODEL.md 1).
 *
 * Every coordinate is q0 plus a sum of velocity bumps: a bump rises from 0 at a to its peak
 * v at c and falls back to 0 at b, each half shaped sin^(2p)(pi u / 2), so velocity is C1
 * and the angle C2, the peak velocity and its instant are exactly what was asked, and an
 * extremum sits exactly where one bump ends and an opposite one starts.  The one exception
 * is the internal rotation from MER to MIR, a sampled rate (plan_pitch, "Internal
 * rotation") added to the axial angle's bumps.  Published values
 * the shapes follow (collegiate pitchers; Fleisig et al. 1999, Werner et al. 1993, Escamilla
 * et al. 1998, Dun et al. 2008 for pitch types): maximal external rotation 165-180 deg, peak
 * internal-rotation velocity 4,500-7,000 deg/s shortly after release, peak elbow extension
 * velocity about 2,300 deg/s shortly before it, trunk rotation velocity about 1,000-1,200 deg/s,
 * foot contact to release about 0.145 s, release at 65-80 % of the FC-MIR cycle, stride
 * about 80 % of height; the curveball is the slowest pitch, with less arm speed and a
 * supinated forearm at release, the change-up has the slower arm and the more pronated
 * forearm.  The EMG channels come from the model's muscle forces on the true motion
 * (synth_emg.h: MODEL.md 5's elements through dyn_lagrange_inverse, a Gaussian carrier
 * under the activation).
 *
 * Loads (what `compute --model newton` makes of these shapes; checked in
 * tests/test_synth_kinetics.c and, beside every published range, tests/test_synth_published.c):
 * the joint moments are the segments' inertia answering the motion, so the shapes are timed
 * to keep them near published Newtonian values.  The timings were chosen by measuring the
 * pipeline's moments (15 Hz filtered markers, both dynamics models) on small cohorts, not
 * derived (the last round by a random search over 25 timings and sizes against every range
 * at once).  Measured on fastballs (6 pitchers, seed 7), mean +/- SD against the published
 * range: elbow flexion 90 +/- 2 deg at foot contact (85-100) and 94 +/- 4 at MER (90-100),
 * MER 174 +/- 3 (165-180), trunk rotation 1,100 +/- 41 deg/s (950-1,300), internal
 * rotation 4,740 +/- 143 deg/s (4,500-7,500; the truth's 5,750 loses a sixth to the
 * filter), elbow extension 2,310 +/- 75 deg/s (2,000-2,800), internal-rotation moment
 * 89 +/- 17 N m and elbow varus 91 +/- 17 N m in late cocking (60-120), shoulder
 * compression 106 +/- 9 % body weight after release (80-130); curveballs and change-ups
 * 1.4-1.5 m/s slower at the hand with 250-480 deg/s less internal rotation and 4-7 N m less
 * internal-rotation and varus moment.  What the shapes do not give: the hand end moves at
 * 26 +/- 2 m/s at release (33-42; the ball is launched at the pitch speed regardless), the
 * horizontal-abduction moment after release is 108 +/- 34 N m (70-120), and the shoulder's
 * moments about the humerus's transverse axes (M.x_h, M.y_h) reach 404 +/- 74 N m in the
 * 10 ms around release (no published joint moment passes 150).  The three pull against
 * each other through the rigid arm itself.  Hand speed from the arm's swing about the
 * shoulder or the trunk is centripetal force along the humerus: the compression grows as
 * the square of the hand's speed (about 0.14 % body weight per (m/s)^2 with these masses,
 * so 36 m/s is 180 %; a trunk rotation peaking 60 ms after contact gave that, and 148 N m
 * of cocking internal-rotation moment).  Hand speed from the spin about the humerus with
 * the elbow bent is, for an elbow that holds its angle, a moment about the humerus's
 * transverse axes of w^2 sum(m x z) over forearm, hand and ball, at least 0.8 N m per
 * (m/s)^2 of the spin's share of the hand's speed at any elbow angle (300 N m for 20 m/s).
 * An elbow left free by forward dynamics of the distal chain (tried: GH axial rotation and
 * elbow solved under bounded moments, trunk and humerus drawn) keeps the hinge's force
 * along the forearm, but the spin then flexes the elbow back within about 10 ms of its
 * straightest (w^2 sin(theta) cos(theta), 5,000 rad/s^2 at 120 rad/s and 20 deg): the
 * hand's 31-39 m/s peak is too short for the 15 Hz filter, which leaves 25-28 m/s at
 * release, and the measured loads near release stayed at 500-800 N m.  Speed that needs no
 * compression, the shoulder's own forward speed from the body's travel and the trunk's tilt
 * (real pitchers' trunk and shoulder move forward at 2-3 m/s and more at release), adds
 * only along the hand's path, and these shapes send the hand across the chest: at release
 * its velocity is about (15, 18, -6) m/s in the lab (+X to the plate), the trunk rotated
 * some 55 deg past square and the arm swinging across it.  Measured through the test's
 * pipeline (fastballs, mean +/- SD): the trunk origin's travel at release raised from
 * 1.5-1.9 m/s to 2.6-3.0 m/s (now the shapes') gave 0.7 m/s more hand speed and the same
 * loads; on top of the earlier shapes, a 1.5 times larger tilt (220 -> 400 deg/s at release) 0.9 m/s
 * and 12 % body weight more compression; turning the hand towards the plate (the trunk
 * 30 deg less rotated and the arm 20 deg less across the chest at release) 28.5 m/s, but
 * internal-rotation moment 115 +/- 24 N m, compression 132 % and horizontal abduction
 * 172 N m; all three together 30.6 m/s with 144 % compression and 529 N m transverse.
 * Why, measured on the ground truth of the same fastballs (Newton-Euler on the generator's
 * own q, qdot): the truth is as slow as what the pipeline measures (22-29 m/s at the hand at
 * release), so the filter is not what costs the speed.  Of that speed, projected on the
 * hand's path, the axial rotation gives 10-16 m/s, the elbow's extension 7-9, the trunk's
 * travel, tilt and rotation 1-2 each, the wrist's flexion -2.5: at release the humerus
 * points at the plate (its long axis within 25 deg of lab X: the trunk 50-70 deg past square,
 * the arm 6-14 deg across the chest, the tilt only 11-19 deg), the elbow moves at about
 * 5 m/s and the shoulder at about 4, so the hand's speed is the forearm's whip about an upper
 * arm that has stopped.  That is also most of the measured transverse moment: in a fastball
 * of the test's cohort M.y_h is 270-310 N m in the 4 frames before release, while the axial
 * rotation is still below 2,000 deg/s; the extending forearm and hand build (by estimate)
 * some 20 N m s of angular momentum about the shoulder in 40 ms and no proximal segment
 * carries any to hand over.  The truth's own largest arm moments peak at 450-760 N m, the
 * pipeline's at 404: the loads measured are
 * those of the filtered motion, which is why bounding the truth's loads does not bound
 * them.  Tried: GH abduction and horizontal abduction corrected at 2 kHz so that the truth's
 * transverse moment never passes 110 N m (the 2 x 2 sensitivity of M.x_h, M.y_h to the two
 * accelerations from the Newton-Euler pass, a saturated pull back to the bumps) measures
 * 260-290 N m (bounds of 80-150 N m), the correction (of the order of a degree over 20 ms)
 * being what the 15 Hz filter removes;
 * the same correction computed against an emulation of the pipeline (the angles low-passed
 * at 15 Hz, central differences, six passes) measures 210 +/- 55 N m, but it swings the
 * humerus backwards (up to 500 deg/s of horizontal abduction at release), and the hand falls
 * to 21 m/s, the compression to 69 % body weight, the cocking internal-rotation moment to
 * 69 +/- 10 N m.  A trunk rotation peaking 50 ms after contact and ending 300 ms after it
 * (37 deg past square at release) with the tilt rising to 25 deg at release gives 31.2 +/-
 * 2.2 m/s, compression 141 +/- 13 %, horizontal abduction 187 +/- 42 N m and trunk rotation
 * 920 deg/s; peaking at 60-80 ms with the same amplitude, 28-32 m/s with a cocking
 * internal-rotation moment of 131-167 N m and 1,280-1,510 deg/s of trunk rotation.  Turned
 * towards the plate (the trunk 15 deg past square and the arm square to it at release, the
 * rotation's bump from 100 ms before contact to 200 ms after it so that it still peaks near
 * 1,020 deg/s, the tilt 28 deg at release): 29.4 +/- 2.0 m/s, compression 106 +/- 6 %, but a
 * cocking internal-rotation moment of 105 +/- 24 N m, horizontal abduction 161 +/- 21 N m
 * (ending the sweep at -72 or -88 deg, or moving its peak from 22 to 18 or 30 ms after
 * release, gives 160-186) and 493 N m transverse; with the arm's sweep across the chest
 * moved 30 ms earlier, so that it passes 1,200 deg/s at release, the hand reaches 38.8 +/-
 * 1.7 m/s, and the compression 224 %, the horizontal-abduction moment 464 N m and the
 * transverse ones 929: the 0.14 % body weight per (m/s)^2 above, again.  A random search
 * over 16 timings and sizes from the turned shapes (trunk rotation, tilt, the trunk's second
 * forward push, the arm's square angle and sweep), holding the nine met ranges: the hand at
 * best 33.3 +/- 1.9 m/s (the push at its 0.9 body-scale limit, the trunk at 4-5 m/s), the
 * cocking internal-rotation moment 95 +/- 19 N m, compression 116 +/- 9 %, and the
 * horizontal-abduction moment 208 +/- 48 N m, the transverse ones 579 +/- 86.  The
 * follow-through's sweep across the chest is what keeps the horizontal-abduction moment down
 * (the arm's momentum after release asks for it): with the later rotation above, peaking
 * 40-50 ms after release instead of 22 raises it to 370-480 N m; on the generator's shapes,
 * peaking at 30 ms raises it to 132 +/- 56 N m and ending it at -88 deg instead of -84 gives
 * 104 +/- 26, the spread being the arms' speed (the two pitchers with 27-30 m/s at the hand
 * reach 130-150 N m).  What the numbers point to: the
 * shoulder's transverse moment is the rate of change of the distal chain's angular momentum
 * about the GHJC less the pseudo-moment of the GHJC's own acceleration, so a fast hand with
 * small moments needs a proximal body that carries the momentum and then stops (a shoulder
 * moving forward at several m/s that decelerates just before release, an upper arm swinging
 * forward that the elbow's extension brakes), and a humerus abducted to the side rather than
 * pointing at the plate at release; the arm's shapes would have to be designed together by
 * its dynamics, not as independent bumps.
 * Designed by its dynamics (tried next, in a probe outside the build): the four arm angles
 * integrated by src/dyn/forward.h under joint moments of at most 100 N m, the trunk and wrist
 * prescribed by these shapes, measured through an emulation of the pipeline (the angles
 * low-passed at 15 Hz, central differences, Newton-Euler and the MODEL.md 4b loads; on these
 * shapes it gives 26 m/s, 401 N m and an 83 N m internal-rotation moment where the test gives
 * 26, 404 and 89).  These shapes tracked under the bound (saturated PD on a clipped computed
 * torque): 21-24 m/s at the hand, and 300-430 N m transverse measured, 156 N m from the same
 * motion differentiated unfiltered.  Near release the pipeline's velocity-product terms alone
 * are -610 N m on M.x_h (the spin times the elbow's extension) and +410 on M.y_h (320 of it
 * the spin squared on the bent elbow, at only 2,850 deg/s); the truth's accelerations cancel
 * them to within about 150 N m, the filtered ones do not.  A tilt of 31-44 deg at release adds
 * 1-2 m/s and 15-30 % body weight of compression.  Internal rotation and elbow extension left
 * to one moment bump each (100 and 80 N m, MER to release), the GH angles tracked under the
 * bound: the trunk does deliver the energy through the shoulder's force, 29 m/s at release
 * with these shapes, 33-35 with the trunk rotation's bump peaking 30 ms later and 40 with it
 * 60 ms later (1,160 deg/s), but such an arm whips (the truth's internal rotation reaches
 * 8,600-13,300 deg/s as the elbow straightens) and the pipeline reads its bounded moments as
 * 240-400 N m of internal rotation and of varus and 600 N m or more transverse.  A random
 * search (one pitcher, 80 and 90 runs) over the two bumps' sizes and timings, the rotation's
 * timing, the tilt, the GH damping and brakes after release, scored on the emulated table:
 * loads first, the hand at 25.5 m/s with 81 N m internal rotation, 80 varus, 112 %
 * compression, 110 horizontal abduction and still 307 transverse; the hand held at 33 m/s,
 * 161 N m internal rotation, 166 varus and 438 transverse.  On four pitchers the two give
 * 24.3 +/- 1.5 m/s with 364 +/- 93 N m transverse and 252 +/- 130 horizontal abduction, and
 * 30.0 +/- 2.7 m/s with 146 +/- 22 internal rotation and 405 +/- 66 transverse.  What this
 * points to: a pipeline that filters at 15 Hz measures bounded loads only on a motion that is
 * dynamically consistent under bounded moments and also nearly unchanged by the filter; the
 * whips that take this four-body arm past 33 m/s are the first and not the second.
 *
 * Only the trunk, shoulder cluster and throwing arm carry the model's geometry exactly; the
 * head, glove arm, pelvis and legs are placed plausibly (the glove arm as a mirrored arm
 * chain, the legs by two-link inverse kinematics from hips to ankles, the lead foot landing
 * at rest at contact) because the model does not use them beyond the lead heel and toe.
 * The ball flies from the hand end at the pitch speed, slightly down, under gravity, with the
 * type's spin, and leaves the capture volume 3 m out (its markers then go missing). */
#include "synth.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/pool.h"
#include "c3d_write.h"
#include "synth/synth_emg.h"

#define SYNTH_PI 3.14159265358979323846
#define SYNTH_DEG (SYNTH_PI / 180.0)
#define SYNTH_RATE 250.0
#define SYNTH_APF 4u                 /* analog samples per frame: 1 kHz */
#define SYNTH_MAX_BUMPS 6
#define SYNTH_MAX_SINES 2
#define SYNTH_NPOINTS 41u            /* 39 Appendix B body markers + BALL1, BALL2 */
#define SYNTH_NBODY 39u
#define SYNTH_MODEL_FRAMES 1000u     /* 4 s of range of motion */
#define SYNTH_FC_THRESHOLD_N 20.0    /* MODEL.md 7 */
#define SYNTH_MIR_WINDOW 25u         /* 0.1 s at 250 Hz (MODEL.md 7) */
#define SYNTH_BALL_RADIUS 0.0366
#define SYNTH_BALL_RANGE_M 3.0       /* the ball leaves the capture volume after 3 m */
#define SYNTH_GRAVITY 9.81
#define SYNTH_MAX_ANALOG 10u
#define SYNTH_PATH_MAX 4096
#define SYNTH_MAX_THREADS 256
#define SYNTH_IR_SAMPLES 1024        /* the internal rotation's table: 0.256 s at 4 kHz */
#define SYNTH_IR_RATE 4000.0

/* ---- messages ---------------------------------------------------------------------- */
static const char *const synth_messages[SYNTH_STATUS_COUNT] = {
    "success",
    "invalid argument",
    "out of memory",
    "file or folder could not be written",
    "the C3D writer refused the trial",
    "a worker thread could not be started",
};

const char *synth_strerror(int code)
{
    if (code < 0 || code >= SYNTH_STATUS_COUNT)
        return "unknown synth status";
    return synth_messages[code];
}

__attribute__((format(printf, 3, 4))) static int fail(synth_error *err, int code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        err->code = code;
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* ---- pitch types --------------------------------------------------------------------- */
static const char *const type_codes[SYNTH_NTYPES] = {"FF", "CB", "SL", "CH", "CT"};

/* Pitch-type effects relative to the fastball: speed (m/s; about -11, -7, -8, -3.5 mph),
 * arm-speed factors of the internal-rotation and elbow-extension velocities, forearm
 * pronation at release (deg), extra pronation after release, FC-BR time, ball spin. */
typedef struct type_fx {
    double dspeed, ir, ext, pron, pron_after, dt_fc_br, spin_rpm, spin_axis[3];
} type_fx;
static const type_fx type_table[SYNTH_NTYPES] = {
    {0.0, 1.00, 1.00, 0.0, 35.0, 0.000, 2250.0, {0.0, 1.0, 0.0}},
    {-4.9, 0.93, 0.95, -30.0, 20.0, 0.004, 2500.0, {0.0, -0.9, 0.44}},
    {-3.1, 0.96, 0.97, -15.0, 25.0, 0.002, 2400.0, {0.3, -0.2, 0.93}},
    {-3.6, 0.90, 0.92, 12.0, 45.0, 0.002, 1750.0, {0.0, 0.8, -0.6}},
    {-1.6, 0.98, 0.98, -8.0, 30.0, 0.001, 2350.0, {0.3, 0.7, 0.65}},
};

const char *synth_pitch_type_code(int type)
{
    return type >= 0 && type < SYNTH_NTYPES ? type_codes[type] : NULL;
}

int synth_pitch_types_parse(const char *list, unsigned *mask, synth_error *err)
{
    if (!list || !mask)
        return fail(err, SYNTH_E_ARG, "pitch types: NULL argument");
    unsigned m = 0;
    const char *p = list;
    while (1) {
        const char *e = strchr(p, ',');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        int found = -1;
        for (int t = 0; t < SYNTH_NTYPES; t++)
            if (n == 2 && strncasecmp(p, type_codes[t], 2) == 0)
                found = t;
        if (found < 0)
            return fail(err, SYNTH_E_ARG, "pitch types: unknown type '%.*s' (FF, CB, SL, CH, CT)", (int)n, p);
        if (m & (1u << found))
            return fail(err, SYNTH_E_ARG, "pitch types: %s given twice", type_codes[found]);
        m |= 1u << found;
        if (!e)
            break;
        p = e + 1;
    }
    *mask = m;
    return SYNTH_OK;
}

/* ---- random numbers: splitmix64 seeding, xoshiro256**, polar normals -------------------- */
typedef struct rng {
    uint64_t s[4];
    int has_spare;
    double spare;
} rng;

static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* A stream named by the seed and up to four integers: every trial's draws depend on its own
 * identity only, which is what makes the cohort independent of generation order. */
static void rng_seed(rng *r, uint64_t seed, uint64_t a, uint64_t b, uint64_t c, uint64_t d)
{
    uint64_t x = seed;
    uint64_t h = splitmix(&x);
    uint64_t ids[4] = {a, b, c, d};
    for (int i = 0; i < 4; i++) {
        x = h ^ (ids[i] + 0x632be59bd9b4e019ull * (uint64_t)(i + 1));
        h = splitmix(&x);
    }
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix(&x);
    r->has_spare = 0;
    r->spare = 0.0;
}

static uint64_t rotl(uint64_t v, int k) { return (v << k) | (v >> (64 - k)); }

static uint64_t rng_next(rng *r)
{
    uint64_t *s = r->s;
    uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

/* Uniform on [0, 1). */
static double rng_unif(rng *r) { return (double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0); }

static double rng_norm(rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double u, v, s;
    do {
        u = 2.0 * rng_unif(r) - 1.0;
        v = 2.0 * rng_unif(r) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    double f = sqrt(-2.0 * log(s) / s);
    r->spare = v * f;
    r->has_spare = 1;
    return u * f;
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* A normal draw kept inside [lo, hi] (clipped: the tails matter less than the ranges). */
static double draw(rng *r, double mean, double sd, double lo, double hi)
{
    return clampd(mean + sd * rng_norm(r), lo, hi);
}

enum { STREAM_PITCHER = 1, STREAM_TRIAL, STREAM_NOISE, STREAM_GAPS, STREAM_ANALOG, STREAM_EMG };

/* ---- velocity bumps and coordinates --------------------------------------------------- */
typedef struct bump {
    double a, c, b, v;
    int p;
} bump;

typedef struct coord {
    double q0;
    int nb, ns;
    bump b[SYNTH_MAX_BUMPS];
    double amp[SYNTH_MAX_SINES], w[SYNTH_MAX_SINES], ph[SYNTH_MAX_SINES];
} coord;

static double shape_phi(int p) { return p == 1 ? 0.5 : 0.375; }

static double shape_g(double u, int p)
{
    double s = sin(0.5 * SYNTH_PI * u), s2 = s * s;
    return p == 1 ? s2 : s2 * s2;
}

/* Integral of shape_g from 0 to u (closed forms of sin^2 and sin^4). */
static double shape_G(double u, int p)
{
    if (p == 1)
        return 0.5 * u - sin(SYNTH_PI * u) / (2.0 * SYNTH_PI);
    return 0.375 * u - sin(SYNTH_PI * u) / (2.0 * SYNTH_PI) + sin(2.0 * SYNTH_PI * u) / (16.0 * SYNTH_PI);
}

static void coord_init(coord *q, double q0)
{
    memset(q, 0, sizeof *q);
    q->q0 = q0;
}

/* The peak instant is kept strictly inside (a, b): the generator's draws are clipped so
 * that this never moves a designed peak; it only protects the shape's algebra. */
static void coord_peak(coord *q, double a, double c, double b, double v, int p)
{
    if (q->nb >= SYNTH_MAX_BUMPS)
        return;
    if (b < a + 1e-3)
        b = a + 1e-3;
    double lo = a + 0.02 * (b - a), hi = b - 0.02 * (b - a);
    q->b[q->nb++] = (bump){a, clampd(c, lo, hi), b, v, p};
}

/* A bump whose whole integral is I. */
static void coord_move(coord *q, double a, double c, double b, double I, int p)
{
    if (b < a + 1e-3)
        b = a + 1e-3;
    coord_peak(q, a, c, b, I / (shape_phi(p) * (b - a)), p);
}

static void coord_sine(coord *q, double amp, double period, double phase)
{
    if (q->ns >= SYNTH_MAX_SINES)
        return;
    q->amp[q->ns] = amp;
    q->w[q->ns] = 2.0 * SYNTH_PI / period;
    q->ph[q->ns++] = phase;
}

static void coord_eval(const coord *q, double t, double *val, double *vel)
{
    double x = q->q0, dx = 0.0;
    for (int i = 0; i < q->nb; i++) {
        const bump *k = &q->b[i];
        double phi = shape_phi(k->p);
        if (t <= k->a)
            continue;
        if (t < k->c) {
            double u = (t - k->a) / (k->c - k->a);
            x += k->v * (k->c - k->a) * shape_G(u, k->p);
            dx += k->v * shape_g(u, k->p);
        } else if (t < k->b) {
            double u = (k->b - t) / (k->b - k->c);
            x += k->v * ((k->c - k->a) * phi + (k->b - k->c) * (phi - shape_G(u, k->p)));
            dx += k->v * shape_g(u, k->p);
        } else {
            x += k->v * phi * (k->b - k->a);
        }
    }
    for (int i = 0; i < q->ns; i++) {
        x += q->amp[i] * sin(q->w[i] * t + q->ph[i]);
        dx += q->amp[i] * q->w[i] * cos(q->w[i] * t + q->ph[i]);
    }
    *val = x;
    if (vel)
        *vel = dx;
}

static double coord_at(const coord *q, double t)
{
    double v;
    coord_eval(q, t, &v, NULL);
    return v;
}

/* ---- small rotation algebra (row-major 3x3) ------------------------------------------- */
static void rot_x(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    memcpy(R, M, sizeof M);
}
static void rot_y(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}
static void rot_z(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    double M[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, M, sizeof M);
}
static void mat_mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            T[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
    memcpy(C, T, sizeof T);
}
/* R = Ra(q1) Rb(q2) Rc(q3) for the axes given (0 x, 1 y, 2 z). */
static void seq3(int a, int b, int c, double q1, double q2, double q3, double R[9])
{
    void (*f[3])(double, double *) = {rot_x, rot_y, rot_z};
    double A[9], B[9], C[9];
    f[a](q1, A);
    f[b](q2, B);
    f[c](q3, C);
    mat_mul(A, B, R);
    mat_mul(R, C, R);
}
/* out = o + R l */
static void place(const double o[3], const double R[9], const double l[3], double out[3])
{
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = o[i] + R[3 * i] * l[0] + R[3 * i + 1] * l[1] + R[3 * i + 2] * l[2];
    memcpy(out, r, sizeof r);
}
static void col(const double R[9], int k, double v[3])
{
    v[0] = R[k];
    v[1] = R[3 + k];
    v[2] = R[6 + k];
}
static void axpy(double out[3], const double p[3], double s, const double d[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = p[i] + s * d[i];
}
static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
static void cross3(const double a[3], const double b[3], double c[3])
{
    double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(c, r, sizeof r);
}
static void unit3(double v[3])
{
    double n = norm3(v);
    if (n > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= n;
}
/* Rodrigues rotation of v about the unit axis k by angle a. */
static void rodrigues(const double k[3], double a, const double v[3], double out[3])
{
    double kv[3], c = cos(a), s = sin(a), d = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    cross3(k, v, kv);
    for (int i = 0; i < 3; i++)
        out[i] = v[i] * c + kv[i] * s + k[i] * d * (1.0 - c);
}

/* ---- markers --------------------------------------------------------------------------- */
enum {
    M_LFHD, M_RFHD, M_LBHD, M_RBHD, M_C7, M_T10, M_STRN, M_CLAV, M_LSHO, M_LUPA, M_LELB, M_LWRA,
    M_LWRB, M_LFIN, M_RSAC, M_RSAA, M_RSPC, M_RELB, M_REMP, M_RLOA, M_RWRA, M_RWRB, M_RFIN,
    M_LPSI, M_RPSI, M_LASI, M_RASI, M_LTHI, M_LKNE, M_LTIB, M_LANK, M_LTOE, M_LHEE, M_RTHI,
    M_RKNE, M_RTIB, M_RANK, M_RTOE, M_RHEE, M_BALL1, M_BALL2
};
static const char *const right_names[SYNTH_NPOINTS] = {
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "STRN", "CLAV", "LSHO", "LUPA", "LELB", "LWRA",
    "LWRB", "LFIN", "RSAC", "RSAA", "RSPC", "RELB", "REMP", "RLOA", "RWRA", "RWRB", "RFIN",
    "LPSI", "RPSI", "LASI", "RASI", "LTHI", "LKNE", "LTIB", "LANK", "LTOE", "LHEE", "RTHI",
    "RKNE", "RTIB", "RANK", "RTOE", "RHEE", "BALL1", "BALL2"};
/* A left-hander's labels: the throwing arm is L*, its acromion LSAC; the glove side's
 * acromion RSHO (importers/names.h reads LSAC as LSHO and RSHO as RSAC). */
static const char *const left_names[SYNTH_NPOINTS] = {
    "RFHD", "LFHD", "RBHD", "LBHD", "C7", "T10", "STRN", "CLAV", "RSHO", "RUPA", "RELB", "RWRA",
    "RWRB", "RFIN", "LSAC", "LSAA", "LSPC", "LELB", "LEMP", "LLOA", "LWRA", "LWRB", "LFIN",
    "RPSI", "LPSI", "RASI", "LASI", "RTHI", "RKNE", "RTIB", "RANK", "RTOE", "RHEE", "LTHI",
    "LKNE", "LTIB", "LANK", "LTOE", "LHEE", "BALL1", "BALL2"};

static const char *const q_names[SYNTH_NQ] = {
    "trunk_x_m", "trunk_y_m", "trunk_z_m", "trunk_tilt_rad", "trunk_lean_rad", "trunk_rotation_rad",
    "gh_abduction_rad", "gh_horizontal_abduction_rad", "gh_axial_rotation_rad", "elbow_flexion_rad",
    "wrist_flexion_rad", "wrist_ulnar_deviation_rad", "wrist_pronation_rad"};

const char *synth_q_name(size_t i) { return i < SYNTH_NQ ? q_names[i] : NULL; }

/* ---- the cohort ------------------------------------------------------------------------ */
/* A pitcher: what subjects.csv says plus his own mechanics (the random effects). */
typedef struct pitcher_fx {
    synth_pitcher pub;
    double shoulder_w, ghjc_up;
    double speed_ff, type_speed[SYNTH_NTYPES];
    double t_fc_br, t_mer_br, br_pct, q_mer, v_ir, v_ext;
    double elbow_fc, elbow_end, abd, hz_fc, hz_br, tilt0, tilt_I, lean_I, rot0, rot_I, pron0;
    double stride, lift_s, lift_h, land_y;
    double design_cb_lean, design_mer_per_lean; /* synth_options' designed effects */
} pitcher_fx;

struct synth_cohort {
    synth_options o;
    char date[32];
    size_t n;
    pitcher_fx *p;
};

void synth_options_default(synth_options *o)
{
    memset(o, 0, sizeof *o);
    o->n_pitchers = 33;
    o->type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB);
    o->pitches = 3;
    o->seed = 1;
    o->noise_m = 0.0005;
    o->gap_probability = 0.02;
    o->max_gap = 10;
    o->left_fraction = 0.15;
}

static void draw_pitcher(const synth_options *o, size_t i, pitcher_fx *p)
{
    rng r;
    rng_seed(&r, o->seed, STREAM_PITCHER, i, 0, 0);
    memset(p, 0, sizeof *p);
    synth_pitcher *a = &p->pub;
    snprintf(a->code, sizeof a->code, "P%03u", (unsigned)(i + 1));
    a->left = rng_unif(&r) < o->left_fraction;
    double H = a->height_m = draw(&r, 1.87, 0.06, 1.70, 2.05);
    a->mass_kg = draw(&r, 25.8, 2.0, 21.5, 31.0) * H * H;
    a->age_years = 18.5 + 4.0 * rng_unif(&r);
    a->upper_arm_m = 0.186 * H * draw(&r, 1.0, 0.03, 0.92, 1.08);
    a->forearm_m = 0.146 * H * draw(&r, 1.0, 0.03, 0.92, 1.08);
    a->hand_m = 0.108 * H * draw(&r, 1.0, 0.03, 0.92, 1.08);
    a->elbow_width_m = 0.0405 * H * draw(&r, 1.0, 0.05, 0.88, 1.12);
    a->wrist_width_m = 0.031 * H * draw(&r, 1.0, 0.05, 0.88, 1.12);
    p->shoulder_w = 0.095 * H * draw(&r, 1.0, 0.04, 0.9, 1.1);
    p->ghjc_up = 0.075 * H * draw(&r, 1.0, 0.05, 0.88, 1.12);
    p->speed_ff = draw(&r, 38.8, 1.5, 34.5, 42.5);
    for (int t = 0; t < SYNTH_NTYPES; t++)
        p->type_speed[t] = draw(&r, 0.0, 0.6, -1.5, 1.5);
    p->t_fc_br = draw(&r, 0.145, 0.009, 0.125, 0.165);
    p->t_mer_br = draw(&r, 0.036, 0.003, 0.028, 0.044);
    p->br_pct = draw(&r, 0.72, 0.018, 0.685, 0.76);
    p->q_mer = draw(&r, -172.0, 3.0, -178.0, -167.0);
    p->v_ir = draw(&r, 5750.0, 250.0, 5100.0, 6400.0);
    p->v_ext = draw(&r, 2500.0, 100.0, 2250.0, 2750.0);
    p->elbow_fc = draw(&r, 91.0, 2.5, 86.0, 96.0);
    p->elbow_end = draw(&r, 6.0, 2.0, 3.0, 11.0);
    p->abd = draw(&r, 93.0, 5.0, 80.0, 105.0);
    p->hz_fc = draw(&r, 24.0, 6.0, 10.0, 40.0);
    p->hz_br = draw(&r, -12.0, 4.0, -22.0, -2.0);
    p->tilt0 = draw(&r, -3.0, 2.0, -8.0, 2.0);
    p->tilt_I = draw(&r, 38.5, 4.0, 28.5, 48.5);
    p->lean_I = draw(&r, 24.0, 5.0, 12.0, 36.0);
    p->rot0 = draw(&r, -88.0, 4.0, -98.0, -78.0);
    p->rot_I = draw(&r, 157.0, 4.0, 151.0, 167.0);
    p->pron0 = draw(&r, 55.0, 6.0, 40.0, 70.0);
    p->stride = H * draw(&r, 0.80, 0.035, 0.70, 0.90);
    p->lift_s = draw(&r, 0.45, 0.04, 0.36, 0.55);
    p->lift_h = (H / 1.87) * draw(&r, 0.42, 0.05, 0.30, 0.55);
    p->land_y = draw(&r, 0.0, 0.05, -0.12, 0.12);
    p->design_cb_lean = o->design_cb_lean_deg;
    p->design_mer_per_lean = o->design_mer_per_lean;
}

int synth_cohort_alloc(const synth_options *o, synth_cohort **out, synth_error *err)
{
    if (!out)
        return fail(err, SYNTH_E_ARG, "synth_cohort_alloc: NULL out");
    *out = NULL;
    if (!o)
        return fail(err, SYNTH_E_ARG, "synth_cohort_alloc: NULL options");
    if (o->n_pitchers < 1 || o->n_pitchers > 999)
        return fail(err, SYNTH_E_ARG, "number of pitchers must be 1..999 (got %zu)", o->n_pitchers);
    if (!o->type_mask || (o->type_mask >> SYNTH_NTYPES))
        return fail(err, SYNTH_E_ARG, "pitch types: the set is empty or holds unknown types");
    if (o->pitches < 1 || o->pitches > 99)
        return fail(err, SYNTH_E_ARG, "pitches per type must be 1..99 (got %zu)", o->pitches);
    if (!(o->noise_m >= 0.0 && o->noise_m <= 0.01))
        return fail(err, SYNTH_E_ARG, "marker noise must be 0..0.01 m");
    if (!(o->gap_probability >= 0.0 && o->gap_probability <= 1.0))
        return fail(err, SYNTH_E_ARG, "gap probability must be 0..1");
    if (o->gap_probability > 0.0 && (o->max_gap < 2 || o->max_gap > 100))
        return fail(err, SYNTH_E_ARG, "max_gap must be 2..100 frames when gaps are made");
    if (!(o->left_fraction >= 0.0 && o->left_fraction <= 1.0))
        return fail(err, SYNTH_E_ARG, "left-handed fraction must be 0..1");
    if (o->threads < 0 || o->threads > SYNTH_MAX_THREADS)
        return fail(err, SYNTH_E_ARG, "threads must be 0..256");
    const char *date = o->session_date ? o->session_date : "2026-01-15";
    if (strlen(date) >= 32 || strpbrk(date, ",\"\n\r"))
        return fail(err, SYNTH_E_ARG, "session date must be short plain text");
    synth_cohort *c = calloc(1, sizeof *c);
    if (!c || !(c->p = calloc(o->n_pitchers, sizeof *c->p))) {
        free(c);
        return fail(err, SYNTH_E_NOMEM, "out of memory for %zu pitchers", o->n_pitchers);
    }
    c->o = *o;
    snprintf(c->date, sizeof c->date, "%s", date);
    c->o.session_date = c->date;
    c->n = o->n_pitchers;
    for (size_t i = 0; i < c->n; i++)
        draw_pitcher(o, i, &c->p[i]);
    *out = c;
    return SYNTH_OK;
}

void synth_cohort_free(synth_cohort *c)
{
    if (!c)
        return;
    free(c->p);
    free(c);
}

size_t synth_cohort_npitchers(const synth_cohort *c) { return c ? c->n : 0; }

const synth_pitcher *synth_cohort_pitcher(const synth_cohort *c, size_t i)
{
    return c && i < c->n ? &c->p[i].pub : NULL;
}

/* ---- the plan of one trial: every coordinate as a function of time --------------------- */
enum { G_ABD, G_HZ, G_AX, G_FLEX, G_N };   /* glove arm */
enum { F_X, F_Y, F_Z, F_YAW, F_PITCH, F_N }; /* one foot: ankle centre, toe direction */

typedef struct plan {
    int model;
    double s;                    /* height / 1.87: scales the body's offsets */
    coord q[SYNTH_NQ];           /* in m and deg (converted at the edge) */
    coord glove[G_N];
    coord lead[F_N], pivot[F_N];
    double pelvis_lead_s;        /* pelvis rotation leads the trunk's by this much */
    coord pelvis_dx;             /* the pelvis's lag behind the trunk origin's travel, m */
    double ghjc[3];              /* trunk frame */
    double trunk_m[4][3];        /* C7, T10, CLAV, STRN in the trunk frame */
    double L4, L5, L7, ew, ww, thigh, shank;
    /* ball */
    int ball;
    double t_rel, speed, dir[3], spin_axis[3], omega, rel_c[3], rel_e[3];
    /* The internal rotation from MER to MIR, sampled (deg/s at ir_t0 + k ir_dt; added to the
     * axial coordinate's bumps): the rate that keeps the forearm's angular momentum about the
     * humerus smooth while the elbow extends (plan_ir). */
    size_t ir_n;
    double ir_t0, ir_dt, ir_v[SYNTH_IR_SAMPLES], ir_x[SYNTH_IR_SAMPLES];
} plan;

/* The body-fixed geometry shared by pitch and model trials. */
static void plan_body(const pitcher_fx *p, plan *P)
{
    const synth_pitcher *a = &p->pub;
    double s = P->s = a->height_m / 1.87;
    /* Trunk markers in the sagittal plane of T: C7 and T10 on a line parallel to Z_T, T10-CLAV
     * and C7-STRN through the origin, so the MODEL.md origin (midpoint of the two lines'
     * closest points) is exactly the trunk origin. */
    double b = 0.09 * s, c1 = 0.17 * s, c2 = 0.11 * s;
    double tm[4][3] = {{-b, 0, c1}, {-b, 0, -c2}, {b, 0, c2}, {0.75 * b, 0, -0.75 * c1}};
    memcpy(P->trunk_m, tm, sizeof tm);
    P->ghjc[0] = 0.0;
    P->ghjc[1] = -p->shoulder_w;
    P->ghjc[2] = p->ghjc_up;
    P->L4 = a->upper_arm_m;
    P->L5 = a->forearm_m;
    P->L7 = a->hand_m;
    P->ew = a->elbow_width_m;
    P->ww = a->wrist_width_m;
    P->thigh = 0.245 * a->height_m;
    P->shank = 0.246 * a->height_m;
    P->pelvis_lead_s = 0.04;
}

/* The plan of a pitch.  Times are relative to foot contact tc until shifted; L = leg lift,
 * M = MER, R = release, I = MIR (all relative). */
static void plan_pitch(const pitcher_fx *p, int type, rng *r, double tc, plan *P, double *speed_out,
                       double times[4])
{
    const type_fx *tf = &type_table[type];
    memset(P, 0, sizeof *P);
    plan_body(p, P);
    double s = P->s, H = p->pub.height_m;
    double expected = p->speed_ff + tf->dspeed + p->type_speed[type];
    double speed = expected + 0.45 * rng_norm(r);
    double fspeed = 1.0 + 0.5 * (speed - expected) / expected;
    double t_fc_br = clampd(p->t_fc_br + tf->dt_fc_br + 0.003 * rng_norm(r), 0.122, 0.168);
    double t_mer_br = clampd(p->t_mer_br + 0.0015 * rng_norm(r), 0.026, 0.046);
    double br_pct = clampd(p->br_pct + 0.008 * rng_norm(r), 0.68, 0.76);
    double q_mer0 = p->q_mer + 1.0 * rng_norm(r) + (type == SYNTH_CB ? 1.5 : 0.0);
    double q_mer = clampd(q_mer0, -179.0, -165.6);
    double v_ir = clampd(p->v_ir * tf->ir * fspeed + 120.0 * rng_norm(r), 4400.0, 7900.0);
    double v_ext = clampd(p->v_ext * tf->ext * fspeed + 50.0 * rng_norm(r), 2100.0, 2850.0);
    double L = -clampd(p->lift_s + 0.015 * rng_norm(r), 0.34, 0.57);
    double R = t_fc_br, M = R - t_mer_br, I = t_fc_br / br_pct;
    double j1 = rng_norm(r), j2 = rng_norm(r), j3 = rng_norm(r), j4 = rng_norm(r), j5 = rng_norm(r);
    double j6 = rng_norm(r), j7 = rng_norm(r);
    coord *q = P->q;

    /* Trunk origin: forward through the stride, down into it, on down in follow-through; a
     * second forward push peaking 10 ms after release keeps it moving at about 3 m/s there
     * (the body's forward speed in real pitchers), which adds to the hand's speed without
     * loading the arm (file comment, "Loads"). */
    double stride = p->stride * (1.0 + 0.01 * j1);
    coord_init(&q[SYNTH_Q_TRUNK_X], 0.05 * s);
    coord_move(&q[SYNTH_Q_TRUNK_X], L - 0.05, -0.02, R + 0.25, 0.76 * stride, 2);
    coord_move(&q[SYNTH_Q_TRUNK_X], -0.05, R + 0.01, R + 0.30, 0.35 * s, 1);
    /* The pelvis follows a gentler push (0.05 body scale, peaking 20 ms before release), so
     * the trunk pivots forward over a braced lead leg rather than carrying the hips on. */
    coord_init(&P->pelvis_dx, 0.0);
    coord_move(&P->pelvis_dx, -0.05, R - 0.02, R + 0.15, 0.05 * s, 1);
    coord_move(&P->pelvis_dx, -0.05, R + 0.01, R + 0.30, -0.35 * s, 1);
    coord_init(&q[SYNTH_Q_TRUNK_Y], 0.0);
    coord_move(&q[SYNTH_Q_TRUNK_Y], L, 0.0, R + 0.2, -0.03 * s, 1);
    coord_init(&q[SYNTH_Q_TRUNK_Z], 0.735 * H);
    coord_move(&q[SYNTH_Q_TRUNK_Z], L - 0.25, L - 0.05, L + 0.05, 0.02 * s, 1);
    coord_move(&q[SYNTH_Q_TRUNK_Z], L + 0.05, -0.05, 0.10, -0.30 * s, 1);
    coord_move(&q[SYNTH_Q_TRUNK_Z], R, R + 0.12, R + 0.35, -0.08 * s, 1);
    /* Trunk angles (deg): lean to the glove side by release; forward tilt from contact,
     * fastest (about 220 deg/s) 12 ms before release and faster still just after it (it
     * carries the arm forward and down once the ball is gone); rotation from the closed set
     * position (-90) past facing the plate, peaking near 1,100 deg/s 20 ms after contact.
     * The rotation starts 150 ms before contact, so it speeds up over 170 ms rather than all
     * in early cocking: the tangential push of the trunk on the arm, with the forearm upright,
     * is most of the cocking horizontal-adduction and internal-rotation moments, and a later
     * rotation raises them past 120 N m (file comment, "Loads"). */
    coord_init(&q[SYNTH_Q_TILT], p->tilt0);
    coord_move(&q[SYNTH_Q_TILT], 0.0, R - 0.012, R + 0.20, p->tilt_I + 1.5 * j2, 1);
    coord_move(&q[SYNTH_Q_TILT], R, R + 0.025, R + 0.15, 15.5, 1);
    coord_init(&q[SYNTH_Q_LEAN], -3.0);
    coord_move(&q[SYNTH_Q_LEAN], -0.10, 0.07, 0.26, p->lean_I + 1.5 * j3 + (type == SYNTH_CB ? p->design_cb_lean : 0.0), 2);
    /* The designed dependence of MER on the lean at release (external rotation is -q); the
     * clamp keeps its bound away from the +-180 deg wrap but lets MER fall below 165.6 deg
     * of external rotation, so that the designed relation holds for (almost) every pitch. */
    if (p->design_mer_per_lean != 0.0)
        q_mer = clampd(q_mer0 - p->design_mer_per_lean * (coord_at(&q[SYNTH_Q_LEAN], R) - SYNTH_DESIGN_LEAN_REF_DEG),
                       -179.0, -150.0);
    coord_init(&q[SYNTH_Q_ROTATION], p->rot0);
    coord_move(&q[SYNTH_Q_ROTATION], L - 0.25, L, L + 0.25, -8.0, 1);
    coord_move(&q[SYNTH_Q_ROTATION], -0.15, 0.02, 0.225, p->rot_I + 3.0 * j4, 2);
    /* GH abduction: the arm comes up out of the glove to about 90 deg by foot contact and
     * falls by 81 deg in follow-through, from 26 ms after release. */
    coord_init(&q[SYNTH_Q_ABDUCTION], 25.0);
    coord_move(&q[SYNTH_Q_ABDUCTION], L, L + 0.2, -0.02, p->abd + 1.5 * j5 - 25.0, 1);
    coord_move(&q[SYNTH_Q_ABDUCTION], R + 0.026, R + 0.066, R + 0.30, -81.0, 1);
    /* Horizontal abduction: behind the trunk at contact, forward from 50 ms before it
     * (peak rate 120 ms before MER) to release, then across the chest from release at up to
     * about 1,000 deg/s (peaking 22 ms after it): with the abduction's fall and the tilt, the
     * arm's sweep takes over the hand's speed as the internal rotation stops (a hand stopped
     * within 30 ms of release is a horizontal-abduction moment of several hundred N m).  The
     * sweep ends at -84 deg whatever the angle at release: short of -90, where the X-Y-Z
     * sequence locks and the measured angle's noise grows (-86 already costs the imported
     * horizontal abduction 0.5 deg rms). */
    double hz_fc = p->hz_fc + 2.0 * j6;
    coord_init(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], -35.0);
    coord_move(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], L, L + 0.22, -0.01, hz_fc + 35.0, 1);
    coord_move(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], -0.05, M - 0.12, R, p->hz_br - hz_fc, 1);
    coord_move(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], R, R + 0.0225, R + 0.139, -84.0 - p->hz_br, 1);
    /* Axial rotation: external rotation in cocking down to MER exactly at M, from 70 ms
     * before contact so its rate stays near 1,100 deg/s (an arm whipped back at 2,000 deg/s
     * with the elbow at 90 deg needs a 200 N m internal-rotation moment), peaking 100 ms
     * before MER and slowing gently into it; the internal rotation from M to MIR exactly at
     * I is the sampled table below; then the arm's return in follow-through. */
    coord *ax = &q[SYNTH_Q_AXIAL];
    coord_init(ax, -15.0);
    coord_move(ax, L, L + 0.2, 0.0, -30.0, 1);
    coord_move(ax, -0.07, M - 0.10, M, q_mer + 45.0, 1);
    coord_move(ax, I, I + 0.04, I + 0.20, -25.0, 1);
    /* Elbow: about 90 deg at contact, flexing 8 deg more into MER (90-100 there, Fleisig et
     * al. 1995), then one extension at v_ext (the type's and pitch's arm speed) peaking 8 ms
     * before release and ending 19 ms after it nearly straight (elbow_end), flexing again in
     * follow-through.  The extension starts where v_ext and the range put it, at MER or
     * before.  The internal rotation's peak follows the extension's end, so the fast
     * rotation meets a nearly straight arm: the forearm and hand circling the humeral axis
     * at 80-100 rad/s pull on the shoulder with m w^2 r, and r is the elbow's flexion (file
     * comment, "Loads"). */
    double e_fc = p->elbow_fc + 1.5 * j7, e_start = e_fc + 8.0;
    coord *el = &q[SYNTH_Q_ELBOW_FLEXION];
    coord_init(el, 105.0);
    coord_move(el, L, L + 0.2, 0.0, e_fc - 105.0, 1);
    double e_end = clampd(p->elbow_end + 1.5 * rng_norm(r), 3.0, 14.0);
    double eb = R + 0.019, ea = fmin(eb - (e_start - e_end) / (shape_phi(1) * v_ext), M), ec = R - 0.008;
    coord_move(el, 0.0, 0.5 * ea, ea, e_start - e_fc, 1);
    coord_move(el, ea, ec, eb, e_end - e_start, 1);
    coord_move(el, eb + 0.06, eb + 0.085, eb + 0.30, 50.0, 1);
    /* Internal rotation, MER to MIR: the forearm, hand and ball, with the elbow bent by
     * theta, have a moment of inertia about the humerus of about A (sin^2(theta) + b), so
     * the angular momentum h = I w is what the shoulder's internal-rotation moment has to
     * build.  h rises smoothly (sin^2) from MER to its peak 12 ms before release and falls
     * back to 0 at MIR; the rate is h / I, scaled to peak at v_ir, so the rotation speeds up
     * as the elbow extends (the arm's whip) and peaks about 10 ms after release, where the
     * elbow is nearly straight.  b = 0.06 is larger than the segments' own inertia (a few
     * per cent of A) and theta is averaged over +/- 4 ms: both keep the whip as sharp as the
     * elbow's extension and no sharper (b = 0.05 moves the peak more than 12 ms past
     * release; a much smaller b gives a 10,000 rad/s^2 jerk at the elbow's last degrees;
     * 0.075 puts 50 N m more on the shoulder's transverse axes around release).  The table is sampled at 4 kHz and integrated exactly for the
     * piecewise-linear rate (pose()). */
    {
        double t0 = M, t1 = I, tp = R - 0.012;
        size_t n = (size_t)ceil((t1 - t0) * SYNTH_IR_RATE) + 1;
        if (n > SYNTH_IR_SAMPLES)
            n = SYNTH_IR_SAMPLES;
        P->ir_n = n;
        P->ir_t0 = t0;
        P->ir_dt = (t1 - t0) / (double)(n - 1);
        double vmax = 0.0;
        for (size_t k = 0; k < n; k++) {
            double t = t0 + (double)k * P->ir_dt, h;
            if (t <= tp)
                h = shape_g((t - t0) / (tp - t0), 1);
            else
                h = shape_g((t1 - t) / (t1 - tp), 1);
            /* the inertia of the elbow's angle averaged over +/- 4 ms: the whip as sharp as
             * the elbow's extension, no sharper */
            double inertia = 0.06;
            for (int j = -2; j <= 2; j++) {
                double sn = sin(coord_at(el, t + 0.002 * j) * SYNTH_DEG);
                inertia += 0.2 * sn * sn;
            }
            P->ir_v[k] = h / inertia;
            vmax = fmax(vmax, P->ir_v[k]);
        }
        P->ir_x[0] = 0.0;
        for (size_t k = 0; k < n; k++) {
            P->ir_v[k] *= v_ir / vmax;
            if (k)
                P->ir_x[k] = P->ir_x[k - 1] + 0.5 * P->ir_dt * (P->ir_v[k] + P->ir_v[k - 1]);
        }
        P->ir_v[n - 1] = 0.0;
    }
    /* Wrist: extended in cocking (most extended 20 ms before MER), flexing through release
     * at up to 2,700 deg/s peaking 25 ms before it (the hand end's speed at release is
     * partly this flexion); ulnar deviation at release. */
    coord_init(&q[SYNTH_Q_WRIST_FLEXION], -5.0);
    coord_move(&q[SYNTH_Q_WRIST_FLEXION], L, 0.0, M - 0.02, -40.0, 1);
    coord_move(&q[SYNTH_Q_WRIST_FLEXION], M - 0.02, R - 0.025, R + 0.06, 120.0, 2);
    coord_move(&q[SYNTH_Q_WRIST_FLEXION], R + 0.06, R + 0.15, R + 0.35, -15.0, 1);
    coord_init(&q[SYNTH_Q_WRIST_DEVIATION], 5.0);
    coord_move(&q[SYNTH_Q_WRIST_DEVIATION], M - 0.03, R, R + 0.08, 12.0, 1);
    /* Pronation: the pitch type sets the forearm at release; it pronates after. */
    coord_init(&q[SYNTH_Q_PRONATION], p->pron0);
    coord_move(&q[SYNTH_Q_PRONATION], L, -0.1, M, tf->pron + 3.0 * rng_norm(r), 1);
    coord_move(&q[SYNTH_Q_PRONATION], R - 0.01, R + 0.04, R + 0.15, tf->pron_after, 1);

    /* Glove arm: from the set position to pointing at the plate at contact, then tucked. */
    coord_init(&P->glove[G_ABD], 35.0);
    coord_move(&P->glove[G_ABD], L, L + 0.2, -0.05, 55.0, 1);
    coord_move(&P->glove[G_ABD], 0.0, 0.1, 0.3, -35.0, 1);
    coord_init(&P->glove[G_HZ], -70.0);
    coord_move(&P->glove[G_HZ], L, L + 0.2, -0.05, 60.0, 1);
    coord_move(&P->glove[G_HZ], 0.0, 0.12, 0.35, -55.0, 1);
    coord_init(&P->glove[G_AX], 0.0);
    coord_init(&P->glove[G_FLEX], 110.0);
    coord_move(&P->glove[G_FLEX], L, L + 0.2, -0.05, -80.0, 1);
    coord_move(&P->glove[G_FLEX], 0.0, 0.1, 0.3, 70.0, 1);

    /* Lead foot: lifted (highest at L), strides to the plate and lands at 0 at rest. */
    double lift_h = p->lift_h * (1.0 + 0.03 * rng_norm(r));
    coord_init(&P->lead[F_X], 0.35 * s);
    coord_move(&P->lead[F_X], L - 0.05, -0.12, 0.0, stride - 0.35 * s, 2);
    coord_init(&P->lead[F_Y], 0.0);
    coord_move(&P->lead[F_Y], L, -0.1, 0.0, p->land_y, 1);
    coord_init(&P->lead[F_Z], 0.08 * s);
    coord_move(&P->lead[F_Z], L - 0.30, L - 0.12, L, lift_h, 1);
    coord_move(&P->lead[F_Z], L, -0.12, 0.0, -lift_h, 2);
    coord_init(&P->lead[F_YAW], -90.0);
    coord_move(&P->lead[F_YAW], L, -0.1, 0.0, 75.0, 1);
    coord_init(&P->lead[F_PITCH], 0.0);
    coord_move(&P->lead[F_PITCH], L - 0.30, L - 0.1, L, 25.0, 1);
    coord_move(&P->lead[F_PITCH], L, -0.15, 0.0, -25.0, 1);
    /* Pivot foot: on the rubber until release, then dragged forward and lifted. */
    coord_init(&P->pivot[F_X], 0.0);
    coord_move(&P->pivot[F_X], R, R + 0.15, R + 0.45, 0.55 * s, 1);
    coord_init(&P->pivot[F_Y], -0.02 * s);
    coord_init(&P->pivot[F_Z], 0.08 * s);
    coord_move(&P->pivot[F_Z], R, R + 0.12, R + 0.30, 0.10 * s, 1);
    coord_init(&P->pivot[F_YAW], -90.0);
    coord_move(&P->pivot[F_YAW], -0.2, 0.1, R + 0.3, 50.0, 1);
    coord_init(&P->pivot[F_PITCH], 0.0);
    coord_move(&P->pivot[F_PITCH], -0.1, 0.1, R + 0.1, 25.0, 1);

    /* Shift every coordinate from contact-relative to trial time. */
    coord *all[SYNTH_NQ + G_N + 2 * F_N + 1];
    size_t n = 0;
    for (size_t i = 0; i < SYNTH_NQ; i++)
        all[n++] = &P->q[i];
    for (size_t i = 0; i < G_N; i++)
        all[n++] = &P->glove[i];
    for (size_t i = 0; i < F_N; i++) {
        all[n++] = &P->lead[i];
        all[n++] = &P->pivot[i];
    }
    all[n++] = &P->pelvis_dx;
    P->ir_t0 += tc;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < all[i]->nb; k++) {
            all[i]->b[k].a += tc;
            all[i]->b[k].c += tc;
            all[i]->b[k].b += tc;
        }

    /* The ball: released at R along the throw, slightly down, with the type's spin. */
    P->ball = 1;
    P->t_rel = tc + R;
    P->speed = speed;
    double down = (3.0 + 0.5 * rng_norm(r)) * SYNTH_DEG, side = 1.0 * rng_norm(r) * SYNTH_DEG;
    P->dir[0] = cos(down) * cos(side);
    P->dir[1] = cos(down) * sin(side);
    P->dir[2] = -sin(down);
    memcpy(P->spin_axis, tf->spin_axis, sizeof P->spin_axis);
    unit3(P->spin_axis);
    P->omega = tf->spin_rpm * 2.0 * SYNTH_PI / 60.0;
    *speed_out = speed;
    times[0] = tc + L;
    times[1] = tc + M;
    times[2] = tc + R;
    times[3] = tc + I;
}

/* The model trial: standing, the throwing arm circling through a wide cap of the sphere. */
static void plan_model(const pitcher_fx *p, plan *P)
{
    memset(P, 0, sizeof *P);
    plan_body(p, P);
    double s = P->s, H = p->pub.height_m;
    coord *q = P->q;
    coord_init(&q[SYNTH_Q_TRUNK_X], 0.3);
    coord_init(&q[SYNTH_Q_TRUNK_Y], 0.0);
    coord_init(&q[SYNTH_Q_TRUNK_Z], 0.735 * H);
    coord_init(&q[SYNTH_Q_TILT], 3.0);
    coord_init(&q[SYNTH_Q_LEAN], 0.0);
    coord_init(&q[SYNTH_Q_ROTATION], -10.0);
    coord_init(&q[SYNTH_Q_ABDUCTION], 70.0);
    coord_sine(&q[SYNTH_Q_ABDUCTION], 45.0, 2.0, 0.0);
    coord_init(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], 0.0);
    coord_sine(&q[SYNTH_Q_HORIZONTAL_ABDUCTION], 55.0, 3.1, 0.7);
    coord_init(&q[SYNTH_Q_AXIAL], -40.0);
    coord_sine(&q[SYNTH_Q_AXIAL], 40.0, 1.7, 0.3);
    coord_init(&q[SYNTH_Q_ELBOW_FLEXION], 25.0);
    coord_sine(&q[SYNTH_Q_ELBOW_FLEXION], 10.0, 2.3, 1.1);
    coord_init(&q[SYNTH_Q_WRIST_FLEXION], 5.0);
    coord_sine(&q[SYNTH_Q_WRIST_FLEXION], 10.0, 1.9, 0.0);
    coord_init(&q[SYNTH_Q_WRIST_DEVIATION], 0.0);
    coord_init(&q[SYNTH_Q_PRONATION], 20.0);
    coord_sine(&q[SYNTH_Q_PRONATION], 20.0, 2.7, 0.5);
    coord_init(&P->glove[G_ABD], 10.0);
    coord_init(&P->glove[G_HZ], 0.0);
    coord_init(&P->glove[G_AX], 0.0);
    coord_init(&P->glove[G_FLEX], 10.0);
    coord_init(&P->lead[F_X], 0.3);
    coord_init(&P->lead[F_Y], 0.12 * s);
    coord_init(&P->lead[F_Z], 0.08 * s);
    coord_init(&P->lead[F_YAW], 0.0);
    coord_init(&P->lead[F_PITCH], 0.0);
    coord_init(&P->pivot[F_X], 0.3);
    coord_init(&P->pivot[F_Y], -0.12 * s);
    coord_init(&P->pivot[F_Z], 0.08 * s);
    coord_init(&P->pivot[F_YAW], 0.0);
    coord_init(&P->pivot[F_PITCH], 0.0);
    P->model = 1;
}

/* An arm in trunk coordinates: angles (deg) abd, hz, ax, flex, wflex, dev, pron. */
typedef struct arm_pts {
    double ejc[3], elb[3], emp[3], wjc[3], wra[3], wrb[3], fin[3], upa[3], loa[3], hend[3], xw[3];
} arm_pts;

static void arm_local(const plan *P, const double ang[7], arm_pts *a)
{
    double Rh[9], Rf[9], Rw[9], Ry[9], W[9];
    double d = SYNTH_DEG;
    seq3(0, 1, 2, -ang[0] * d, ang[1] * d, ang[2] * d, Rh);
    rot_y(-ang[3] * d, Ry);
    mat_mul(Rh, Ry, Rf);
    seq3(1, 0, 2, -ang[4] * d, ang[5] * d, ang[6] * d, W);
    mat_mul(Rf, W, Rw);
    double yh[3], zh[3], yf[3], zf[3], yw[3], zw[3];
    col(Rh, 1, yh);
    col(Rh, 2, zh);
    col(Rf, 1, yf);
    col(Rf, 2, zf);
    col(Rw, 1, yw);
    col(Rw, 2, zw);
    col(Rw, 0, a->xw);
    axpy(a->ejc, P->ghjc, -P->L4, zh);
    axpy(a->elb, a->ejc, -0.5 * P->ew, yh);
    axpy(a->emp, a->ejc, 0.5 * P->ew, yh);
    axpy(a->upa, a->ejc, 0.5 * P->L4, zh);
    axpy(a->upa, a->upa, -0.045 * P->s, yh);
    axpy(a->wjc, a->ejc, -P->L5, zf);
    axpy(a->loa, a->ejc, -0.5 * P->L5, zf);
    axpy(a->loa, a->loa, -0.035 * P->s, yf);
    axpy(a->wra, a->wjc, -0.5 * P->ww, yw);
    axpy(a->wrb, a->wjc, 0.5 * P->ww, yw);
    axpy(a->fin, a->wjc, -0.5 * P->L7, zw);
    axpy(a->hend, a->wjc, -P->L7, zw);
}

/* One leg: hip and ankle centres (lab), foot yaw/pitch (deg), side +1 left / -1 right. */
static void leg_points(const plan *P, const double hip[3], const double ank[3], double yaw, double pitch,
                       int side, double out[6][3])
{
    double ps = pitch * SYNTH_DEG, ys = yaw * SYNTH_DEG;
    double f[3] = {cos(ps) * cos(ys), cos(ps) * sin(ys), -sin(ps)};
    double lft[3] = {-sin(ys), cos(ys), 0.0}, up[3];
    cross3(f, lft, up);
    double u[3] = {ank[0] - hip[0], ank[1] - hip[1], ank[2] - hip[2]};
    double dist = norm3(u);
    unit3(u);
    double fh[3] = {cos(ys), sin(ys), 0.15}, n[3], lat[3], knee[3];
    double fu = fh[0] * u[0] + fh[1] * u[1] + fh[2] * u[2];
    for (int i = 0; i < 3; i++)
        n[i] = fh[i] - fu * u[i];
    unit3(n);
    cross3(u, n, lat);
    unit3(lat);
    if (side > 0)
        for (int i = 0; i < 3; i++)
            lat[i] = -lat[i];
    double Lt = P->thigh, Ls = P->shank;
    if (dist >= Lt + Ls) {
        axpy(knee, hip, dist * Lt / (Lt + Ls), u);
    } else {
        double along = (Lt * Lt - Ls * Ls + dist * dist) / (2.0 * dist);
        double h = sqrt(fmax(Lt * Lt - along * along, 0.0));
        axpy(knee, hip, along, u);
        axpy(knee, knee, h, n);
    }
    for (int i = 0; i < 3; i++) {
        out[0][i] = 0.5 * (hip[i] + knee[i]) + 0.07 * P->s * lat[i]; /* THI */
        out[1][i] = knee[i] + 0.05 * P->s * lat[i];                   /* KNE */
        out[2][i] = 0.5 * (knee[i] + ank[i]) + 0.07 * P->s * lat[i];  /* TIB */
        out[3][i] = ank[i] + 0.035 * P->s * lat[i];                   /* ANK */
        out[4][i] = ank[i] + 0.15 * P->s * f[i] - 0.055 * P->s * up[i]; /* TOE */
        out[5][i] = ank[i] - 0.06 * P->s * f[i] - 0.04 * P->s * up[i];  /* HEE */
    }
}

/* The pose at time t: all 41 points of the right-handed image (m, lab), the truth q and
 * qdot (m, rad), the hand end and the hand's x axis (for the ball). */
static void pose(const plan *P, double t, double pts[SYNTH_NPOINTS][3], double q[SYNTH_NQ],
                 double qd[SYNTH_NQ], double hend[3], double xw[3])
{
    double qq[SYNTH_NQ], vv[SYNTH_NQ];
    for (size_t i = 0; i < SYNTH_NQ; i++)
        coord_eval(&P->q[i], t, &qq[i], &vv[i]);
    if (P->ir_n) {
        double u = (t - P->ir_t0) / P->ir_dt;
        if (u >= (double)(P->ir_n - 1)) {
            qq[SYNTH_Q_AXIAL] += P->ir_x[P->ir_n - 1];
        } else if (u > 0.0) {
            size_t k = (size_t)u;
            double tau = (u - (double)k) * P->ir_dt, dv = (P->ir_v[k + 1] - P->ir_v[k]) / P->ir_dt;
            qq[SYNTH_Q_AXIAL] += P->ir_x[k] + P->ir_v[k] * tau + 0.5 * dv * tau * tau;
            vv[SYNTH_Q_AXIAL] += P->ir_v[k] + dv * tau;
        }
    }
    double d = SYNTH_DEG;
    if (q)
        for (size_t i = 0; i < SYNTH_NQ; i++) {
            q[i] = i < 3 ? qq[i] : qq[i] * d;
            qd[i] = i < 3 ? vv[i] : vv[i] * d;
        }
    double O[3] = {qq[0], qq[1], qq[2]}, RT[9];
    seq3(1, 0, 2, qq[SYNTH_Q_TILT] * d, -qq[SYNTH_Q_LEAN] * d, qq[SYNTH_Q_ROTATION] * d, RT);
    double s = P->s;
    /* trunk */
    place(O, RT, P->trunk_m[0], pts[M_C7]);
    place(O, RT, P->trunk_m[1], pts[M_T10]);
    place(O, RT, P->trunk_m[2], pts[M_CLAV]);
    place(O, RT, P->trunk_m[3], pts[M_STRN]);
    /* shoulder cluster, fixed in the trunk (no scapula segment, MODEL.md 4) */
    const double *g = P->ghjc;
    double sac[3] = {g[0], g[1] + 0.01 * s, g[2] + 0.055 * s};
    double saa[3] = {g[0] - 0.045 * s, g[1] - 0.02 * s, g[2] + 0.04 * s};
    double spc[3] = {g[0] + 0.045 * s, g[1] + 0.03 * s, g[2] + 0.01 * s};
    double sho[3] = {sac[0], -sac[1], sac[2]};
    place(O, RT, sac, pts[M_RSAC]);
    place(O, RT, saa, pts[M_RSAA]);
    place(O, RT, spc, pts[M_RSPC]);
    place(O, RT, sho, pts[M_LSHO]);
    /* throwing arm */
    double ang[7];
    for (int i = 0; i < 7; i++)
        ang[i] = qq[SYNTH_Q_ABDUCTION + i];
    arm_pts a;
    arm_local(P, ang, &a);
    place(O, RT, a.elb, pts[M_RELB]);
    place(O, RT, a.emp, pts[M_REMP]);
    place(O, RT, a.loa, pts[M_RLOA]);
    place(O, RT, a.wra, pts[M_RWRA]);
    place(O, RT, a.wrb, pts[M_RWRB]);
    place(O, RT, a.fin, pts[M_RFIN]);
    place(O, RT, a.hend, hend);
    double zero[3] = {0, 0, 0};
    place(zero, RT, a.xw, xw);
    /* glove arm: the same chain in the trunk's mirror (trunk Y negated) */
    double gang[7] = {coord_at(&P->glove[G_ABD], t), coord_at(&P->glove[G_HZ], t),
                      coord_at(&P->glove[G_AX], t), coord_at(&P->glove[G_FLEX], t), 0, 0, 0};
    arm_pts b;
    arm_local(P, gang, &b);
    double *gl[5] = {b.upa, b.elb, b.wra, b.wrb, b.fin};
    int gi[5] = {M_LUPA, M_LELB, M_LWRA, M_LWRB, M_LFIN};
    for (int i = 0; i < 5; i++) {
        double m[3] = {gl[i][0], -gl[i][1], gl[i][2]};
        place(O, RT, m, pts[gi[i]]);
    }
    /* head: mostly facing the plate whatever the trunk does */
    double Rh[9], hc[3], neck[3] = {0, 0, 0.21 * s}, up[3] = {0.02 * s, 0, 0.09 * s};
    seq3(1, 0, 2, 0.5 * qq[SYNTH_Q_TILT] * d, -0.5 * qq[SYNTH_Q_LEAN] * d, 0.2 * qq[SYNTH_Q_ROTATION] * d, Rh);
    place(O, RT, neck, hc);
    place(hc, Rh, up, hc);
    double hd[4][3] = {{0.09 * s, 0.065 * s, 0.03 * s}, {0.09 * s, -0.065 * s, 0.03 * s},
                       {-0.09 * s, 0.065 * s, 0.03 * s}, {-0.09 * s, -0.065 * s, 0.03 * s}};
    for (int i = 0; i < 4; i++)
        place(hc, Rh, hd[i], pts[M_LFHD + i]);
    /* pelvis: below the trunk, the trunk pivoting over it; its rotation leads the trunk's */
    double Rtl[9], Pc[3], Rp[9], down[3] = {0, 0, -0.25 * s};
    seq3(1, 0, 2, qq[SYNTH_Q_TILT] * d, -qq[SYNTH_Q_LEAN] * d, 0.0, Rtl);
    place(O, Rtl, down, Pc);
    Pc[0] += coord_at(&P->pelvis_dx, t);
    double rot_p = coord_at(&P->q[SYNTH_Q_ROTATION], t + P->pelvis_lead_s);
    seq3(1, 0, 2, 0.3 * qq[SYNTH_Q_TILT] * d, 0.0, rot_p * d, Rp);
    double pv[4][3] = {{-0.10 * s, 0.045 * s, 0.06 * s}, {-0.10 * s, -0.045 * s, 0.06 * s},
                       {0.07 * s, 0.125 * s, 0.03 * s}, {0.07 * s, -0.125 * s, 0.03 * s}};
    for (int i = 0; i < 4; i++)
        place(Pc, Rp, pv[i], pts[M_LPSI + i]);
    double hipl[3], hipr[3], hl[3] = {0, 0.085 * s, -0.07 * s}, hr[3] = {0, -0.085 * s, -0.07 * s};
    place(Pc, Rp, hl, hipl);
    place(Pc, Rp, hr, hipr);
    /* a foot pitched toe-down pivots about its toe, which stays where it was */
    double pl = coord_at(&P->lead[F_PITCH], t), pr = coord_at(&P->pivot[F_PITCH], t);
    double lift_l = s * (0.15 * sin(pl * d) + 0.055 * (cos(pl * d) - 1.0));
    double lift_r = s * (0.15 * sin(pr * d) + 0.055 * (cos(pr * d) - 1.0));
    double la[3] = {coord_at(&P->lead[F_X], t), coord_at(&P->lead[F_Y], t), coord_at(&P->lead[F_Z], t) + lift_l};
    double ra[3] = {coord_at(&P->pivot[F_X], t), coord_at(&P->pivot[F_Y], t), coord_at(&P->pivot[F_Z], t) + lift_r};
    double legl[6][3], legr[6][3];
    leg_points(P, hipl, la, coord_at(&P->lead[F_YAW], t), pl, 1, legl);
    leg_points(P, hipr, ra, coord_at(&P->pivot[F_YAW], t), pr, -1, legr);
    memcpy(pts[M_LTHI], legl, sizeof legl);
    memcpy(pts[M_RTHI], legr, sizeof legr);
    /* ball: riding at the hand end (centroid of the two markers) until release */
    if (P->ball) {
        if (t <= P->t_rel) {
            axpy(pts[M_BALL1], hend, SYNTH_BALL_RADIUS, xw);
            axpy(pts[M_BALL2], hend, -SYNTH_BALL_RADIUS, xw);
        } else {
            double dt = t - P->t_rel, c[3], e[3];
            axpy(c, P->rel_c, P->speed * dt, P->dir);
            c[2] -= 0.5 * SYNTH_GRAVITY * dt * dt;
            double dc[3] = {c[0] - P->rel_c[0], c[1] - P->rel_c[1], c[2] - P->rel_c[2]};
            if (norm3(dc) > SYNTH_BALL_RANGE_M) {
                for (int i = 0; i < 3; i++)
                    pts[M_BALL1][i] = pts[M_BALL2][i] = NAN;
            } else {
                rodrigues(P->spin_axis, P->omega * dt, P->rel_e, e);
                axpy(pts[M_BALL1], c, SYNTH_BALL_RADIUS, e);
                axpy(pts[M_BALL2], c, -SYNTH_BALL_RADIUS, e);
            }
        }
    } else {
        for (int i = 0; i < 3; i++)
            pts[M_BALL1][i] = pts[M_BALL2][i] = NAN;
    }
}

/* ---- trials ---------------------------------------------------------------------------- */
struct synth_trial {
    synth_kind kind;
    char name[48];
    char code[16];
    int left;
    int prefix;
    int c3d_events;
    unsigned max_gap;
    double noise_m;
    size_t n_frames, n_points;
    char labels[SYNTH_NPOINTS][40];
    double *pts, *q, *qd;
    size_t n_analog;
    char alabels[SYNTH_MAX_ANALOG][16];
    const char *aunits[SYNTH_MAX_ANALOG];
    float *analog;
    float plate_corners[4][3];
    double speed;
    synth_events ev;
    synth_segments seg;
};

static const char *const emg_labels[4] = {"Biceps", "Triceps", "Deltoid", "PecMajor"};
static const char *const plate_labels[6] = {"Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1"};
static const char *const plate_units[6] = {"N", "N", "N", "Nmm", "Nmm", "Nmm"};

static synth_trial *trial_new(size_t n_frames, size_t n_analog)
{
    synth_trial *t = calloc(1, sizeof *t);
    if (!t)
        return NULL;
    t->n_frames = n_frames;
    t->n_points = SYNTH_NPOINTS;
    t->n_analog = n_analog;
    t->pts = malloc(n_frames * SYNTH_NPOINTS * 3 * sizeof *t->pts);
    t->q = malloc(n_frames * SYNTH_NQ * sizeof *t->q);
    t->qd = malloc(n_frames * SYNTH_NQ * sizeof *t->qd);
    t->analog = n_analog ? calloc(n_frames * SYNTH_APF * n_analog, sizeof *t->analog) : NULL;
    if (!t->pts || !t->q || !t->qd || (n_analog && !t->analog)) {
        synth_trial_free(t);
        return NULL;
    }
    return t;
}

void synth_trial_free(synth_trial *t)
{
    if (!t)
        return;
    free(t->pts);
    free(t->q);
    free(t->qd);
    free(t->analog);
    free(t);
}

static void fill_segments(const pitcher_fx *p, const plan *P, synth_segments *seg)
{
    double d[3];
    for (int i = 0; i < 3; i++)
        d[i] = P->trunk_m[2][i] - P->trunk_m[0][i];
    seg->L[0] = P->ghjc[2];
    seg->L[1] = 0.5 * norm3(d);
    seg->L[2] = 0.5 * P->ew;
    seg->L[3] = P->L4;
    seg->L[4] = P->L5;
    seg->L[5] = 0.5 * P->ww;
    seg->L[6] = P->L7;
    seg->L[7] = 0.5 * P->ww;
    static const double clauser[4] = {0.5070, 0.0263, 0.0161, 0.0065};
    for (int i = 0; i < 4; i++)
        seg->mass_kg[i] = clauser[i] * p->pub.mass_kg;
    memcpy(seg->ghjc_trunk, P->ghjc, sizeof seg->ghjc_trunk);
}

/* Samples the plan into the trial (right-handed image, exact), then mirrors a left-hander,
 * adds noise and gaps from their own streams. */
static void sample_plan(const synth_cohort *c, size_t pi, uint64_t id1, uint64_t id2, const plan *P,
                        synth_trial *t)
{
    double hend[3], xw[3];
    for (size_t f = 0; f < t->n_frames; f++) {
        double (*pt)[3] = (double (*)[3])(t->pts + f * SYNTH_NPOINTS * 3);
        pose(P, (double)f / SYNTH_RATE, pt, t->q + f * SYNTH_NQ, t->qd + f * SYNTH_NQ, hend, xw);
    }
    const pitcher_fx *p = &c->p[pi];
    size_t n = t->n_frames * SYNTH_NPOINTS;
    if (p->pub.left)
        for (size_t i = 0; i < n; i++)
            t->pts[3 * i + 1] = -t->pts[3 * i + 1];
    if (c->o.noise_m > 0.0) {
        rng r;
        rng_seed(&r, c->o.seed, STREAM_NOISE, pi, id1, id2);
        for (size_t i = 0; i < 3 * n; i++)
            if (!isnan(t->pts[i]))
                t->pts[i] += c->o.noise_m * rng_norm(&r);
    }
    if (c->o.gap_probability > 0.0 && t->n_frames > 12 + c->o.max_gap) {
        rng r;
        rng_seed(&r, c->o.seed, STREAM_GAPS, pi, id1, id2);
        for (size_t m = 0; m < SYNTH_NBODY; m++) {
            if (rng_unif(&r) >= c->o.gap_probability)
                continue;
            size_t len = 1 + (size_t)(rng_unif(&r) * (double)(c->o.max_gap - 1));
            size_t span = t->n_frames - 10 - len;
            size_t start = 5 + (size_t)(rng_unif(&r) * (double)span);
            for (size_t f = start; f < start + len; f++)
                for (int k = 0; k < 3; k++)
                    t->pts[(f * SYNTH_NPOINTS + m) * 3 + k] = NAN;
        }
    }
    t->left = p->pub.left;
    t->prefix = c->o.subject_prefix;
    t->c3d_events = c->o.c3d_events;
    t->noise_m = c->o.noise_m;
    t->max_gap = c->o.max_gap;
    snprintf(t->code, sizeof t->code, "%s", p->pub.code);
    const char *const *names = p->pub.left ? left_names : right_names;
    for (size_t m = 0; m < SYNTH_NPOINTS; m++) {
        if (t->prefix)
            snprintf(t->labels[m], sizeof t->labels[m], "%s:%s", p->pub.code, names[m]);
        else
            snprintf(t->labels[m], sizeof t->labels[m], "%s", names[m]);
    }
    fill_segments(p, P, &t->seg);
}

/* Force plate and EMG.  The ground reaction on the lead foot (lab, right-handed image) rises
 * from contact to about 1.7 body weights, with braking and a small lateral part; the centre
 * of pressure rolls from the heel toward the toe. */
static void fill_analog(const synth_cohort *c, size_t pi, uint64_t id1, uint64_t id2, const plan *P,
                        double tc, synth_trial *t)
{
    const pitcher_fx *p = &c->p[pi];
    double heel[3], toe[3], pts[SYNTH_NPOINTS][3], hend[3], xw[3];
    pose(P, tc + 0.001, pts, NULL, NULL, hend, xw);
    memcpy(heel, pts[M_LHEE], sizeof heel);
    memcpy(toe, pts[M_LTOE], sizeof toe);
    double sgn = p->pub.left ? -1.0 : 1.0;
    /* plate centre on a 1 cm grid near the landing foot */
    double px = round(100.0 * (0.5 * (heel[0] + toe[0]) + 0.05)) / 100.0;
    double py = round(100.0 * 0.5 * (heel[1] + toe[1])) / 100.0 * sgn;
    double hx = 0.30, hy = 0.20;
    float corners[4][3] = {{(float)(1e3 * (px + hx)), (float)(1e3 * (py - hy)), 0.0f},
                           {(float)(1e3 * (px - hx)), (float)(1e3 * (py - hy)), 0.0f},
                           {(float)(1e3 * (px - hx)), (float)(1e3 * (py + hy)), 0.0f},
                           {(float)(1e3 * (px + hx)), (float)(1e3 * (py + hy)), 0.0f}};
    memcpy(t->plate_corners, corners, sizeof corners);
    double mg = p->pub.mass_kg * SYNTH_GRAVITY;
    rng r, re;
    rng_seed(&r, c->o.seed, STREAM_ANALOG, pi, id1, id2);
    rng_seed(&re, c->o.seed, STREAM_EMG, pi, id1, id2);
    size_t ns = t->n_frames * SYNTH_APF, na = t->n_analog;
    if (na > 6) {
        /* EMG from the model's muscle forces on the true motion; the shoulder landmarks in
         * the trunk frame are read off the generator's own markers at one instant (they
         * are fixed in the trunk). */
        synth_emg_params ep;
        synth_emg_params_default(&ep);
        synth_emg_truth tr = {.n_frames = t->n_frames, .rate_hz = SYNTH_RATE, .q = t->q, .qdot = t->qd};
        memcpy(tr.L, t->seg.L, sizeof tr.L);
        memcpy(tr.mass_kg, t->seg.mass_kg, sizeof tr.mass_kg);
        memcpy(tr.ghjc, t->seg.ghjc_trunk, sizeof tr.ghjc);
        double lpts[SYNTH_NPOINTS][3], lq[SYNTH_NQ], lqd[SYNTH_NQ], lh[3], lx[3], RT[9];
        pose(P, tc, lpts, lq, lqd, lh, lx);
        seq3(1, 0, 2, lq[SYNTH_Q_TILT], -lq[SYNTH_Q_LEAN], lq[SYNTH_Q_ROTATION], RT);
        const int lm[3] = {M_RSAC, M_CLAV, M_RSAA};
        double *dst[3] = {tr.rsac, tr.clav, tr.rsaa};
        for (int i = 0; i < 3; i++)
            for (int r3 = 0; r3 < 3; r3++)
                dst[i][r3] = RT[r3] * (lpts[lm[i]][0] - lq[0]) + RT[3 + r3] * (lpts[lm[i]][1] - lq[1]) +
                             RT[6 + r3] * (lpts[lm[i]][2] - lq[2]);
        /* fill_analog cannot report an error, and a generated trial (positive lengths,
         * finite truth) gives none; were one to come, NaN channels are no plausible signal. */
        if (synth_emg_write(&ep, &tr, SYNTH_APF, rng_next(&re), t->analog, na, 6) != SYNTH_EMG_OK)
            for (size_t k = 0; k < ns; k++)
                for (size_t m = 6; m < na; m++)
                    t->analog[k * na + m] = NAN;
    }
    for (size_t k = 0; k < ns; k++) {
        double ts = (double)k / (SYNTH_RATE * SYNTH_APF), tau = ts - tc;
        double F[3] = {0, 0, 0}, cop[3];
        if (tau > 0) {
            double rise = 1.0 - exp(-tau / 0.015);
            F[2] = mg * 1.9 * rise * (0.55 + 0.45 * exp(-tau / 0.25));
            F[0] = -0.55 * mg * (1.0 - exp(-tau / 0.02)) * exp(-tau / 0.35);
            F[1] = 0.08 * mg * (1.0 - exp(-tau / 0.03)) * exp(-tau / 0.3);
        }
        double roll = 0.35 + 0.35 * (1.0 - exp(-(tau > 0 ? tau : 0) / 0.1));
        for (int i = 0; i < 3; i++)
            cop[i] = heel[i] + roll * (toe[i] - heel[i]);
        /* mirror a left-hander, then plate axes x = X, y = -Y, z = -Z; force on the plate */
        F[1] *= sgn;
        cop[1] *= sgn;
        double Fp[3] = {-F[0], F[1], F[2]};
        double rp[3] = {1e3 * (cop[0] - px), -1e3 * (cop[1] - py), 0.0};
        float *o = &t->analog[k * na];
        o[0] = (float)(Fp[0] + 0.5 * (2.0 * rng_unif(&r) - 1.0));
        o[1] = (float)(Fp[1] + 0.5 * (2.0 * rng_unif(&r) - 1.0));
        o[2] = (float)(Fp[2] + 0.5 * (2.0 * rng_unif(&r) - 1.0));
        o[3] = (float)(rp[1] * Fp[2] - rp[2] * Fp[1] + 50.0 * (2.0 * rng_unif(&r) - 1.0));
        o[4] = (float)(rp[2] * Fp[0] - rp[0] * Fp[2] + 50.0 * (2.0 * rng_unif(&r) - 1.0));
        o[5] = (float)(rp[0] * Fp[1] - rp[1] * Fp[0] + 50.0 * (2.0 * rng_unif(&r) - 1.0));
    }
    for (size_t ch = 0; ch < 6; ch++) {
        snprintf(t->alabels[ch], sizeof t->alabels[ch], "%s", plate_labels[ch]);
        t->aunits[ch] = plate_units[ch];
    }
    for (size_t ch = 6; ch < na; ch++) {
        snprintf(t->alabels[ch], sizeof t->alabels[ch], "%s", emg_labels[ch - 6]);
        t->aunits[ch] = "V";
    }
}

static size_t argext(const double *q, size_t lo, size_t hi, int maximum)
{
    size_t best = lo;
    for (size_t f = lo; f <= hi; f++) {
        double v = q[f * SYNTH_NQ + SYNTH_Q_AXIAL], b = q[best * SYNTH_NQ + SYNTH_Q_AXIAL];
        if (maximum ? v > b : v < b)
            best = f;
    }
    return best;
}

int synth_trial_pitch(const synth_cohort *c, size_t pitcher, int type, size_t pitch, synth_trial **out,
                      synth_error *err)
{
    if (!out)
        return fail(err, SYNTH_E_ARG, "synth_trial_pitch: NULL out");
    *out = NULL;
    if (!c || pitcher >= c->n || type < 0 || type >= SYNTH_NTYPES || pitch < 1 || pitch > 99)
        return fail(err, SYNTH_E_ARG, "synth_trial_pitch: no such pitcher, type or pitch");
    const pitcher_fx *p = &c->p[pitcher];
    rng r;
    rng_seed(&r, c->o.seed, STREAM_TRIAL, pitcher, (uint64_t)type, pitch);
    /* Foot contact falls between frames, at least 0.35 s after the trial starts before the
     * leg lift, so the lift is whole; a pitch of the plan is drawn once the instant is set. */
    size_t n_pre = (size_t)ceil((p->lift_s + 0.04 + 0.35) * SYNTH_RATE) + (size_t)(rng_unif(&r) * 6.0);
    double tc = ((double)n_pre + 0.1 + 0.8 * rng_unif(&r)) / SYNTH_RATE;
    plan P;
    double speed, times[4];
    plan_pitch(p, type, &r, tc, &P, &speed, times);
    size_t n_frames = (size_t)ceil((times[3] + 0.30) * SYNTH_RATE) + 1;
    synth_trial *t = trial_new(n_frames, c->o.emg ? 10 : 6);
    if (!t)
        return fail(err, SYNTH_E_NOMEM, "out of memory for a trial of %zu frames", n_frames);
    /* The ball's state at the release instant itself (between frames). */
    double tmp[SYNTH_NPOINTS][3];
    pose(&P, P.t_rel, tmp, NULL, NULL, P.rel_c, P.rel_e);
    sample_plan(c, pitcher, (uint64_t)type + 1, pitch, &P, t);
    fill_analog(c, pitcher, (uint64_t)type + 1, pitch, &P, tc, t);
    t->kind = SYNTH_KIND_PITCH;
    t->speed = speed;
    snprintf(t->name, sizeof t->name, "%s_%s_%02zu", p->pub.code, type_codes[type], pitch);
    /* Events by the rules of MODEL.md 7 on the generated signals. */
    size_t ns = n_frames * SYNTH_APF, k = 0;
    while (k < ns && !(fabsf(t->analog[k * t->n_analog + 2]) > SYNTH_FC_THRESHOLD_N))
        k++;
    t->ev.fc = k / SYNTH_APF;
    t->ev.br = (size_t)floor(P.t_rel * SYNTH_RATE) + 1;
    t->ev.mer = argext(t->q, t->ev.fc, t->ev.br, 0);
    size_t hi = t->ev.br + SYNTH_MIR_WINDOW < n_frames ? t->ev.br + SYNTH_MIR_WINDOW : n_frames - 1;
    t->ev.mir = argext(t->q, t->ev.br + 1, hi, 1);
    t->ev.foot_contact_s = tc;
    t->ev.release_s = P.t_rel;
    t->ev.leg_lift_s = times[0];
    *out = t;
    return SYNTH_OK;
}

int synth_trial_model(const synth_cohort *c, size_t pitcher, synth_trial **out, synth_error *err)
{
    if (!out)
        return fail(err, SYNTH_E_ARG, "synth_trial_model: NULL out");
    *out = NULL;
    if (!c || pitcher >= c->n)
        return fail(err, SYNTH_E_ARG, "synth_trial_model: no such pitcher");
    plan P;
    plan_model(&c->p[pitcher], &P);
    synth_trial *t = trial_new(SYNTH_MODEL_FRAMES, 0);
    if (!t)
        return fail(err, SYNTH_E_NOMEM, "out of memory for a model trial");
    sample_plan(c, pitcher, 0, 0, &P, t);
    t->kind = SYNTH_KIND_MODEL;
    snprintf(t->name, sizeof t->name, "%s_model", c->p[pitcher].pub.code);
    *out = t;
    return SYNTH_OK;
}

/* Accessors take a trial from synth_trial_pitch or synth_trial_model (never NULL). */
synth_kind synth_trial_kind(const synth_trial *t) { return t->kind; }
const char *synth_trial_name(const synth_trial *t) { return t->name; }
double synth_trial_rate(const synth_trial *t)
{
    (void)t;
    return SYNTH_RATE;
}
size_t synth_trial_nframes(const synth_trial *t) { return t->n_frames; }
double synth_trial_ball_speed(const synth_trial *t) { return t->speed; }
size_t synth_trial_npoints(const synth_trial *t) { return t->kind == SYNTH_KIND_MODEL ? SYNTH_NBODY : SYNTH_NPOINTS; }
const char *synth_trial_label(const synth_trial *t, size_t i) { return i < synth_trial_npoints(t) ? t->labels[i] : NULL; }
const double *synth_trial_points(const synth_trial *t) { return t->pts; }
const double *synth_trial_q(const synth_trial *t) { return t->q; }
const double *synth_trial_qdot(const synth_trial *t) { return t->qd; }
const synth_events *synth_trial_events(const synth_trial *t) { return &t->ev; }
const synth_segments *synth_trial_segments(const synth_trial *t) { return &t->seg; }
size_t synth_trial_nanalog(const synth_trial *t) { return t->n_analog; }
size_t synth_trial_analog_per_frame(const synth_trial *t)
{
    (void)t;
    return SYNTH_APF;
}
const char *synth_trial_analog_label(const synth_trial *t, size_t ch) { return ch < t->n_analog ? t->alabels[ch] : NULL; }
const float *synth_trial_analog(const synth_trial *t) { return t->analog; }

/* ---- files ----------------------------------------------------------------------------- */
int synth_trial_write_c3d(const synth_trial *t, const char *path, synth_error *err)
{
    if (!t || !path)
        return fail(err, SYNTH_E_ARG, "synth_trial_write_c3d: NULL argument");
    size_t np = synth_trial_npoints(t), nf = t->n_frames;
    float *pts = malloc(nf * np * 4 * sizeof *pts);
    if (!pts)
        return fail(err, SYNTH_E_NOMEM, "%s: out of memory", path);
    float resid = (float)(t->noise_m > 0 ? 1e3 * t->noise_m : 0.5);
    for (size_t f = 0; f < nf; f++)
        for (size_t m = 0; m < np; m++) {
            const double *x = &t->pts[(f * SYNTH_NPOINTS + m) * 3];
            float *o = &pts[(f * np + m) * 4];
            int missing = isnan(x[0]) || isnan(x[1]) || isnan(x[2]);
            for (int k = 0; k < 3; k++)
                o[k] = missing ? 0.0f : (float)(1e3 * x[k]);
            o[3] = missing ? -1.0f : resid;
        }
    const char *labels[SYNTH_NPOINTS];
    for (size_t m = 0; m < np; m++)
        labels[m] = t->labels[m];
    const char *alabels[SYNTH_MAX_ANALOG];
    for (size_t ch = 0; ch < t->n_analog; ch++)
        alabels[ch] = t->alabels[ch];
    c3dw_force_plate fp = {.type = 2, .n_channels = 6, .channel = {1, 2, 3, 4, 5, 6}};
    memcpy(fp.corners, t->plate_corners, sizeof fp.corners);
    c3dw_trial w = {
        .point_rate = SYNTH_RATE,
        .n_frames = nf,
        .max_interp_gap = t->max_gap,
        .n_points = np,
        .point_labels = labels,
        .point_units = "mm",
        .points = pts,
        .n_analog = t->n_analog,
        .analog_samples = t->n_analog ? SYNTH_APF : 0,
        .analog_labels = t->n_analog ? alabels : NULL,
        .analog_units = t->n_analog ? t->aunits : NULL,
        .analog = t->analog,
        .n_force_plates = t->n_analog ? 1 : 0,
        .force_plates = t->n_analog ? &fp : NULL,
        .software = "pitchlab synth",
    };
    /* Event times sit on the FC and BR frames (frame k at k / rate), so an importer's
     * rounding gives the truth's frames back. */
    int lead_left = !t->left;
    c3dw_event ev[2] = {
        {.label = "Foot Strike", .context = lead_left ? "Left" : "Right", .subject = t->prefix ? t->code : NULL,
         .time = (double)t->ev.fc / SYNTH_RATE, .icon_id = 1},
        {.label = "Ball Release", .context = lead_left ? "Right" : "Left", .subject = t->prefix ? t->code : NULL,
         .time = (double)t->ev.br / SYNTH_RATE, .icon_id = 2},
    };
    if (t->c3d_events && t->kind == SYNTH_KIND_PITCH) {
        w.n_events = 2;
        w.events = ev;
    }
    /* The writer adds the SUBJECTS group itself when the labels carry a prefix. */
    c3dw_error ce;
    int rc = c3dw_write_file(&w, path, 0, &ce);
    free(pts);
    if (rc)
        return fail(err, SYNTH_E_C3D, "%s: %s", path, ce.message);
    return SYNTH_OK;
}

static int write_close(FILE *f, const char *path, synth_error *err)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return fail(err, SYNTH_E_IO, "%s: write error", path);
    return SYNTH_OK;
}

/* Writes v with `decimals` (<= 9) fixed decimals at p and returns the end: printf's %g
 * costs more than the whole trial's generation, and the truth is most of a cohort's text. */
static char *put_fixed(char *p, double v, int decimals)
{
    static const double scale[10] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    if (!isfinite(v) || fabs(v) >= 1e6)
        return p + sprintf(p, "%.*g", decimals + 6, v);
    long long x = llround(fabs(v) * scale[decimals]);
    if (v < 0 && x != 0)
        *p++ = '-';
    long long ip = x / (long long)scale[decimals], fp = x % (long long)scale[decimals];
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + ip % 10);
        ip /= 10;
    } while (ip);
    while (n)
        *p++ = tmp[--n];
    *p++ = '.';
    for (int k = decimals - 1; k >= 0; k--) {
        p[k] = (char)('0' + fp % 10);
        fp /= 10;
    }
    return p + decimals;
}

int synth_trial_write_truth(const synth_trial *t, const char *path, synth_error *err)
{
    if (!t || !path)
        return fail(err, SYNTH_E_ARG, "synth_trial_write_truth: NULL argument");
    FILE *f = fopen(path, "w");
    if (!f)
        return fail(err, SYNTH_E_IO, "%s: %s", path, strerror(errno));
    char buf[1 << 16];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    fputs("frame,time_s", f);
    for (size_t i = 0; i < SYNTH_NQ; i++)
        fprintf(f, ",%s", q_names[i]);
    for (size_t i = 0; i < SYNTH_NQ; i++)
        fprintf(f, ",%s_per_s", q_names[i]);
    fputc('\n', f);
    char row[2 * SYNTH_NQ * 40 + 64];
    for (size_t fr = 0; fr < t->n_frames; fr++) {
        char *p = row + sprintf(row, "%zu,", fr);
        p = put_fixed(p, (double)fr / SYNTH_RATE, 6);
        for (size_t i = 0; i < SYNTH_NQ; i++) {
            *p++ = ',';
            p = put_fixed(p, t->q[fr * SYNTH_NQ + i], 9);
        }
        for (size_t i = 0; i < SYNTH_NQ; i++) {
            *p++ = ',';
            p = put_fixed(p, t->qd[fr * SYNTH_NQ + i], 9);
        }
        *p++ = '\n';
        fwrite(row, 1, (size_t)(p - row), f);
    }
    return write_close(f, path, err);
}

/* mkdir -p */
static int make_dirs(const char *path, synth_error *err)
{
    char buf[SYNTH_PATH_MAX];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
        return fail(err, SYNTH_E_IO, "%s: path too long", path);
    for (char *p = buf + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char keep = *p;
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return fail(err, SYNTH_E_IO, "%s: %s", buf, strerror(errno));
            struct stat st;
            if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
                return fail(err, SYNTH_E_IO, "%s: not a folder", buf);
            *p = keep;
            if (!keep)
                break;
        }
    }
    return SYNTH_OK;
}

/* What the cohort tables need of one written trial. */
typedef struct trial_row {
    char name[48];
    int type;                  /* -1 for the model trial */
    size_t pitch, n_frames;
    double speed;
    synth_events ev;
    synth_segments seg;
    double peak_ir, mer_deg, peak_ext;
    unsigned long long bytes;
} trial_row;

typedef struct writer {
    const synth_cohort *c;
    const char *dir;
    size_t per_pitcher;        /* rows per pitcher: model trial + pitches */
    trial_row *rows;
    synth_error *errs;         /* per pitcher: why writing it failed */
} writer;

static void row_from_trial(const synth_trial *t, int type, size_t pitch, trial_row *row)
{
    snprintf(row->name, sizeof row->name, "%s", t->name);
    row->type = type;
    row->pitch = pitch;
    row->n_frames = t->n_frames;
    row->speed = t->speed;
    row->ev = t->ev;
    row->seg = t->seg;
    double ir = -INFINITY, ext = -INFINITY, mer = INFINITY;
    for (size_t f = 0; f < t->n_frames; f++) {
        ir = fmax(ir, t->qd[f * SYNTH_NQ + SYNTH_Q_AXIAL]);
        ext = fmax(ext, -t->qd[f * SYNTH_NQ + SYNTH_Q_ELBOW_FLEXION]);
        mer = fmin(mer, t->q[f * SYNTH_NQ + SYNTH_Q_AXIAL]);
    }
    row->peak_ir = ir / SYNTH_DEG;
    row->peak_ext = ext / SYNTH_DEG;
    row->mer_deg = type < 0 ? NAN : t->q[t->ev.mer * SYNTH_NQ + SYNTH_Q_AXIAL] / SYNTH_DEG;
}

static int write_one(writer *w, size_t pi, int type, size_t pitch, trial_row *row, synth_error *err)
{
    const synth_cohort *c = w->c;
    synth_trial *t;
    int rc = type < 0 ? synth_trial_model(c, pi, &t, err) : synth_trial_pitch(c, pi, type, pitch, &t, err);
    if (rc)
        return rc;
    char path[SYNTH_PATH_MAX];
    snprintf(path, sizeof path, "%s/c3d/%s/%s.c3d", w->dir, c->p[pi].pub.code, t->name);
    rc = synth_trial_write_c3d(t, path, err);
    if (!rc) {
        struct stat st;
        row->bytes = stat(path, &st) == 0 ? (unsigned long long)st.st_size : 0;
        snprintf(path, sizeof path, "%s/truth/%s.csv", w->dir, t->name);
        rc = synth_trial_write_truth(t, path, err);
    }
    if (!rc)
        row_from_trial(t, type, pitch, row);
    synth_trial_free(t);
    return rc;
}

static int write_pitcher(writer *w, size_t pi, synth_error *err)
{
    char path[SYNTH_PATH_MAX];
    snprintf(path, sizeof path, "%s/c3d/%s", w->dir, w->c->p[pi].pub.code);
    int rc = make_dirs(path, err);
    trial_row *rows = &w->rows[pi * w->per_pitcher];
    size_t j = 0;
    if (!rc)
        rc = write_one(w, pi, -1, 0, &rows[j++], err);
    for (int type = 0; !rc && type < SYNTH_NTYPES; type++) {
        if (!(w->c->o.type_mask & (1u << type)))
            continue;
        for (size_t k = 1; !rc && k <= w->c->o.pitches; k++)
            rc = write_one(w, pi, type, k, &rows[j++], err);
    }
    return rc;
}

/* The pool's job: writes pitcher pi's files (base/pool.h; rows and errors by pitcher). */
static int writer_job(void *arg, size_t pi, size_t worker)
{
    (void)worker;
    writer *w = arg;
    return write_pitcher(w, pi, &w->errs[pi]);
}

static int write_tables(const writer *w, synth_error *err)
{
    const synth_cohort *c = w->c;
    char path[SYNTH_PATH_MAX];
    snprintf(path, sizeof path, "%s/subjects.csv", w->dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return fail(err, SYNTH_E_IO, "%s: %s", path, strerror(errno));
    fputs("pitcher,throws,height_m,mass_kg,age,level,elbow_width_m,wrist_width_m,upper_arm_length_m,"
          "forearm_length_m,hand_length_m\n", f);
    for (size_t i = 0; i < c->n; i++) {
        const synth_pitcher *a = &c->p[i].pub;
        fprintf(f, "%s,%c,%.4f,%.2f,%.1f,college,%.5f,%.5f,%.5f,%.5f,%.5f\n", a->code, a->left ? 'L' : 'R',
                a->height_m, a->mass_kg, a->age_years, a->elbow_width_m, a->wrist_width_m, a->upper_arm_m,
                a->forearm_m, a->hand_m);
    }
    int rc = write_close(f, path, err);
    if (rc)
        return rc;
    snprintf(path, sizeof path, "%s/trials.csv", w->dir);
    if (!(f = fopen(path, "w")))
        return fail(err, SYNTH_E_IO, "%s: %s", path, strerror(errno));
    fputs("file,pitcher,session_date,pitch_type,pitch_number,ball_speed_mps,kind\n", f);
    for (size_t i = 0; i < c->n; i++)
        for (size_t j = 0; j < w->per_pitcher; j++) {
            const trial_row *r = &w->rows[i * w->per_pitcher + j];
            if (r->type < 0)
                fprintf(f, "c3d/%s/%s.c3d,%s,%s,,,,model\n", c->p[i].pub.code, r->name, c->p[i].pub.code,
                        c->date);
            else
                fprintf(f, "c3d/%s/%s.c3d,%s,%s,%s,%zu,%.3f,pitch\n", c->p[i].pub.code, r->name,
                        c->p[i].pub.code, c->date, type_codes[r->type], r->pitch, r->speed);
        }
    if ((rc = write_close(f, path, err)))
        return rc;
    snprintf(path, sizeof path, "%s/truth/trials_truth.csv", w->dir);
    if (!(f = fopen(path, "w")))
        return fail(err, SYNTH_E_IO, "%s: %s", path, strerror(errno));
    fputs("trial,file,truth_file,pitcher,throws,kind,pitch_type,pitch_number,ball_speed_mps,rate_hz,n_frames,"
          "fc_frame,mer_frame,br_frame,mir_frame,foot_contact_s,ball_release_s,leg_lift_s,br_percent,"
          "L1_m,L2_m,L3_m,L4_m,L5_m,L6_m,L7_m,L8_m,trunk_mass_kg,upper_arm_mass_kg,forearm_mass_kg,"
          "hand_mass_kg,ghjc_x_m,ghjc_y_m,ghjc_z_m,mer_deg,peak_ir_velocity_deg_s,"
          "peak_elbow_extension_velocity_deg_s\n", f);
    for (size_t i = 0; i < c->n; i++)
        for (size_t j = 0; j < w->per_pitcher; j++) {
            const trial_row *r = &w->rows[i * w->per_pitcher + j];
            const char *code = c->p[i].pub.code;
            fprintf(f, "%s,c3d/%s/%s.c3d,truth/%s.csv,%s,%c,%s,", r->name, code, r->name, r->name, code,
                    c->p[i].pub.left ? 'L' : 'R', r->type < 0 ? "model" : "pitch");
            if (r->type < 0)
                fprintf(f, ",,,%.0f,%zu,,,,,,,,,", SYNTH_RATE, r->n_frames);
            else
                fprintf(f, "%s,%zu,%.3f,%.0f,%zu,%zu,%zu,%zu,%zu,%.6f,%.6f,%.6f,%.2f,", type_codes[r->type],
                        r->pitch, r->speed, SYNTH_RATE, r->n_frames, r->ev.fc, r->ev.mer, r->ev.br, r->ev.mir,
                        r->ev.foot_contact_s, r->ev.release_s, r->ev.leg_lift_s,
                        100.0 * (double)(r->ev.br - r->ev.fc) / (double)(r->ev.mir - r->ev.fc));
            for (int k = 0; k < 8; k++)
                fprintf(f, "%.6f,", r->seg.L[k]);
            for (int k = 0; k < 4; k++)
                fprintf(f, "%.4f,", r->seg.mass_kg[k]);
            fprintf(f, "%.6f,%.6f,%.6f,", r->seg.ghjc_trunk[0], r->seg.ghjc_trunk[1], r->seg.ghjc_trunk[2]);
            if (r->type < 0)
                fputs(",,\n", f);
            else
                fprintf(f, "%.3f,%.1f,%.1f\n", r->mer_deg, r->peak_ir, r->peak_ext);
        }
    return write_close(f, path, err);
}

int synth_cohort_write(const synth_cohort *c, const char *dir, synth_summary *out, synth_error *err)
{
    if (!c || !dir || !*dir)
        return fail(err, SYNTH_E_ARG, "synth_cohort_write: NULL cohort or folder");
    if (strlen(dir) > SYNTH_PATH_MAX - 128)
        return fail(err, SYNTH_E_IO, "%s: path too long", dir);
    char path[SYNTH_PATH_MAX];
    snprintf(path, sizeof path, "%s/truth", dir);
    int rc = make_dirs(path, err);
    if (rc)
        return rc;
    size_t ntypes = 0;
    for (int type = 0; type < SYNTH_NTYPES; type++)
        ntypes += (c->o.type_mask >> type) & 1u;
    writer w = {.c = c, .dir = dir, .per_pitcher = 1 + ntypes * c->o.pitches};
    w.rows = calloc(c->n * w.per_pitcher, sizeof *w.rows);
    if (!w.rows)
        return fail(err, SYNTH_E_NOMEM, "out of memory for %zu trial rows", c->n * w.per_pitcher);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    size_t nt = c->o.threads > 0 ? (size_t)c->o.threads : (cores > 0 ? (size_t)cores : 1);
    if (nt > c->n)
        nt = c->n;
    if (nt > SYNTH_MAX_THREADS)
        nt = SYNTH_MAX_THREADS;
    pool *workers = NULL;
    w.errs = calloc(c->n, sizeof *w.errs);
    int prc = w.errs ? pool_open(nt, 0, 0, &workers) : POOL_ENOMEM;
    if (prc) {
        rc = prc == POOL_ENOMEM ? fail(err, SYNTH_E_NOMEM, "out of memory for the writer threads")
                                : fail(err, SYNTH_E_THREAD, "no worker thread could be started");
    } else {
        size_t failed = 0;
        rc = pool_for(workers, c->n, writer_job, &w, &failed);
        if (rc && err)
            *err = w.errs[failed];
    }
    pool_close(workers);
    free(w.errs);
    if (!rc)
        rc = write_tables(&w, err);
    if (!rc && out) {
        out->pitchers = c->n;
        out->model_trials = c->n;
        out->pitch_trials = c->n * (w.per_pitcher - 1);
        out->c3d_bytes = 0;
        for (size_t i = 0; i < c->n * w.per_pitcher; i++)
            out->c3d_bytes += w.rows[i].bytes;
    }
    free(w.rows);
    return rc;
}
