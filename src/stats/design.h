/* design.h - from a parsed formula and a table of columns to the matrices of a linear mixed
 * model (MODEL.md section 9): outcome y, fixed-effects matrix X with R's model.matrix
 * column names, and one block per random-effects term (grouping-factor level of every row
 * and the term's Z columns), in lme4's order of terms.  Also the rows of an emmeans-style
 * reference grid for a factor.
 *
 * Coding follows R: text columns and factor(x) are categorical with treatment contrasts, the
 * first level (sort order, or the caller's order) being the reference; a factor in an
 * interaction is coded by contrasts when the term without it is contained in a preceding
 * term (R's TermCode), else by indicators; without an intercept the first factor gets
 * indicators.  Unused levels are dropped (lmer's model frame does so).  Text levels sort by
 * byte value (C locale); numeric values used as factors sort numerically and are labelled as
 * R's as.character writes them.
 *
 * A design copies what it needs: the frame may be freed after stats_design_build returns.
 */
#ifndef PITCHLAB_DESIGN_H
#define PITCHLAB_DESIGN_H

#include <stddef.h>

#include "stats/formula.h"

/* Reference grids with more cells (product of the factors' level counts) are refused. */
#define STATS_DESIGN_MAX_GRID_CELLS 1000000

typedef enum stats_design_status {
    STATS_DESIGN_OK = 0,
    STATS_DESIGN_E_NOMEM,
    STATS_DESIGN_E_ARG,             /* NULL argument or inconsistent frame (column without data) */
    STATS_DESIGN_E_EMPTY,           /* no rows */
    STATS_DESIGN_E_NO_COLUMN,       /* the formula names a column the frame does not have */
    STATS_DESIGN_E_OUTCOME_TEXT,    /* the outcome column is not numeric */
    STATS_DESIGN_E_CONSTANT_OUTCOME, /* every outcome value is the same */
    STATS_DESIGN_E_TEXT_IN_EXPR,    /* a text column inside I() */
    STATS_DESIGN_E_NONFINITE,       /* NaN or infinite value (data, or I() result) */
    STATS_DESIGN_E_LEVEL,           /* a value missing from the caller's level order */
    STATS_DESIGN_E_RANK,            /* X is rank deficient; the message names the columns */
    STATS_DESIGN_E_ONE_LEVEL,       /* a grouping factor (or a fixed factor) with a single level */
    STATS_DESIGN_E_TOO_MANY_LEVELS, /* a random-effects term has as many coefficients as rows */
    STATS_DESIGN_E_NOT_FACTOR,      /* reference grid asked for a label that is no fixed factor */
    STATS_DESIGN_E_TOO_LARGE,       /* reference grid above STATS_DESIGN_MAX_GRID_CELLS */
    STATS_DESIGN_E_AT,              /* a grid value for a name that is no plain numeric variable */
    STATS_DESIGN_STATUS_COUNT
} stats_design_status;

typedef struct stats_design_error {
    char msg[256]; /* what went wrong, naming the column, row (1-based) or X columns */
} stats_design_error;

typedef enum stats_design_coltype { STATS_DESIGN_NUMERIC, STATS_DESIGN_TEXT } stats_design_coltype;

/* One input column of n rows, borrowed for the duration of stats_design_build. */
typedef struct stats_design_column {
    const char *name;
    stats_design_coltype type;
    const double *num;        /* STATS_DESIGN_NUMERIC: n values */
    const char *const *text;  /* STATS_DESIGN_TEXT: n strings */
    /* Optional level order (R's relevel / factor(levels=)): levels[0] is the reference.
     * NULL = sort order.  Every value used must be listed. */
    const char *const *levels;
    size_t nlevels;
} stats_design_column;

typedef struct stats_design_frame {
    size_t n;
    size_t ncol;
    const stats_design_column *cols;
} stats_design_frame;

typedef struct stats_design stats_design;

