/* model.h - the mechanism as data: bodies, joints, muscle elements (MODEL.md 3-5).
 *
 * A mechanism is a tree of rigid bodies.  Each body hangs from its parent (or the ground)
 * at a fixed offset and moves relative to it through a short sequence of elementary joint
 * motions ("primitives"): a rotation about, or a translation along, one axis of the
 * current (already moved) frame, by +q or -q of one generalized coordinate.  This is the
 * intrinsic Cardan convention of MODEL.md 3, so R_H = R_T Rx(-abd) Ry(hz) Rz(ax) is the
 * humerus hanging from the trunk at the GHJC with primitives (rot x, -1, abd), (rot y,
 * +1, hz), (rot z, +1, ax).  Mass properties are a mass, a centre of mass and principal
 * moments of inertia along the body's axes.  Muscle elements are straight lines between a
 * point fixed in one body (or the ground) and a point fixed in another, with the
 * constitutive law of muscle.h.
 *
 * The four-cylinder arm of MODEL.md 4 is one instance, built by dyn_model_arm_build from a
 * parameter struct the caller fills (from the database: nothing here is a literal of the
 * model); pendulums and other test mechanisms are others.  The struct is public plain data
 * so the what-if stage can change any number; lagrange.h, newton.h and forward.h validate
 * it with dyn_model_check before use. */
#ifndef PITCHLAB_DYN_MODEL_H
#define PITCHLAB_DYN_MODEL_H

#include <stddef.h>

#include "dyn/hyperdual.h"
#include "dyn/muscle.h"

#define DYN_MODEL_MAX_COORDS DYN_HYPERDUAL_N /* generalized coordinates of one mechanism */
#define DYN_MODEL_MAX_BODIES 8
#define DYN_MODEL_MAX_PRIMS 6     /* elementary motions in one joint */
#define DYN_MODEL_MAX_MUSCLES 8
#define DYN_MODEL_NAME_MAX 24     /* bytes of a body or muscle name, with the NUL */
#define DYN_MODEL_GROUND (-1)     /* parent / attachment index of the lab frame */

typedef enum {
    DYN_MODEL_OK = 0,
    DYN_MODEL_EINVAL,    /* NULL pointer or non-finite number */
    DYN_MODEL_ERANGE,    /* negative mass or inertia, a sign other than +-1, ... */
    DYN_MODEL_ETOPOLOGY, /* parent or attachment body that does not precede / exist */
    DYN_MODEL_ECOORD,    /* a coordinate index out of range, or a coordinate no joint uses */
    DYN_MODEL_EFULL,     /* more bodies, primitives, muscles or coordinates than the maxima */
    DYN_MODEL_EMUSCLE,   /* a muscle law that dyn_muscle_check rejects */
    DYN_MODEL_NSTATUS
} dyn_model_status;

typedef enum { DYN_MODEL_PRIM_ROT = 0, DYN_MODEL_PRIM_TRANS = 1 } dyn_model_prim_kind;

/* One elementary motion: the child frame is the current frame rotated about (or moved
 * along) its own axis `axis` (0 = x, 1 = y, 2 = z) by sign * q[coord]. */
typedef struct {
    int kind;     /* dyn_model_prim_kind */
    int axis;
    double sign;  /* +1 or -1: clinical angles that are the negative of the raw rotation */
    size_t coord;
} dyn_model_prim;

typedef struct {
    char name[DYN_MODEL_NAME_MAX];
    int parent;                  /* index of an earlier body, or DYN_MODEL_GROUND */
    double offset[3];            /* joint origin in the parent's frame (lab for ground), m */
    double offset_rate[3];       /* its velocity and acceleration in the parent's axes, for */
    double offset_accel[3];      /* a joint centre that follows a measured path (MODEL.md 4's
                                    option for the GHJC); zero for a fixed joint */
    size_t nprim;
    dyn_model_prim prim[DYN_MODEL_MAX_PRIMS];
    double mass;                 /* kg, >= 0 (0: a massless frame carrying children) */
    double com[3];               /* centre of mass in the body's own frame, m */
    double inertia[3];           /* principal moments about the com along x, y, z, kg m^2 */
} dyn_model_body;

