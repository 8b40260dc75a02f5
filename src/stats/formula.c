/* formula.c - recursive-descent parser for the R/lme4 formula subset (MODEL.md section 9;
 * the grammar and R's precedence, `^` > `:` > `*` `/` > `+` `-`, are described in formula.h).
 *
 * Terms are bit sets of variable indices, so R's term algebra (a:b is the union of the
 * operands' sets, a*b = a + b + a:b, a - b removes b's sets) is a few mask operations.
 * Variables are identified by their deparsed label, as R identifies them by expression.
 */
#include "stats/formula.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const formula_messages[STATS_FORMULA_STATUS_COUNT] = {
    [STATS_FORMULA_OK] = "success",
    [STATS_FORMULA_E_NOMEM] = "out of memory",
    [STATS_FORMULA_E_SYNTAX] = "formula syntax error",
    [STATS_FORMULA_E_UNSUPPORTED] = "formula construct not supported",
    [STATS_FORMULA_E_TOO_LARGE] = "formula too large",
    [STATS_FORMULA_E_ARG] = "invalid argument",
};

const char *stats_formula_strerror(int status)
{
    if (status < 0 || status >= STATS_FORMULA_STATUS_COUNT || !formula_messages[status])
        return "unknown formula status";
    return formula_messages[status];
}

/* ---- number formatting as R's formatReal with 15 digits ------------------------------ */

void stats_formula_format_number(double x, char *buf, size_t len)
{
    if (len < 2) {
        if (len) buf[0] = 0;
        return;
    }
    if (isnan(x)) { snprintf(buf, len, "NaN"); return; }
    if (isinf(x)) { snprintf(buf, len, x > 0 ? "Inf" : "-Inf"); return; }
    if (x == 0) { snprintf(buf, len, "0"); return; }
    /* The value R keeps: 15 significant digits; then the fewest digits that show it. */
    char ref[40], tmp[40];
    snprintf(ref, sizeof ref, "%.14e", x);
    double target = strtod(ref, NULL);
    int d = 1;
    for (; d < 15; d++) {
        snprintf(tmp, sizeof tmp, "%.*e", d - 1, x);
        if (strtod(tmp, NULL) == target) break;
    }
    snprintf(tmp, sizeof tmp, "%.*e", d - 1, x);
    const char *e = strchr(tmp, 'e');
    int ex = e ? atoi(e + 1) : 0;
    int neg = x < 0;
    int wsci = neg + (d > 1 ? d + 1 : 1) + (abs(ex) >= 100 ? 5 : 4);
    int dec = d - 1 - ex;
    if (dec < 0) dec = 0;
    int wfix = ex >= 0 ? neg + ex + 1 + (dec > 0 ? dec + 1 : 0) : neg + 2 + dec;
    if (wfix <= wsci) {
        snprintf(buf, len, "%.*f", dec, x);
    } else {
        /* R writes the exponent with at least two digits, as C does. */
        snprintf(buf, len, "%.*e", d - 1, x);
    }
}

/* ---- growable string ---------------------------------------------------------------- */