/* Builds the model matrices for formula f over frame fr.  On success *out is a new design
 * (stats_design_free); on failure *out is NULL and err (when not NULL) says why. */
__attribute__((warn_unused_result))
int stats_design_build(const stats_formula *f, const stats_design_frame *fr, stats_design **out, stats_design_error *err);

/* Frees a design; accepts NULL. */
void stats_design_free(stats_design *d);

/* Static English message for a stats_design_status; never NULL. */
const char *stats_design_strerror(int status);

/* ---- fixed part (pointers stay valid until stats_design_free) ---- */
size_t stats_design_n(const stats_design *d);
size_t stats_design_p(const stats_design *d);
const char *stats_design_response(const stats_design *d);
const double *stats_design_y(const stats_design *d);           /* n values */
const double *stats_design_X(const stats_design *d);           /* n x p, row-major */
const char *stats_design_colname(const stats_design *d, size_t j); /* R's name: "(Intercept)", "recipeB:temp" */
/* Number of fixed terms (without the intercept) and R's label of term t ("recipe:temp"). */
size_t stats_design_nterms(const stats_design *d);
const char *stats_design_term_label(const stats_design *d, size_t t);
/* R's "assign": 0 for the intercept column, t + 1 when column j belongs to term t. */
size_t stats_design_col_term(const stats_design *d, size_t j);
int stats_design_has_intercept(const stats_design *d);

/* ---- random-effects terms, in lme4's order (decreasing number of levels) ---- */
size_t stats_design_nre(const stats_design *d);
const char *stats_design_re_group(const stats_design *d, size_t r);  /* grouping factor: "Subject", "cask:batch" */
const char *stats_design_re_name(const stats_design *d, size_t r);   /* VarCorr name: "Subject", "Subject.1" */
size_t stats_design_re_nlevels(const stats_design *d, size_t r);
const char *stats_design_re_level(const stats_design *d, size_t r, size_t l); /* level label */
const size_t *stats_design_re_index(const stats_design *d, size_t r);  /* n level indices */
size_t stats_design_re_k(const stats_design *d, size_t r);              /* columns of the term */
const double *stats_design_re_Z(const stats_design *d, size_t r);       /* n x k, row-major */
const char *stats_design_re_colname(const stats_design *d, size_t r, size_t j); /* "(Intercept)", "Days" */

/* ---- reference grid (emmeans' default) ----
 * For the fixed factor whose label is `factor` ("Type", "factor(x)"): one row per level of
 * X at the grid point where that factor is at the level, every numeric column is at its
 * sample mean (I() expressions evaluated at the means, as emmeans does), and each other
 * factor is averaged over its levels with equal weights.  stats_design_ref_grid writes
 * nlevels x p values (row-major) into L, which the caller provides. */
__attribute__((warn_unused_result))
int stats_design_ref_grid_size(const stats_design *d, const char *factor, size_t *nlevels);
__attribute__((warn_unused_result))
int stats_design_ref_grid(const stats_design *d, const char *factor, double *L, stats_design_error *err);
/* A value a numeric variable takes in the reference grid instead of its mean (emmeans'
 * `at = list(x = 90)`). */
typedef struct stats_design_at {
    const char *name;   /* a numeric column used as a plain term of the fixed effects */
    double value;
} stats_design_at;

/* stats_design_ref_grid with the variables of at[0..nat-1] at the given values.  factor NULL
 * gives one row averaged over every factor (emmeans' ~1).  STATS_DESIGN_E_AT when a name is no
 * plain numeric variable, or when it also enters the model through I(), within() or
 * between() (whose grid values this module cannot recompute). */
__attribute__((warn_unused_result))
int stats_design_ref_grid_at(const stats_design *d, const char *factor, const stats_design_at *at, size_t nat, double *L,
                       stats_design_error *err);

/* Label of level i of the fixed factor `factor`, or NULL when there is no such level. */
const char *stats_design_factor_level(const stats_design *d, const char *factor, size_t i);

#endif
