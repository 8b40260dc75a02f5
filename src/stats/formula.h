/* formula.h - parser for the R/lme4 model-formula subset pitchlab fits (MODEL.md section 9).
 *
 * A formula such as `y ~ a * b + I(x / 10) + (1 + x | g) + (1 | site/day)` is parsed into a
 * response name, a table of variables (columns, factor(col), I(expression)), the fixed-effect
 * terms in R's order (by degree, then order of appearance; `a*b` = a + b + a:b,
 * `a/b` = a + a:b, `-1` / `0 +` drop the intercept) and the random-effect terms, one per
 * `(lhs | group)` bar with `g1/g2` expanded as lme4 does: `(1 | a/b)` = `(1 | b:a) + (1 | a)`.
 * The parser knows nothing of data: whether a name is numeric or categorical is decided by
 * the design module (design.h).  Labels are R's deparse of each variable (`I(x/10)`,
 * `I(x * 2)`, `factor(type)`) so that design column names match R's model.matrix.
 *
 * The parse result is a plain read-only tree owned by the caller (stats_formula_free).
 */
#ifndef PITCHLAB_FORMULA_H
#define PITCHLAB_FORMULA_H

#include <stddef.h>
#include <stdint.h>

/* A formula may name at most this many distinct variables (terms are bit sets of them). */
#define STATS_FORMULA_MAX_VARS 64
/* A formula's fixed part, or the left side of one bar, may expand to at most this many terms
 * (a*b*c*... of k names gives 2^k - 1: ten crossed names fit, eleven do not).  The
 * expansion is refused as soon as it passes the limit, so any formula is parsed or refused
 * in milliseconds. */
#define STATS_FORMULA_MAX_TERMS 1024
/* Formulas longer than this are rejected before parsing. */
#define STATS_FORMULA_MAX_LENGTH 8192

typedef enum stats_formula_status {
    STATS_FORMULA_OK = 0,
    STATS_FORMULA_E_NOMEM,     /* allocation failed */
    STATS_FORMULA_E_SYNTAX,    /* the text does not parse; stats_formula_error says where and what was expected */
    STATS_FORMULA_E_UNSUPPORTED, /* valid R, but outside the subset (e.g. `^` between terms, `||`) */
    STATS_FORMULA_E_TOO_LARGE, /* more than STATS_FORMULA_MAX_VARS variables, STATS_FORMULA_MAX_TERMS terms or
                            STATS_FORMULA_MAX_LENGTH characters */
    STATS_FORMULA_E_ARG,       /* NULL argument */
    STATS_FORMULA_STATUS_COUNT
} stats_formula_status;

/* Where a parse failed: pos is the 1-based character position in the formula text
 * (0 when not applicable), msg says what was found and what was expected. */
typedef struct stats_formula_error {
    size_t pos;
    char msg[192];
} stats_formula_error;

/* Arithmetic inside I(): numbers, column names, + - * / ^, unary minus, parentheses. */
typedef enum stats_formula_expr_kind {
    STATS_FORMULA_EX_NUMBER,
    STATS_FORMULA_EX_COLUMN,
    STATS_FORMULA_EX_NEG,
    STATS_FORMULA_EX_ADD,
    STATS_FORMULA_EX_SUB,
    STATS_FORMULA_EX_MUL,
    STATS_FORMULA_EX_DIV,
    STATS_FORMULA_EX_POW,
    STATS_FORMULA_EX_PAREN
} stats_formula_expr_kind;

typedef struct stats_formula_expr {
    stats_formula_expr_kind kind;
    double number;              /* STATS_FORMULA_EX_NUMBER */
    char *column;               /* STATS_FORMULA_EX_COLUMN */
    struct stats_formula_expr *a, *b; /* operands (b unused by NEG and PAREN) */
} stats_formula_expr;

typedef enum stats_formula_var_kind {
    STATS_FORMULA_VAR_COLUMN, /* a column: numeric or categorical according to the data */
    STATS_FORMULA_VAR_FACTOR, /* factor(column): always categorical */
    STATS_FORMULA_VAR_EXPR,   /* I(expression): numeric */
    STATS_FORMULA_VAR_WITHIN, /* within(x, g): x minus the mean of x over the rows of x's level of g */
    STATS_FORMULA_VAR_BETWEEN /* between(x, g): the mean of x over the rows of the level of g */
} stats_formula_var_kind;

typedef struct stats_formula_var {
    stats_formula_var_kind kind;
    char *column;        /* COLUMN, FACTOR, WITHIN and BETWEEN (x) */
    stats_formula_expr *expr;  /* EXPR: the expression inside I() */
    char *label;         /* R's deparsed name: "Days", "factor(x)", "I(x/10)", "within(x, g)" */
    char *group;         /* WITHIN and BETWEEN: the grouping column g; else NULL */
} stats_formula_var;

/* One model term: an interaction of nvars variables (nvars = 1 for a main effect). */
typedef struct stats_formula_term {
    uint64_t mask;       /* bit v set when variable v takes part */
    size_t nvars;
    size_t *var;         /* variable indices, increasing */
    char *label;         /* R's term label, "recipe:temp" */
} stats_formula_term;

/* A linear predictor: intercept flag plus terms in R's order. */
typedef struct stats_formula_terms {
    int intercept;
    size_t nterms;
    stats_formula_term *terms;
} stats_formula_terms;

/* One random-effects bar (lhs | group); group is an interaction of ngroup columns. */
typedef struct stats_formula_ranef {
    stats_formula_terms lhs;
    size_t ngroup;
    char **group;        /* column names, in the order of the label */
    char *group_label;   /* "Subject", "cask:batch" */
} stats_formula_ranef;

typedef struct stats_formula {
    char *text;          /* copy of the parsed text */
    char *response;      /* outcome column */
    size_t nvars;
    stats_formula_var *vars;
    stats_formula_terms fixed;
    size_t nranef;
    stats_formula_ranef *ranef;
} stats_formula;

/* Parses text.  On success *out is a new formula the caller frees with stats_formula_free.  On
 * failure *out is NULL and, when err is not NULL, err holds the position and the reason.
 * Success does not mean the names exist in any data set. */
__attribute__((warn_unused_result))
int stats_formula_parse(const char *text, stats_formula **out, stats_formula_error *err);

/* Parses text as stats_formula_parse does but crosses nothing (a*b and a:b give a + b), so it
 * runs in time linear in the text whatever the formula expands to.  The result names every
 * variable, the response and every grouping column, for checking names against the data
 * before the full parse; its terms are not the model's.  Same contract for *out and err. */
__attribute__((warn_unused_result))
int stats_formula_parse_names(const char *text, stats_formula **out, stats_formula_error *err);

/* Frees a formula from stats_formula_parse; accepts NULL. */
void stats_formula_free(stats_formula *f);

/* Static English message for a stats_formula_status; never NULL. */
const char *stats_formula_strerror(int status);

/* Writes a number the way R's deparse and as.character print a double (15 significant
 * digits, fixed or scientific notation, whichever is narrower: 10, 0.5, 1e+05, 1e-04).
 * buf must hold at least 32 bytes. */
void stats_formula_format_number(double x, char *buf, size_t len);

#endif
