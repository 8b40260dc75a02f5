/* model.c - validation of mechanism descriptions and the builder of MODEL.md 4's
 * four-cylinder arm with the five muscle elements of MODEL.md 5.  See model.h. */
#include "dyn/model.h"

#include <math.h>
#include <string.h>

static const char *const model_messages[DYN_MODEL_NSTATUS] = {
    [DYN_MODEL_OK] = "success",
    [DYN_MODEL_EINVAL] = "model: NULL pointer or non-finite number",
    [DYN_MODEL_ERANGE] = "model: value outside its range (negative mass or inertia, bad sign)",
    [DYN_MODEL_ETOPOLOGY] = "model: parent or attachment body does not exist before it",
    [DYN_MODEL_ECOORD] = "model: coordinate index out of range or unused",
    [DYN_MODEL_EFULL] = "model: too many bodies, joint primitives, muscles or coordinates",
    [DYN_MODEL_EMUSCLE] = "model: invalid muscle constants",
};

const char *dyn_model_strerror(int status)
{
    if (status < 0 || status >= DYN_MODEL_NSTATUS) return "model: unknown status";
    return model_messages[status];
}

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* Checks body b as the index-th body of a model with ncoord coordinates. */
static int check_body(const dyn_model_body *b, size_t index, size_t ncoord)
{
    if (!finite3(b->offset) || !finite3(b->offset_rate) || !finite3(b->offset_accel) ||
        !finite3(b->com) || !finite3(b->inertia) || !isfinite(b->mass))
        return DYN_MODEL_EINVAL;
    if (b->mass < 0 || b->inertia[0] < 0 || b->inertia[1] < 0 || b->inertia[2] < 0)
        return DYN_MODEL_ERANGE;
    if (b->parent < DYN_MODEL_GROUND || (b->parent >= 0 && (size_t)b->parent >= index))
        return DYN_MODEL_ETOPOLOGY;
    if (b->nprim > DYN_MODEL_MAX_PRIMS) return DYN_MODEL_EFULL;
    for (size_t j = 0; j < b->nprim; j++) {
        const dyn_model_prim *p = &b->prim[j];
        if (p->kind != DYN_MODEL_PRIM_ROT && p->kind != DYN_MODEL_PRIM_TRANS) return DYN_MODEL_ERANGE;
        if (p->axis < 0 || p->axis > 2) return DYN_MODEL_ERANGE;
        if (p->sign != 1.0 && p->sign != -1.0) return DYN_MODEL_ERANGE;
        if (p->coord >= ncoord) return DYN_MODEL_ECOORD;
    }
    return DYN_MODEL_OK;
}

static int check_muscle(const dyn_model_muscle *mu, size_t nbody)
{
    if (mu->origin_body < DYN_MODEL_GROUND || mu->insertion_body < DYN_MODEL_GROUND ||
        (mu->origin_body >= 0 && (size_t)mu->origin_body >= nbody) ||
        (mu->insertion_body >= 0 && (size_t)mu->insertion_body >= nbody))
        return DYN_MODEL_ETOPOLOGY;
    if (!finite3(mu->origin) || !finite3(mu->insertion)) return DYN_MODEL_EINVAL;
    if (dyn_muscle_check(&mu->law) != DYN_MUSCLE_OK) return DYN_MODEL_EMUSCLE;
    return DYN_MODEL_OK;
}

int dyn_model_init(dyn_model *m, size_t ncoord, const double gravity[3])
{
    if (!m || !gravity) return DYN_MODEL_EINVAL;
    if (!finite3(gravity)) return DYN_MODEL_EINVAL;
    if (ncoord == 0 || ncoord > DYN_MODEL_MAX_COORDS) return DYN_MODEL_ECOORD;
    memset(m, 0, sizeof *m);
    m->ncoord = ncoord;
    memcpy(m->gravity, gravity, sizeof m->gravity);
    return DYN_MODEL_OK;
}

int dyn_model_add_body(dyn_model *m, const dyn_model_body *b, size_t *index)
{
    if (!m || !b) return DYN_MODEL_EINVAL;
    if (m->nbody >= DYN_MODEL_MAX_BODIES) return DYN_MODEL_EFULL;
    int rc = check_body(b, m->nbody, m->ncoord);
    if (rc) return rc;
    m->body[m->nbody] = *b;
    m->body[m->nbody].name[DYN_MODEL_NAME_MAX - 1] = '\0';
    if (index) *index = m->nbody;
    m->nbody++;
    return DYN_MODEL_OK;
}