typedef struct {
    char name[DYN_MODEL_NAME_MAX];
    int origin_body;             /* body index or DYN_MODEL_GROUND */
    double origin[3];            /* in the origin body's frame, m */
    int insertion_body;
    double insertion[3];
    dyn_muscle_law law;
} dyn_model_muscle;

typedef struct {
    size_t ncoord, nbody, nmuscle;
    double gravity[3];           /* lab frame, m/s^2 (MODEL.md 1: (0, 0, -9.81)) */
    dyn_model_body body[DYN_MODEL_MAX_BODIES];
    dyn_model_muscle muscle[DYN_MODEL_MAX_MUSCLES];
} dyn_model;

/* ---- the arm of MODEL.md 3-5 -------------------------------------------------------- */

/* Coordinates in MODEL.md 3 order (lengths in m, angles in rad, clinical signs). */
enum {
    DYN_MODEL_ARM_TRUNK_X, DYN_MODEL_ARM_TRUNK_Y, DYN_MODEL_ARM_TRUNK_Z,
    DYN_MODEL_ARM_TRUNK_TILT, DYN_MODEL_ARM_TRUNK_LEAN, DYN_MODEL_ARM_TRUNK_ROT,
    DYN_MODEL_ARM_GH_ABD, DYN_MODEL_ARM_GH_HABD, DYN_MODEL_ARM_GH_AXIAL,
    DYN_MODEL_ARM_ELBOW_FLEX,
    DYN_MODEL_ARM_WRIST_FLEX, DYN_MODEL_ARM_WRIST_DEV, DYN_MODEL_ARM_PRONATION,
    DYN_MODEL_ARM_NCOORD
};
enum { DYN_MODEL_ARM_TRUNK, DYN_MODEL_ARM_UPPER, DYN_MODEL_ARM_FORE, DYN_MODEL_ARM_HAND, DYN_MODEL_ARM_BALL, DYN_MODEL_ARM_NBODY };
enum {
    DYN_MODEL_ARM_BICEPS, DYN_MODEL_ARM_TRICEPS, DYN_MODEL_ARM_DELTOID, DYN_MODEL_ARM_PEC_MAJOR, DYN_MODEL_ARM_INFRASPINATUS,
    DYN_MODEL_ARM_NMUSCLE
};

/* Attachment points of one element in its two bodies' frames (MODEL.md 5 table): biceps
 * and triceps run humerus -> forearm, the other three trunk -> humerus. */
typedef struct {
    double origin[3];
    double insertion[3];
    dyn_muscle_law law;
} dyn_model_arm_muscle;

typedef struct {
    double body_mass;                  /* kg */
    double frac_trunk, frac_upper, frac_fore, frac_hand; /* of body mass (Clauser, ...) */
    double trunk_length, trunk_radius; /* L1, L2: trunk origin up to shoulder level */
    double upper_length, upper_radius; /* L4, L3 */
    double fore_length, fore_radius;   /* L5, L6 */
    double hand_length, hand_radius;   /* L7, L8 */
    double ghjc[3];                    /* trial-mean GHJC in the trunk frame, m; to use the
                                          measured path instead, set the upper arm's
                                          offset, offset_rate and offset_accel per frame */
    double ball_mass;                  /* point mass at the hand's end, kg; 0 = no ball */
    double gravity[3];
    int with_muscles;                  /* 0: rigid bodies only; else the five elements */
    dyn_model_arm_muscle muscle[DYN_MODEL_ARM_NMUSCLE];
} dyn_model_arm_param;

/* Trial-mean landmarks (trunk frame, m) and MODEL.md 5's offsets from which
 * dyn_model_arm_attachments places the five elements. */
typedef struct {
    double upper_length;        /* L4 */
    double rsac[3], clav[3], rsaa[3];
    double infra_origin_offset[3]; /* added to RSAA, trunk frame: (-0.01, 0.08, -0.05) */
    double biceps_insertion;    /* m distal of the EJC on the forearm axis (0.02) */
    double triceps_insertion;   /* m proximal of the EJC (0.02) */
    double deltoid_lateral;     /* m lateral of the shaft (0.01) */
    double deltoid_fraction;    /* of L4 below the GHJC (0.45) */
    double pec_anterior;        /* m anterior of the shaft (0.01) */
    double pec_fraction;        /* of L4 below the GHJC (0.15) */
    double infra_insertion[3];  /* humerus frame (-0.018, -0.018, 0) */
} dyn_model_arm_landmarks;