typedef struct sbuf {
    char *s;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_put(sbuf *b, const char *t)
{
    size_t m = strlen(t);
    if (b->oom) return;
    if (b->n + m + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 32;
        while (cap < b->n + m + 1) cap *= 2;
        char *s = realloc(b->s, cap);
        if (!s) { b->oom = 1; return; }
        b->s = s;
        b->cap = cap;
    }
    memcpy(b->s + b->n, t, m + 1);
    b->n += m;
}

/* ---- parser state --------------------------------------------------------------------- */

typedef enum tok_kind {
    TK_END, TK_NAME, TK_NUM, TK_TILDE, TK_PLUS, TK_MINUS, TK_STAR, TK_SLASH, TK_COLON,
    TK_CARET, TK_LPAREN, TK_RPAREN, TK_BAR, TK_COMMA, TK_BAD
} tok_kind;

typedef struct token {
    tok_kind kind;
    size_t start, len; /* 0-based offset into the text */
    double num;
} token;

typedef enum icpt_state { ICPT_UNSET = 0, ICPT_ADD, ICPT_DROP } icpt_state;

/* A list of terms (bit sets) under construction, with the 1/0 intercept markers seen. */
typedef struct tlist {
    uint64_t *t;
    size_t n, cap;
    icpt_state icpt;
} tlist;

typedef struct parser {
    const char *s;
    size_t i;
    token tok;
    stats_formula *f;
    stats_formula_error *err;
    int status;
    size_t nranef_cap;
    int last_was_bar; /* the primary just parsed was a bar: no operator may follow */
    int names_only;   /* stats_formula_parse_names: interactions become unions, nothing is crossed */
} parser;

static const char *tok_name(tok_kind k)
{
    switch (k) {
    case TK_END: return "end of formula";
    case TK_NAME: return "a name";
    case TK_NUM: return "a number";
    case TK_TILDE: return "'~'";
    case TK_PLUS: return "'+'";
    case TK_MINUS: return "'-'";
    case TK_STAR: return "'*'";
    case TK_SLASH: return "'/'";
    case TK_COLON: return "':'";
    case TK_CARET: return "'^'";
    case TK_LPAREN: return "'('";
    case TK_RPAREN: return "')'";
    case TK_BAR: return "'|'";
    case TK_COMMA: return "','";
    case TK_BAD: return "an invalid character";
    }
    return "?";
}

/* Records the first error only: later ones are consequences. */
static int fail_at(parser *p, int status, size_t pos0, const char *fmt, ...)
{
    if (p->status) return p->status;
    p->status = status;
    if (p->err) {
        p->err->pos = pos0 + 1;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(p->err->msg, sizeof p->err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

static int expected(parser *p, const char *what)
{
    if (p->tok.kind == TK_NAME || p->tok.kind == TK_NUM || p->tok.kind == TK_BAD)
        return fail_at(p, STATS_FORMULA_E_SYNTAX, p->tok.start, "expected %s, found '%.*s'", what,
                       (int)(p->tok.len > 40 ? 40 : p->tok.len), p->s + p->tok.start);
    return fail_at(p, STATS_FORMULA_E_SYNTAX, p->tok.start, "expected %s, found %s", what,
                   tok_name(p->tok.kind));
}

static int is_name_start(int c) { return isalpha(c) || c == '.'; }
static int is_name_char(int c) { return isalnum(c) || c == '.' || c == '_'; }

static void next(parser *p)
{
    const char *s = p->s;
    size_t i = p->i;
    while (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r') i++;
    token t = {TK_BAD, i, 1, 0};
    unsigned char c = (unsigned char)s[i];
    if (c == 0) {
        t.kind = TK_END;
        t.len = 0;
    } else if (isdigit(c) || (c == '.' && isdigit((unsigned char)s[i + 1]))) {
        char *end;
        t.num = strtod(s + i, &end);
        t.kind = TK_NUM;
        t.len = (size_t)(end - (s + i));
    } else if (is_name_start(c)) {
        size_t j = i + 1;
        while (is_name_char((unsigned char)s[j])) j++;
        t.kind = TK_NAME;
        t.len = j - i;
    } else {
        switch (c) {
        case '~': t.kind = TK_TILDE; break;
        case '+': t.kind = TK_PLUS; break;
        case '-': t.kind = TK_MINUS; break;
        case '*': t.kind = TK_STAR; break;
        case '/': t.kind = TK_SLASH; break;
        case ':': t.kind = TK_COLON; break;
        case '^': t.kind = TK_CARET; break;
        case '(': t.kind = TK_LPAREN; break;
        case ')': t.kind = TK_RPAREN; break;
        case '|': t.kind = TK_BAR; break;
        case ',': t.kind = TK_COMMA; break;
        default: t.kind = TK_BAD; break;
        }
    }
    p->tok = t;
    p->i = t.start + t.len;
}

static int tok_is_name(const parser *p, const char *name)
{
    return p->tok.kind == TK_NAME && strlen(name) == p->tok.len &&
           memcmp(p->s + p->tok.start, name, p->tok.len) == 0;
}

/* Peeks whether the character after the current token (skipping blanks) is c. */
static int followed_by(const parser *p, char c)
{
    size_t i = p->i;
    while (p->s[i] == ' ' || p->s[i] == '\t' || p->s[i] == '\n' || p->s[i] == '\r') i++;
    return p->s[i] == c;
}

static char *tok_dup(parser *p)
{
    char *r = malloc(p->tok.len + 1);
    if (!r) {
        fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
        return NULL;
    }
    memcpy(r, p->s + p->tok.start, p->tok.len);
    r[p->tok.len] = 0;
    return r;
}

static char *str_dup(parser *p, const char *s)
{
    size_t n = strlen(s);
    char *r = malloc(n + 1);
    if (!r) {
        fail_at(p, STATS_FORMULA_E_NOMEM, 0, "out of memory");
        return NULL;
    }
    memcpy(r, s, n + 1);
    return r;
}

/* ---- expressions inside I() ------------------------------------------------------------ */

static void expr_free(stats_formula_expr *e)
{
    if (!e) return;
    expr_free(e->a);
    expr_free(e->b);
    free(e->column);
    free(e);
}

static stats_formula_expr *expr_new(parser *p, stats_formula_expr_kind k, stats_formula_expr *a, stats_formula_expr *b)
{
    stats_formula_expr *e = calloc(1, sizeof *e);
    if (!e) {
        fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
        expr_free(a);
        expr_free(b);
        return NULL;
    }
    e->kind = k;
    e->a = a;
    e->b = b;
    return e;
}

static stats_formula_expr *parse_aexpr(parser *p);

static stats_formula_expr *parse_aprimary(parser *p)
{
    if (p->status) return NULL;
    if (p->tok.kind == TK_NUM) {
        stats_formula_expr *e = expr_new(p, STATS_FORMULA_EX_NUMBER, NULL, NULL);
        if (e) e->number = p->tok.num;
        next(p);
        return e;
    }
    if (p->tok.kind == TK_NAME) {
        if (followed_by(p, '(')) {
            fail_at(p, STATS_FORMULA_E_UNSUPPORTED, p->tok.start,
                    "function '%.*s' is not supported inside I() (only + - * / ^)",
                    (int)p->tok.len, p->s + p->tok.start);
            return NULL;
        }
        stats_formula_expr *e = expr_new(p, STATS_FORMULA_EX_COLUMN, NULL, NULL);
        if (!e) return NULL;
        e->column = tok_dup(p);
        if (!e->column) {
            expr_free(e);
            return NULL;
        }
        next(p);
        return e;
    }
    if (p->tok.kind == TK_LPAREN) {
        next(p);
        stats_formula_expr *in = parse_aexpr(p);
        if (!in) return NULL;
        if (p->tok.kind != TK_RPAREN) {
            expected(p, "')'");
            expr_free(in);
            return NULL;
        }
        next(p);
        return expr_new(p, STATS_FORMULA_EX_PAREN, in, NULL);
    }
    expected(p, "a number, a column name or '(' in I()");
    return NULL;
}

static stats_formula_expr *parse_aunary(parser *p);

/* R: `^` binds tighter than unary minus and is right-associative; its exponent may be
 * signed (2^-1). */
static stats_formula_expr *parse_apow(parser *p)
{
    stats_formula_expr *a = parse_aprimary(p);
    if (!a) return NULL;
    if (p->tok.kind == TK_CARET) {
        next(p);
        stats_formula_expr *b = parse_aunary(p);
        if (!b) {
            expr_free(a);
            return NULL;
        }
        return expr_new(p, STATS_FORMULA_EX_POW, a, b);
    }
    return a;
}

static stats_formula_expr *parse_aunary(parser *p)
{
    if (p->status) return NULL;
    if (p->tok.kind == TK_MINUS) {
        next(p);
        stats_formula_expr *a = parse_aunary(p);
        return a ? expr_new(p, STATS_FORMULA_EX_NEG, a, NULL) : NULL;
    }
    if (p->tok.kind == TK_PLUS) { /* unary plus is a no-op in value; R keeps it, rarely used */
        fail_at(p, STATS_FORMULA_E_UNSUPPORTED, p->tok.start, "unary '+' is not supported in I()");
        return NULL;
    }
    return parse_apow(p);
}

static stats_formula_expr *parse_aterm(parser *p)
{
    stats_formula_expr *a = parse_aunary(p);
    while (a && (p->tok.kind == TK_STAR || p->tok.kind == TK_SLASH)) {
        stats_formula_expr_kind k = p->tok.kind == TK_STAR ? STATS_FORMULA_EX_MUL : STATS_FORMULA_EX_DIV;
        next(p);
        stats_formula_expr *b = parse_aunary(p);
        if (!b) {
            expr_free(a);
            return NULL;
        }
        a = expr_new(p, k, a, b);
    }
    return a;
}

static stats_formula_expr *parse_aexpr(parser *p)
{
    stats_formula_expr *a = parse_aterm(p);
    while (a && (p->tok.kind == TK_PLUS || p->tok.kind == TK_MINUS)) {
        stats_formula_expr_kind k = p->tok.kind == TK_PLUS ? STATS_FORMULA_EX_ADD : STATS_FORMULA_EX_SUB;
        next(p);
        stats_formula_expr *b = parse_aterm(p);
        if (!b) {
            expr_free(a);
            return NULL;
        }
        a = expr_new(p, k, a, b);
    }
    return a;
}

/* R's deparse: spaces around binary + - *, none around / and ^. */
static void deparse(sbuf *b, const stats_formula_expr *e)
{
    char num[40];
    switch (e->kind) {
    case STATS_FORMULA_EX_NUMBER:
        stats_formula_format_number(e->number, num, sizeof num);
        sb_put(b, num);
        break;
    case STATS_FORMULA_EX_COLUMN: sb_put(b, e->column); break;
    case STATS_FORMULA_EX_NEG: sb_put(b, "-"); deparse(b, e->a); break;
    case STATS_FORMULA_EX_PAREN: sb_put(b, "("); deparse(b, e->a); sb_put(b, ")"); break;
    case STATS_FORMULA_EX_ADD: deparse(b, e->a); sb_put(b, " + "); deparse(b, e->b); break;
    case STATS_FORMULA_EX_SUB: deparse(b, e->a); sb_put(b, " - "); deparse(b, e->b); break;
    case STATS_FORMULA_EX_MUL: deparse(b, e->a); sb_put(b, " * "); deparse(b, e->b); break;
    case STATS_FORMULA_EX_DIV: deparse(b, e->a); sb_put(b, "/"); deparse(b, e->b); break;
    case STATS_FORMULA_EX_POW: deparse(b, e->a); sb_put(b, "^"); deparse(b, e->b); break;
    }
}

/* ---- variables and terms --------------------------------------------------------------- */

/* Returns the index of the variable with this label, adding it (taking ownership of
 * column/expr/label) when new; (size_t)-1 on error (ownership released). */
static size_t add_var(parser *p, stats_formula_var_kind kind, char *column, stats_formula_expr *expr,
                      char *label, size_t pos0)
{
    stats_formula *f = p->f;
    for (size_t v = 0; v < f->nvars; v++) {
        if (strcmp(f->vars[v].label, label) == 0) {
            free(column);
            expr_free(expr);
            free(label);
            return v;
        }
    }
    if (f->nvars >= STATS_FORMULA_MAX_VARS) {
        fail_at(p, STATS_FORMULA_E_TOO_LARGE, pos0, "more than %d variables", STATS_FORMULA_MAX_VARS);
        free(column);
        expr_free(expr);
        free(label);
        return (size_t)-1;
    }
    stats_formula_var *nv = realloc(f->vars, (f->nvars + 1) * sizeof *nv);
    if (!nv) {
        fail_at(p, STATS_FORMULA_E_NOMEM, pos0, "out of memory");
        free(column);
        expr_free(expr);
        free(label);
        return (size_t)-1;
    }
    f->vars = nv;
    nv[f->nvars] = (stats_formula_var){kind, column, expr, label, NULL};
    return f->nvars++;
}

static void tl_free(tlist *l)
{
    free(l->t);
    l->t = NULL;
    l->n = l->cap = 0;
}

/* Adds a term unless already present (R's term sets have no duplicates); refuses to grow
 * beyond STATS_FORMULA_MAX_TERMS. */
static int tl_add(parser *p, tlist *l, uint64_t m)
{
    for (size_t i = 0; i < l->n; i++)
        if (l->t[i] == m) return 0;
    if (l->n >= STATS_FORMULA_MAX_TERMS)
        return fail_at(p, STATS_FORMULA_E_TOO_LARGE, p->tok.start,
                       "the formula expands to more than %d terms (each name crossed with '*' "
                       "doubles them)", STATS_FORMULA_MAX_TERMS);
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 8;
        uint64_t *t = realloc(l->t, cap * sizeof *t);
        if (!t) return fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
        l->t = t;
        l->cap = cap;
    }
    l->t[l->n++] = m;
    return 0;
}

static int tl_union(parser *p, tlist *a, const tlist *b)
{
    for (size_t i = 0; i < b->n; i++)
        if (tl_add(p, a, b->t[i])) return p->status;
    if (b->icpt != ICPT_UNSET) a->icpt = b->icpt;
    return 0;
}

/* A product term and where it first appeared, for removing duplicates by sorting. */
typedef struct tl_prod {
    uint64_t mask;
    size_t first;
} tl_prod;

static int prod_by_mask(const void *x, const void *y)
{
    const tl_prod *a = x, *b = y;
    if (a->mask != b->mask) return a->mask < b->mask ? -1 : 1;
    return a->first < b->first ? -1 : a->first > b->first;
}

static int prod_by_first(const void *x, const void *y)
{
    const tl_prod *a = x, *b = y;
    return a->first < b->first ? -1 : a->first > b->first;
}

/* a:b: every union of a term of a with a term of b, in R's order (first occurrence).  Both
 * lists hold at most STATS_FORMULA_MAX_TERMS terms, so the products are sorted once to drop
 * duplicates (n log n) instead of being compared pairwise.  In names-only mode a:b is the
 * union of a and b. */
static int tl_interact(parser *p, tlist *out, const tlist *a, const tlist *b)
{
    if (p->names_only) {
        tlist ua = *a, ub = *b;
        ua.icpt = ub.icpt = ICPT_UNSET;
        int rc = tl_union(p, out, &ua);
        return rc ? rc : tl_union(p, out, &ub);
    }
    size_t n = a->n * b->n;
    if (n == 0) return 0;
    tl_prod *pr = malloc(n * sizeof *pr);
    if (!pr) return fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
    size_t k = 0;
    for (size_t i = 0; i < a->n; i++)
        for (size_t j = 0; j < b->n; j++, k++) pr[k] = (tl_prod){a->t[i] | b->t[j], k};
    qsort(pr, n, sizeof *pr, prod_by_mask);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (i == 0 || pr[i].mask != pr[i - 1].mask) pr[u++] = pr[i];
    qsort(pr, u, sizeof *pr, prod_by_first);
    int rc = 0;
    for (size_t i = 0; !rc && i < u; i++) rc = tl_add(p, out, pr[i].mask);
    free(pr);
    return rc;
}

static int parse_sum(parser *p, tlist *out, int top);

static int parse_group(parser *p);

/* within(x, g) / between(x, g): x minus its mean over the rows of each level of g, and that
 * mean.  The label is "within(x, g)" whatever the spacing of the text. */
static int parse_decomposed(parser *p, tlist *out, size_t pos0)
{
    int within = tok_is_name(p, "within");
    const char *fn = within ? "within" : "between";
    next(p);
    next(p);
    char *names[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        if (p->tok.kind != TK_NAME || followed_by(p, '(')) {
            free(names[0]);
            return expected(p, k ? "the grouping column after ',' in within(x, g) / between(x, g)"
                                 : "a numeric column in within(x, g) / between(x, g)");
        }
        if (!(names[k] = tok_dup(p))) {
            free(names[0]);
            return p->status;
        }
        next(p);
        if (p->tok.kind != (k ? TK_RPAREN : TK_COMMA)) {
            free(names[0]);
            free(names[1]);
            return expected(p, k ? "')' closing within(x, g) / between(x, g)"
                                 : "',' between the column and the grouping column");
        }
        next(p);
    }
    sbuf b = {0};
    sb_put(&b, fn);
    sb_put(&b, "(");
    sb_put(&b, names[0]);
    sb_put(&b, ", ");
    sb_put(&b, names[1]);
    sb_put(&b, ")");
    if (b.oom) {
        free(b.s);
        free(names[0]);
        free(names[1]);
        return fail_at(p, STATS_FORMULA_E_NOMEM, pos0, "out of memory");
    }
    size_t v = add_var(p, within ? STATS_FORMULA_VAR_WITHIN : STATS_FORMULA_VAR_BETWEEN, names[0], NULL, b.s, pos0);
    if (v == (size_t)-1) {
        free(names[1]);
        return p->status;
    }
    if (p->f->vars[v].group)
        free(names[1]); /* the same label seen before: its group is already stored */
    else
        p->f->vars[v].group = names[1];
    return tl_add(p, out, (uint64_t)1 << v);
}

/* primary := NAME | factor(NAME) | I(expr) | within(NAME, NAME) | between(NAME, NAME) |
 *            NUMBER | '(' sum ')' | '(' sum '|' group ')' */
static int parse_primary(parser *p, tlist *out, int top)
{
    if (p->status) return p->status;
    size_t pos0 = p->tok.start;
    if (p->tok.kind == TK_NUM) {
        if (p->tok.num == 1) out->icpt = ICPT_ADD;
        else if (p->tok.num == 0) out->icpt = ICPT_DROP;
        else
            return fail_at(p, STATS_FORMULA_E_SYNTAX, pos0,
                           "expected a term, found the number '%.*s' (only 0 and 1 mean an intercept)",
                           (int)p->tok.len, p->s + p->tok.start);
        next(p);
        return 0;
    }
    if (p->tok.kind == TK_NAME) {
        if (tok_is_name(p, "I") && followed_by(p, '(')) {
            next(p);
            next(p);
            stats_formula_expr *e = parse_aexpr(p);
            if (!e) return p->status;
            if (p->tok.kind != TK_RPAREN) {
                expr_free(e);
                return expected(p, "')' closing I(");
            }
            next(p);
            sbuf b = {0};
            sb_put(&b, "I(");
            deparse(&b, e);
            sb_put(&b, ")");
            if (b.oom) {
                free(b.s);
                expr_free(e);
                return fail_at(p, STATS_FORMULA_E_NOMEM, pos0, "out of memory");
            }
            size_t v = add_var(p, STATS_FORMULA_VAR_EXPR, NULL, e, b.s, pos0);
            if (v == (size_t)-1) return p->status;
            return tl_add(p, out, (uint64_t)1 << v);
        }
        if (tok_is_name(p, "factor") && followed_by(p, '(')) {
            next(p);
            next(p);
            if (p->tok.kind != TK_NAME) return expected(p, "a column name in factor()");
            char *col = tok_dup(p);
            if (!col) return p->status;
            next(p);
            if (p->tok.kind != TK_RPAREN) {
                free(col);
                return expected(p, "')' closing factor(");
            }
            next(p);
            sbuf b = {0};
            sb_put(&b, "factor(");
            sb_put(&b, col);
            sb_put(&b, ")");
            if (b.oom) {
                free(b.s);
                free(col);
                return fail_at(p, STATS_FORMULA_E_NOMEM, pos0, "out of memory");
            }
            size_t v = add_var(p, STATS_FORMULA_VAR_FACTOR, col, NULL, b.s, pos0);
            if (v == (size_t)-1) return p->status;
            return tl_add(p, out, (uint64_t)1 << v);
        }
        if ((tok_is_name(p, "within") || tok_is_name(p, "between")) && followed_by(p, '('))
            return parse_decomposed(p, out, pos0);
        if (followed_by(p, '('))
            return fail_at(p, STATS_FORMULA_E_UNSUPPORTED, pos0,
                           "function '%.*s' is not supported (use I(), factor(), within(), between())",
                           (int)p->tok.len, p->s + p->tok.start);
        char *col = tok_dup(p);
        if (!col) return p->status;
        char *label = str_dup(p, col);
        if (!label) {
            free(col);
            return p->status;
        }
        next(p);
        size_t v = add_var(p, STATS_FORMULA_VAR_COLUMN, col, NULL, label, pos0);
        if (v == (size_t)-1) return p->status;
        return tl_add(p, out, (uint64_t)1 << v);
    }
    if (p->tok.kind == TK_LPAREN) {
        next(p);
        tlist in = {0};
        /* Inside parentheses bars are not allowed (top = 0): a bar is a whole term. */
        int rc = parse_sum(p, &in, 0);
        if (rc) {
            tl_free(&in);
            return rc;
        }
        if (p->tok.kind == TK_BAR) {
            if (!top) {
                tl_free(&in);
                return fail_at(p, STATS_FORMULA_E_SYNTAX, p->tok.start,
                               "a random-effects bar must be a whole term of the formula");
            }
            if (followed_by(p, '|')) {
                tl_free(&in);
                return fail_at(p, STATS_FORMULA_E_UNSUPPORTED, p->tok.start,
                               "'||' (uncorrelated shorthand) is not supported: write "
                               "(1 | g) + (0 + x | g)");
            }
            if (in.icpt == ICPT_DROP && in.n == 0) {
                tl_free(&in);
                return fail_at(p, STATS_FORMULA_E_SYNTAX, pos0,
                               "random-effects term has no columns (0 with nothing else)");
            }
            next(p);
            stats_formula *f = p->f;
            size_t first = f->nranef;
            rc = parse_group(p);
            if (rc) {
                tl_free(&in);
                return rc;
            }
            if (p->tok.kind != TK_RPAREN) {
                tl_free(&in);
                return expected(p, "')' closing the random-effects term");
            }
            next(p);
            p->last_was_bar = 1;
            /* Store the lhs in every bar the group expanded to (a/b gives two). */
            for (size_t r = first; r < f->nranef; r++) {
                stats_formula_terms *t = &f->ranef[r].lhs;
                t->intercept = in.icpt != ICPT_DROP;
                t->nterms = in.n;
                t->terms = calloc(in.n ? in.n : 1, sizeof *t->terms);
                if (!t->terms) {
                    tl_free(&in);
                    return fail_at(p, STATS_FORMULA_E_NOMEM, pos0, "out of memory");
                }
                for (size_t i = 0; i < in.n; i++) t->terms[i].mask = in.t[i];
            }
            tl_free(&in);
            return 0;
        }
        if (p->tok.kind != TK_RPAREN) {
            tl_free(&in);
            return expected(p, "')' or '|'");
        }
        next(p);
        rc = tl_union(p, out, &in);
        tl_free(&in);
        return rc;
    }
    return expected(p, "a term (name, number, I(), factor() or '(')");
}

/* group := seg ('/' seg)*, seg := NAME (':' NAME)*.  `a/b` gives the bars b:a and a, in
 * that order, as lme4's expandSlash does. */
static int parse_group(parser *p)
{
    stats_formula *f = p->f;
    char *names[STATS_FORMULA_MAX_VARS];
    size_t segstart[STATS_FORMULA_MAX_VARS];
    size_t nn = 0, nseg = 0;
    int rc = 0;
    for (;;) {
        if (nseg >= STATS_FORMULA_MAX_VARS) {
            rc = fail_at(p, STATS_FORMULA_E_TOO_LARGE, p->tok.start, "grouping too deep");
            goto out;
        }
        segstart[nseg++] = nn;
        for (;;) {
            if (p->tok.kind != TK_NAME) {
                rc = expected(p, "a grouping factor name");
                goto out;
            }
            if (nn >= STATS_FORMULA_MAX_VARS) {
                rc = fail_at(p, STATS_FORMULA_E_TOO_LARGE, p->tok.start, "grouping too long");
                goto out;
            }
            names[nn] = tok_dup(p);
            if (!names[nn]) {
                rc = p->status;
                goto out;
            }
            nn++;
            next(p);
            if (p->tok.kind != TK_COLON) break;
            next(p);
        }
        if (p->tok.kind != TK_SLASH) break;
        next(p);
    }
    if (f->nranef + nseg > p->nranef_cap) {
        size_t cap = p->nranef_cap;
        while (cap < f->nranef + nseg) cap = cap ? 2 * cap : 4;
        stats_formula_ranef *r = realloc(f->ranef, cap * sizeof *r);
        if (!r) {
            rc = fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
            goto out;
        }
        f->ranef = r;
        p->nranef_cap = cap;
    }
    /* Bar s (innermost first) groups by seg[s] : seg[s-1] : ... : seg[0]. */
    for (size_t s = nseg; s-- > 0;) {
        size_t cnt = s + 1 < nseg ? segstart[s + 1] : nn;
        stats_formula_ranef *r = &f->ranef[f->nranef];
        memset(r, 0, sizeof *r);
        r->group = calloc(cnt, sizeof *r->group);
        if (!r->group) {
            rc = fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
            goto out;
        }
        f->nranef++;
        sbuf b = {0};
        size_t k = 0;
        for (size_t t = s + 1; t-- > 0;) {
            size_t end = t + 1 < nseg ? segstart[t + 1] : nn;
            for (size_t j = segstart[t]; j < end; j++) {
                r->group[k] = str_dup(p, names[j]);
                if (!r->group[k]) {
                    free(b.s);
                    rc = p->status;
                    goto out;
                }
                k++;
                r->ngroup = k;
                if (b.n) sb_put(&b, ":");
                sb_put(&b, names[j]);
            }
        }
        if (b.oom) {
            free(b.s);
            rc = fail_at(p, STATS_FORMULA_E_NOMEM, p->tok.start, "out of memory");
            goto out;
        }
        r->group_label = b.s;
    }
out:
    for (size_t j = 0; j < nn; j++) free(names[j]);
    return rc;
}

static int bar_operand(parser *p, size_t opos)
{
    return fail_at(p, STATS_FORMULA_E_SYNTAX, opos,
                   "a random-effects bar cannot be an operand of ':', '*' or '/'");
}

/* term1 := primary (':' primary)*; top: a bar may appear (as the whole term). */
static int parse_term1(parser *p, tlist *out, int top)
{
    tlist a = {0};
    p->last_was_bar = 0;
    int rc = parse_primary(p, &a, top);
    int bar = p->last_was_bar;
    while (!rc && p->tok.kind == TK_COLON) {
        size_t opos = p->tok.start;
        if (bar) {
            rc = bar_operand(p, opos);
            break;
        }
        next(p);
        tlist b = {0}, c = {0};
        rc = parse_primary(p, &b, 0);
        if (!rc && (a.icpt || b.icpt))
            rc = fail_at(p, STATS_FORMULA_E_UNSUPPORTED, opos, "0 or 1 inside an interaction");
        if (!rc) rc = tl_interact(p, &c, &a, &b);
        tl_free(&a);
        tl_free(&b);
        a = c;
    }
    if (!rc && p->tok.kind == TK_CARET)
        rc = fail_at(p, STATS_FORMULA_E_UNSUPPORTED, p->tok.start,
                     "'^' between terms is not supported (write the interactions out)");
    if (!rc && bar && (p->tok.kind == TK_STAR || p->tok.kind == TK_SLASH))
        rc = bar_operand(p, p->tok.start);
    if (!rc) rc = tl_union(p, out, &a);
    tl_free(&a);
    return rc;
}

/* term2 := term1 (('*' | '/') term1)*  (left associative) */
static int parse_term2(parser *p, tlist *out, int top)
{
    tlist a = {0};
    int rc = parse_term1(p, &a, top);
    while (!rc && (p->tok.kind == TK_STAR || p->tok.kind == TK_SLASH)) {
        int star = p->tok.kind == TK_STAR;
        size_t opos = p->tok.start;
        next(p);
        tlist b = {0}, c = {0};
        rc = parse_term1(p, &b, 0);
        if (!rc && (a.icpt || b.icpt))
            rc = fail_at(p, STATS_FORMULA_E_UNSUPPORTED, opos, "0 or 1 inside an interaction");
        if (!rc) rc = tl_union(p, &c, &a);
        if (star) {
            if (!rc) rc = tl_union(p, &c, &b);
            if (!rc) rc = tl_interact(p, &c, &a, &b);
        } else {
            /* a/b = a + (all variables of a):b */
            uint64_t all = 0;
            for (size_t i = 0; i < a.n; i++) all |= a.t[i];
            tlist one = {0};
            if (!rc) rc = tl_add(p, &one, all);
            if (!rc) rc = tl_interact(p, &c, &one, &b);
            tl_free(&one);
        }
        tl_free(&a);
        tl_free(&b);
        a = c;
    }
    if (!rc) rc = tl_union(p, out, &a);
    tl_free(&a);
    return rc;
}

/* sum := ['+'|'-'] term2 (('+'|'-') term2)*; top: the formula's right-hand side. */
static int parse_sum(parser *p, tlist *out, int top)
{
    int sign = 1;
    if (p->tok.kind == TK_MINUS || p->tok.kind == TK_PLUS) {
        sign = p->tok.kind == TK_PLUS ? 1 : -1;
        next(p);
    }
    for (;;) {
        tlist a = {0};
        int rc = parse_term2(p, &a, top);
        if (rc) {
            tl_free(&a);
            return rc;
        }
        if (sign > 0) {
            rc = tl_union(p, out, &a);
        } else {
            for (size_t i = 0; i < a.n; i++) {
                size_t k = 0;
                for (size_t j = 0; j < out->n; j++)
                    if (out->t[j] != a.t[i]) out->t[k++] = out->t[j];
                out->n = k;
            }
            if (a.icpt == ICPT_ADD) out->icpt = ICPT_DROP;
            else if (a.icpt == ICPT_DROP) out->icpt = ICPT_ADD;
        }
        tl_free(&a);
        if (rc) return rc;
        if (p->tok.kind == TK_PLUS) sign = 1;
        else if (p->tok.kind == TK_MINUS) sign = -1;
        else return 0;
        next(p);
    }
}

/* Sorts terms by degree, stably (R's keep.order = FALSE), and fills var[] and labels. */
static int finish_terms(parser *p, stats_formula_terms *ft, const uint64_t *masks, size_t n,
                        int intercept)
{
    ft->intercept = intercept;
    ft->nterms = 0;
    ft->terms = calloc(n ? n : 1, sizeof *ft->terms);
    if (!ft->terms) return fail_at(p, STATS_FORMULA_E_NOMEM, 0, "out of memory");
    for (unsigned deg = 1; deg <= STATS_FORMULA_MAX_VARS; deg++) {
        for (size_t i = 0; i < n; i++) {
            if ((unsigned)__builtin_popcountll(masks[i]) != deg) continue;
            stats_formula_term *t = &ft->terms[ft->nterms++];
            t->mask = masks[i];
            t->nvars = deg;
            t->var = calloc(deg, sizeof *t->var);
            if (!t->var) return fail_at(p, STATS_FORMULA_E_NOMEM, 0, "out of memory");
            sbuf b = {0};
            size_t k = 0;
            for (size_t v = 0; v < p->f->nvars; v++) {
                if (!(masks[i] >> v & 1)) continue;
                t->var[k++] = v;
                if (b.n) sb_put(&b, ":");
                sb_put(&b, p->f->vars[v].label);
            }
            if (b.oom) {
                free(b.s);
                return fail_at(p, STATS_FORMULA_E_NOMEM, 0, "out of memory");
            }
            t->label = b.s;
        }
    }
    return 0;
}

static void terms_free(stats_formula_terms *t)
{
    for (size_t i = 0; i < t->nterms; i++) {
        free(t->terms[i].var);
        free(t->terms[i].label);
    }
    free(t->terms);
}

void stats_formula_free(stats_formula *f)
{
    if (!f) return;
    free(f->text);
    free(f->response);
    for (size_t v = 0; v < f->nvars; v++) {
        free(f->vars[v].column);
        expr_free(f->vars[v].expr);
        free(f->vars[v].label);
        free(f->vars[v].group);
    }
    free(f->vars);
    terms_free(&f->fixed);
    for (size_t r = 0; r < f->nranef; r++) {
        terms_free(&f->ranef[r].lhs);
        for (size_t g = 0; g < f->ranef[r].ngroup; g++) free(f->ranef[r].group[g]);
        free(f->ranef[r].group);
        free(f->ranef[r].group_label);
    }
    free(f->ranef);
    free(f);
}

static int parse_mode(const char *text, stats_formula **out, stats_formula_error *err, int names_only);

int stats_formula_parse(const char *text, stats_formula **out, stats_formula_error *err)
{
    return parse_mode(text, out, err, 0);
}

int stats_formula_parse_names(const char *text, stats_formula **out, stats_formula_error *err)
{
    return parse_mode(text, out, err, 1);
}

static int parse_mode(const char *text, stats_formula **out, stats_formula_error *err, int names_only)
{
    if (err) {
        err->pos = 0;
        err->msg[0] = 0;
    }
    if (!out) return STATS_FORMULA_E_ARG;
    *out = NULL;
    if (!text) return STATS_FORMULA_E_ARG;
    size_t len = strlen(text);
    if (len > STATS_FORMULA_MAX_LENGTH) {
        if (err) snprintf(err->msg, sizeof err->msg, "formula longer than %d characters",
                          STATS_FORMULA_MAX_LENGTH);
        return STATS_FORMULA_E_TOO_LARGE;
    }
    parser p = {0};
    p.s = text;
    p.err = err;
    p.names_only = names_only;
    p.f = calloc(1, sizeof *p.f);
    if (!p.f) return STATS_FORMULA_E_NOMEM;
    p.f->text = str_dup(&p, text);
    tlist fixed = {0};
    if (p.status) goto done;
    next(&p);
    if (p.tok.kind != TK_NAME || followed_by(&p, '(')) {
        expected(&p, "the outcome column name");
        goto done;
    }
    p.f->response = tok_dup(&p);
    if (!p.f->response) goto done;
    next(&p);
    if (p.tok.kind != TK_TILDE) {
        expected(&p, "'~'");
        goto done;
    }
    next(&p);
    if (parse_sum(&p, &fixed, 1)) goto done;
    if (p.tok.kind != TK_END) {
        expected(&p, "'+', '-', '*', ':', '/' or end of formula");
        goto done;
    }
    if (finish_terms(&p, &p.f->fixed, fixed.t, fixed.n, fixed.icpt != ICPT_DROP)) goto done;
    for (size_t r = 0; r < p.f->nranef; r++) {
        stats_formula_terms *lhs = &p.f->ranef[r].lhs;
        size_t n = lhs->nterms;
        uint64_t masks[STATS_FORMULA_MAX_VARS * 4];
        uint64_t *m = n <= sizeof masks / sizeof masks[0] ? masks : malloc(n * sizeof *m);
        if (!m) {
            fail_at(&p, STATS_FORMULA_E_NOMEM, 0, "out of memory");
            goto done;
        }
        for (size_t i = 0; i < n; i++) m[i] = lhs->terms[i].mask;
        int icpt = lhs->intercept;
        free(lhs->terms);
        int rc = finish_terms(&p, lhs, m, n, icpt);
        if (m != masks) free(m);
        if (rc) goto done;
    }
done:
    tl_free(&fixed);
    if (p.status) {
        stats_formula_free(p.f);
        return p.status;
    }
    *out = p.f;
    return STATS_FORMULA_OK;
}