int dyn_model_add_muscle(dyn_model *m, const dyn_model_muscle *mu, size_t *index)
{
    if (!m || !mu) return DYN_MODEL_EINVAL;
    if (m->nmuscle >= DYN_MODEL_MAX_MUSCLES) return DYN_MODEL_EFULL;
    int rc = check_muscle(mu, m->nbody);
    if (rc) return rc;
    m->muscle[m->nmuscle] = *mu;
    m->muscle[m->nmuscle].name[DYN_MODEL_NAME_MAX - 1] = '\0';
    if (index) *index = m->nmuscle;
    m->nmuscle++;
    return DYN_MODEL_OK;
}

int dyn_model_check(const dyn_model *m)
{
    if (!m) return DYN_MODEL_EINVAL;
    if (m->ncoord == 0 || m->ncoord > DYN_MODEL_MAX_COORDS) return DYN_MODEL_ECOORD;
    if (m->nbody > DYN_MODEL_MAX_BODIES || m->nmuscle > DYN_MODEL_MAX_MUSCLES) return DYN_MODEL_EFULL;
    if (!finite3(m->gravity)) return DYN_MODEL_EINVAL;
    unsigned char used[DYN_MODEL_MAX_COORDS] = {0};
    for (size_t i = 0; i < m->nbody; i++) {
        int rc = check_body(&m->body[i], i, m->ncoord);
        if (rc) return rc;
        for (size_t j = 0; j < m->body[i].nprim; j++) used[m->body[i].prim[j].coord] = 1;
    }
    for (size_t k = 0; k < m->ncoord; k++)
        if (!used[k]) return DYN_MODEL_ECOORD;
    for (size_t i = 0; i < m->nmuscle; i++) {
        int rc = check_muscle(&m->muscle[i], m->nbody);
        if (rc) return rc;
    }
    return DYN_MODEL_OK;
}

void dyn_model_cylinder_inertia(double m, double r, double h, double out[3])
{
    out[0] = out[1] = m * (3.0 * r * r + h * h) / 12.0;
    out[2] = 0.5 * m * r * r;
}

int dyn_model_muscle_spans(const dyn_model *m, size_t muscle, unsigned char spans[DYN_MODEL_MAX_COORDS])
{
    if (!m || !spans) return DYN_MODEL_EINVAL;
    if (muscle >= m->nmuscle || m->nbody > DYN_MODEL_MAX_BODIES) return DYN_MODEL_ETOPOLOGY;
    const dyn_model_muscle *mu = &m->muscle[muscle];
    if (check_muscle(mu, m->nbody)) return DYN_MODEL_ETOPOLOGY;
    /* A joint lies on the path between the two bodies exactly when its body is an
     * ancestor-or-self of one end and not of the other. */
    unsigned char anc_o[DYN_MODEL_MAX_BODIES] = {0}, anc_i[DYN_MODEL_MAX_BODIES] = {0};
    for (int b = mu->origin_body; b >= 0; b = m->body[b].parent) anc_o[b] = 1;
    for (int b = mu->insertion_body; b >= 0; b = m->body[b].parent) anc_i[b] = 1;
    memset(spans, 0, DYN_MODEL_MAX_COORDS);
    for (size_t b = 0; b < m->nbody; b++) {
        if (anc_o[b] == anc_i[b]) continue;
        for (size_t j = 0; j < m->body[b].nprim; j++)
            if (m->body[b].prim[j].coord < DYN_MODEL_MAX_COORDS) spans[m->body[b].prim[j].coord] = 1;
    }
    return DYN_MODEL_OK;
}

static dyn_model_prim prim(int kind, int axis, double sign, size_t coord)
{
    dyn_model_prim p = {kind, axis, sign, coord};
    return p;
}

/* A uniform cylinder of the given mass hanging from its joint along -z (arm segments). */
static void arm_segment(dyn_model_body *b, const char *name, int parent, double mass, double length,
                        double radius)
{
    memset(b, 0, sizeof *b);
    strncpy(b->name, name, DYN_MODEL_NAME_MAX - 1);
    b->parent = parent;
    b->mass = mass;
    b->com[2] = -0.5 * length;
    dyn_model_cylinder_inertia(mass, radius, length, b->inertia);
}