/* Message for a status code; never NULL. */
const char *dyn_model_strerror(int status);

/* Empties *m and sets its coordinate count and gravity.  Returns DYN_MODEL_EINVAL for
 * NULL or non-finite gravity, DYN_MODEL_ECOORD for ncoord 0 or above DYN_MODEL_MAX_COORDS. */
__attribute__((warn_unused_result))
int dyn_model_init(dyn_model *m, size_t ncoord, const double gravity[3]);

/* Appends a copy of *b and returns its index in *index (may be NULL).  The body is checked
 * alone (finite numbers, mass >= 0, inertia >= 0, parent before it, primitives valid and
 * within ncoord); *m is unchanged on error. */
__attribute__((warn_unused_result))
int dyn_model_add_body(dyn_model *m, const dyn_model_body *b, size_t *index);

/* Appends a copy of *mu (bodies must exist, points finite, law valid). */
__attribute__((warn_unused_result))
int dyn_model_add_muscle(dyn_model *m, const dyn_model_muscle *mu, size_t *index);

/* Checks a whole model (as the engines do before every use, since the struct is public):
 * every rule of add_body / add_muscle, and that every coordinate drives some primitive
 * (an unused coordinate has no inertia and would make M(q) singular). */
__attribute__((warn_unused_result))
int dyn_model_check(const dyn_model *m);

/* Principal inertias of a uniform solid cylinder of mass m, radius r, length h with its
 * long axis along z: out = (m (3 r^2 + h^2) / 12, same, m r^2 / 2). */
void dyn_model_cylinder_inertia(double m, double r, double h, double out[3]);

/* spans[k] = 1 when coordinate k moves muscle i's insertion relative to its origin by the
 * tree's structure (a primitive on the path between the two bodies), else 0; entries from
 * ncoord up are 0.  A muscle's moment arm on a coordinate it does not span is exactly 0. */
__attribute__((warn_unused_result))
int dyn_model_muscle_spans(const dyn_model *m, size_t muscle, unsigned char spans[DYN_MODEL_MAX_COORDS]);

/* Builds the arm of MODEL.md 3-4 into *m: 13 coordinates in the DYN_ARM_* order; trunk
 * (translations along lab x, y, z, then Ry(tilt) Rx(-lean) Rz(rot); cylinder from the
 * trunk origin up to L1), upper arm at the GHJC (Rx(-abd) Ry(hz) Rz(ax)), forearm at
 * (0, 0, -L4) (Ry(-flex)), hand at (0, 0, -L5) (Ry(-wflex) Rx(dev) Rz(pron)), the three
 * arm cylinders hanging down their -z axis from their proximal joint, and the ball, a
 * point mass ball_mass fixed at the hand's end (0, 0, -L7) (set
 * m->body[DYN_MODEL_ARM_BALL].mass to 0 from ball release on; a hand-held load is the same
 * body).  Masses are the fractions times body_mass, so every net moment scales with it.
 * The "lab" of this model is the throw's heading frame H of src/kin/cardan.h
 * (R_T = H Ry(tilt) Rx(-lean) Rz(rot)): pass the trunk origin as H' p_lab and read the
 * trunk base forces in H's axes.  H turns about the vertical only, so gravity is the same
 * in both frames and nothing else changes.  With with_muscles the five
 * elements follow in DYN_ARM_* order.  Returns DYN_MODEL_EINVAL for NULL or non-finite
 * parameters, DYN_MODEL_ERANGE for a non-positive length, radius or body mass or a
 * negative fraction or ball mass, DYN_MODEL_EMUSCLE for an invalid law. */
__attribute__((warn_unused_result))
int dyn_model_arm_build(const dyn_model_arm_param *p, dyn_model *m);

/* Places the five elements' origins and insertions from trial-mean landmarks per the
 * MODEL.md 5 table; leaves every other field of *p (including the laws) alone. */
__attribute__((warn_unused_result))
int dyn_model_arm_attachments(const dyn_model_arm_landmarks *lm, dyn_model_arm_param *p);

#endif