int dyn_model_arm_build(const dyn_model_arm_param *p, dyn_model *m)
{
    if (!p || !m) return DYN_MODEL_EINVAL;
    const double v[] = {p->body_mass,    p->frac_trunk,   p->frac_upper,   p->frac_fore,
                        p->frac_hand,    p->trunk_length, p->trunk_radius, p->upper_length,
                        p->upper_radius, p->fore_length,  p->fore_radius,  p->hand_length,
                        p->hand_radius,  p->ball_mass};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i])) return DYN_MODEL_EINVAL;
    if (!finite3(p->ghjc) || !finite3(p->gravity)) return DYN_MODEL_EINVAL;
    if (p->body_mass <= 0 || p->frac_trunk < 0 || p->frac_upper < 0 || p->frac_fore < 0 ||
        p->frac_hand < 0 || p->ball_mass < 0)
        return DYN_MODEL_ERANGE;
    for (size_t i = 5; i < 13; i++)
        if (v[i] <= 0) return DYN_MODEL_ERANGE;

    dyn_model tmp;
    int rc = dyn_model_init(&tmp, DYN_MODEL_ARM_NCOORD, p->gravity);
    if (rc) return rc;

    dyn_model_body b;
    memset(&b, 0, sizeof b);
    strncpy(b.name, "trunk", DYN_MODEL_NAME_MAX - 1);
    b.parent = DYN_MODEL_GROUND;
    b.nprim = 6;
    b.prim[0] = prim(DYN_MODEL_PRIM_TRANS, 0, 1.0, DYN_MODEL_ARM_TRUNK_X);
    b.prim[1] = prim(DYN_MODEL_PRIM_TRANS, 1, 1.0, DYN_MODEL_ARM_TRUNK_Y);
    b.prim[2] = prim(DYN_MODEL_PRIM_TRANS, 2, 1.0, DYN_MODEL_ARM_TRUNK_Z);
    b.prim[3] = prim(DYN_MODEL_PRIM_ROT, 1, 1.0, DYN_MODEL_ARM_TRUNK_TILT);
    b.prim[4] = prim(DYN_MODEL_PRIM_ROT, 0, -1.0, DYN_MODEL_ARM_TRUNK_LEAN);
    b.prim[5] = prim(DYN_MODEL_PRIM_ROT, 2, 1.0, DYN_MODEL_ARM_TRUNK_ROT);
    b.mass = p->frac_trunk * p->body_mass;
    b.com[2] = 0.5 * p->trunk_length; /* the trunk cylinder rises from its origin */
    dyn_model_cylinder_inertia(b.mass, p->trunk_radius, p->trunk_length, b.inertia);
    if ((rc = dyn_model_add_body(&tmp, &b, NULL))) return rc;

    arm_segment(&b, "upper_arm", DYN_MODEL_ARM_TRUNK, p->frac_upper * p->body_mass, p->upper_length,
                p->upper_radius);
    memcpy(b.offset, p->ghjc, sizeof b.offset);
    b.nprim = 3;
    b.prim[0] = prim(DYN_MODEL_PRIM_ROT, 0, -1.0, DYN_MODEL_ARM_GH_ABD);
    b.prim[1] = prim(DYN_MODEL_PRIM_ROT, 1, 1.0, DYN_MODEL_ARM_GH_HABD);
    b.prim[2] = prim(DYN_MODEL_PRIM_ROT, 2, 1.0, DYN_MODEL_ARM_GH_AXIAL);
    if ((rc = dyn_model_add_body(&tmp, &b, NULL))) return rc;

    arm_segment(&b, "forearm", DYN_MODEL_ARM_UPPER, p->frac_fore * p->body_mass, p->fore_length,
                p->fore_radius);
    b.offset[2] = -p->upper_length;
    b.nprim = 1;
    b.prim[0] = prim(DYN_MODEL_PRIM_ROT, 1, -1.0, DYN_MODEL_ARM_ELBOW_FLEX);
    if ((rc = dyn_model_add_body(&tmp, &b, NULL))) return rc;

    arm_segment(&b, "hand", DYN_MODEL_ARM_FORE, p->frac_hand * p->body_mass, p->hand_length,
                p->hand_radius);
    b.offset[2] = -p->fore_length;
    b.nprim = 3;
    b.prim[0] = prim(DYN_MODEL_PRIM_ROT, 1, -1.0, DYN_MODEL_ARM_WRIST_FLEX);
    b.prim[1] = prim(DYN_MODEL_PRIM_ROT, 0, 1.0, DYN_MODEL_ARM_WRIST_DEV);
    b.prim[2] = prim(DYN_MODEL_PRIM_ROT, 2, 1.0, DYN_MODEL_ARM_PRONATION);
    if ((rc = dyn_model_add_body(&tmp, &b, NULL))) return rc;

    memset(&b, 0, sizeof b);
    strncpy(b.name, "ball", DYN_MODEL_NAME_MAX - 1);
    b.parent = DYN_MODEL_ARM_HAND;
    b.offset[2] = -p->hand_length;
    b.mass = p->ball_mass;
    if ((rc = dyn_model_add_body(&tmp, &b, NULL))) return rc;

    if (p->with_muscles) {
        static const char *const names[DYN_MODEL_ARM_NMUSCLE] = {
            "biceps", "triceps", "deltoid", "pectoralis_major", "infraspinatus"};
        for (size_t i = 0; i < DYN_MODEL_ARM_NMUSCLE; i++) {
            dyn_model_muscle mu;
            memset(&mu, 0, sizeof mu);
            strncpy(mu.name, names[i], DYN_MODEL_NAME_MAX - 1);
            const int elbow = i == DYN_MODEL_ARM_BICEPS || i == DYN_MODEL_ARM_TRICEPS;
            mu.origin_body = elbow ? DYN_MODEL_ARM_UPPER : DYN_MODEL_ARM_TRUNK;
            mu.insertion_body = elbow ? DYN_MODEL_ARM_FORE : DYN_MODEL_ARM_UPPER;
            memcpy(mu.origin, p->muscle[i].origin, sizeof mu.origin);
            memcpy(mu.insertion, p->muscle[i].insertion, sizeof mu.insertion);
            mu.law = p->muscle[i].law;
            if ((rc = dyn_model_add_muscle(&tmp, &mu, NULL))) return rc;
        }
    }
    if ((rc = dyn_model_check(&tmp))) return rc;
    *m = tmp;
    return DYN_MODEL_OK;
}

int dyn_model_arm_attachments(const dyn_model_arm_landmarks *lm, dyn_model_arm_param *p)
{
    if (!lm || !p) return DYN_MODEL_EINVAL;
    const double s[] = {lm->upper_length,     lm->biceps_insertion, lm->triceps_insertion,
                        lm->deltoid_lateral,  lm->deltoid_fraction, lm->pec_anterior,
                        lm->pec_fraction};
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++)
        if (!isfinite(s[i])) return DYN_MODEL_EINVAL;
    if (!finite3(lm->rsac) || !finite3(lm->clav) || !finite3(lm->rsaa) ||
        !finite3(lm->infra_origin_offset) || !finite3(lm->infra_insertion))
        return DYN_MODEL_EINVAL;
    if (lm->upper_length <= 0) return DYN_MODEL_ERANGE;

    dyn_model_arm_muscle *mu = p->muscle;
    const double l4 = lm->upper_length;
    const double zero[3] = {0, 0, 0};
    memcpy(mu[DYN_MODEL_ARM_BICEPS].origin, zero, sizeof zero); /* at the GHJC */
    const double bi[3] = {0, 0, -lm->biceps_insertion};
    memcpy(mu[DYN_MODEL_ARM_BICEPS].insertion, bi, sizeof bi);
    memcpy(mu[DYN_MODEL_ARM_TRICEPS].origin, zero, sizeof zero);
    const double ti[3] = {0, 0, lm->triceps_insertion};
    memcpy(mu[DYN_MODEL_ARM_TRICEPS].insertion, ti, sizeof ti);
    memcpy(mu[DYN_MODEL_ARM_DELTOID].origin, lm->rsac, sizeof lm->rsac);
    /* y is medial for a right arm, so lateral is -y. */
    const double di[3] = {0, -lm->deltoid_lateral, -lm->deltoid_fraction * l4};
    memcpy(mu[DYN_MODEL_ARM_DELTOID].insertion, di, sizeof di);
    memcpy(mu[DYN_MODEL_ARM_PEC_MAJOR].origin, lm->clav, sizeof lm->clav);
    const double pi[3] = {lm->pec_anterior, 0, -lm->pec_fraction * l4};
    memcpy(mu[DYN_MODEL_ARM_PEC_MAJOR].insertion, pi, sizeof pi);
    for (size_t k = 0; k < 3; k++)
        mu[DYN_MODEL_ARM_INFRASPINATUS].origin[k] = lm->rsaa[k] + lm->infra_origin_offset[k];
    memcpy(mu[DYN_MODEL_ARM_INFRASPINATUS].insertion, lm->infra_insertion, sizeof lm->infra_insertion);
    return DYN_MODEL_OK;
}
