/* test_formula.c - the formula parser: R's term algebra and order, lme4's bar expansion,
 * R's deparse of I() and of numbers, and every error with its position.
 *
 * Expected labels are R's own (terms() / model.matrix / deparse output for the same
 * formulas, as R 4.2 prints them). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "stats/formula.h"

/* "label1,label2,..." of the fixed terms, or of bar r's lhs terms. */
static void terms_str(const stats_formula_terms *t, char *buf, size_t len)
{
    buf[0] = 0;
    for (size_t i = 0; i < t->nterms; i++) {
        if (i) strncat(buf, ",", len - strlen(buf) - 1);
        strncat(buf, t->terms[i].label, len - strlen(buf) - 1);
    }
}

static stats_formula *parse_ok(const char *text)
{
    stats_formula *f = NULL;
    stats_formula_error e;
    int rc = stats_formula_parse(text, &f, &e);
    if (rc) fprintf(stderr, "'%s': %s at %zu: %s\n", text, stats_formula_strerror(rc), e.pos, e.msg);
    assert_int_equal(rc, STATS_FORMULA_OK);
    assert_non_null(f);
    return f;
}

static void test_fixed_terms(void **state)
{
    (void)state;
    struct { const char *f; const char *terms; int icpt; } cases[] = {
        {"y ~ x", "x", 1},
        {"y ~ a * b + c", "a,b,c,a:b", 1},
        {"y ~ a*b*c", "a,b,c,a:b,a:c,b:c,a:b:c", 1},
        {"y ~ a:b + a", "a,a:b", 1},
        {"y ~ b:a + a", "a,b:a", 1},       /* variables keep their order of appearance */
        {"y ~ a/b", "a,a:b", 1},
        {"y ~ (a + b)/c", "a,b,a:b:c", 1},
        {"y ~ a*b - a:b", "a,b", 1},
        {"y ~ x - 1", "x", 0},
        {"y ~ 0 + x", "x", 0},
        {"y ~ -1 + x", "x", 0},
        {"y ~ x + 1", "x", 1},
        {"y ~ 1", "", 1},
        {"y ~ x + x + x:x", "x", 1},       /* duplicates collapse, a:a = a */
        {"y ~ recipe * temp", "recipe,temp,recipe:temp", 1},
        {"y ~ factor(Days) + I(Days/10)", "factor(Days),I(Days/10)", 1},
        {"y ~ (a + b) * c", "a,b,c,a:c,b:c", 1},
    };
    char buf[256];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        stats_formula *f = parse_ok(cases[i].f);
        terms_str(&f->fixed, buf, sizeof buf);
        if (strcmp(buf, cases[i].terms) != 0) fprintf(stderr, "'%s' -> '%s'\n", cases[i].f, buf);
        assert_string_equal(buf, cases[i].terms);
        assert_int_equal(f->fixed.intercept, cases[i].icpt);
        assert_string_equal(f->response, "y");
        assert_int_equal(f->nranef, 0);
        stats_formula_free(f);
    }
}

static void test_deparse(void **state)
{
    (void)state;
    struct { const char *in, *label; } cases[] = {
        {"I(trunk_lean / 10)", "I(trunk_lean/10)"},
        {"I(x*2)", "I(x * 2)"},
        {"I(x+1)", "I(x + 1)"},
        {"I(x -  20)", "I(x - 20)"},
        {"I((x - 20) / 10)", "I((x - 20)/10)"},
        {"I(x ^ 2)", "I(x^2)"},
        {"I(-x^2)", "I(-x^2)"},
        {"I(2^-1 * x)", "I(2^-1 * x)"},
        {"I(x * 100000)", "I(x * 1e+05)"},
        {"I(x * 0.0001)", "I(x * 1e-04)"},
        {"I(x / 10.0)", "I(x/10)"},
        {"I(x * 1.50)", "I(x * 1.5)"},
        {"I(x*1e3)", "I(x * 1000)"},
        {"I(x/123456.7)", "I(x/123456.7)"},
        {"factor(type)", "factor(type)"},
    };
    char text[128];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "y ~ %s", cases[i].in);
        stats_formula *f = parse_ok(text);
        assert_int_equal(f->fixed.nterms, 1);
        assert_string_equal(f->fixed.terms[0].label, cases[i].label);
        stats_formula_free(f);
    }
    /* The tree: precedence of ^ over unary minus over * over +. */
    stats_formula *f = parse_ok("y ~ I(-a^2 * 3 + b)");
    const stats_formula_expr *e = f->vars[0].expr;
    assert_int_equal(f->vars[0].kind, STATS_FORMULA_VAR_EXPR);
    assert_int_equal(e->kind, STATS_FORMULA_EX_ADD);
    assert_int_equal(e->a->kind, STATS_FORMULA_EX_MUL);
    assert_int_equal(e->a->a->kind, STATS_FORMULA_EX_NEG);
    assert_int_equal(e->a->a->a->kind, STATS_FORMULA_EX_POW);
    assert_string_equal(e->a->a->a->a->column, "a");
    assert_true(e->a->b->number == 3.0);
    assert_string_equal(e->b->column, "b");
    stats_formula_free(f);
}

static void test_number_format(void **state)
{
    (void)state;
    struct { double x; const char *s; } cases[] = {
        {10, "10"}, {0.5, "0.5"}, {1e5, "1e+05"}, {1e-4, "1e-04"}, {1000, "1000"},
        {123456, "123456"}, {0.001, "0.001"}, {2.5e10, "2.5e+10"}, {-3.25, "-3.25"},
        {0, "0"}, {0.1 + 0.2, "0.3"}, {1.0 / 3.0, "0.333333333333333"}, {1e100, "1e+100"},
        {175, "175"}, {308, "308"}, {123456789012.0, "123456789012"},
    };
    char buf[40];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        stats_formula_format_number(cases[i].x, buf, sizeof buf);
        if (strcmp(buf, cases[i].s) != 0) fprintf(stderr, "%.17g -> %s\n", cases[i].x, buf);
        assert_string_equal(buf, cases[i].s);
    }
}

static void test_bars(void **state)
{
    (void)state;
    char buf[128];
    stats_formula *f = parse_ok("Reaction ~ Days + (Days | Subject)");
    assert_int_equal(f->nranef, 1);
    assert_string_equal(f->ranef[0].group_label, "Subject");
    assert_int_equal(f->ranef[0].lhs.intercept, 1);
    terms_str(&f->ranef[0].lhs, buf, sizeof buf);
    assert_string_equal(buf, "Days");
    stats_formula_free(f);

    f = parse_ok("Reaction ~ Days + (1 | Subject) + (0 + Days | Subject)");
    assert_int_equal(f->nranef, 2);
    assert_int_equal(f->ranef[0].lhs.intercept, 1);
    assert_int_equal(f->ranef[0].lhs.nterms, 0);
    assert_int_equal(f->ranef[1].lhs.intercept, 0);
    terms_str(&f->ranef[1].lhs, buf, sizeof buf);
    assert_string_equal(buf, "Days");
    stats_formula_free(f);

    /* lme4's expandSlash: (1 | a/b) = (1 | b:a) + (1 | a) */
    f = parse_ok("strength ~ 1 + (1 | batch/cask)");
    assert_int_equal(f->nranef, 2);
    assert_string_equal(f->ranef[0].group_label, "cask:batch");
    assert_int_equal(f->ranef[0].ngroup, 2);
    assert_string_equal(f->ranef[0].group[0], "cask");
    assert_string_equal(f->ranef[0].group[1], "batch");
    assert_string_equal(f->ranef[1].group_label, "batch");
    assert_int_equal(f->ranef[1].ngroup, 1);
    stats_formula_free(f);

    f = parse_ok("y ~ x + (1 + x | a/b/c) + (1 | s:t)");
    assert_int_equal(f->nranef, 4);
    assert_string_equal(f->ranef[0].group_label, "c:b:a");
    assert_string_equal(f->ranef[1].group_label, "b:a");
    assert_string_equal(f->ranef[2].group_label, "a");
    assert_string_equal(f->ranef[3].group_label, "s:t");
    for (size_t r = 0; r < 3; r++) {
        terms_str(&f->ranef[r].lhs, buf, sizeof buf);
        assert_string_equal(buf, "x");
        assert_int_equal(f->ranef[r].lhs.intercept, 1);
    }
    stats_formula_free(f);

    f = parse_ok("y ~ (1 | g) + x:z + (0 + factor(t) | g)");
    terms_str(&f->fixed, buf, sizeof buf);
    assert_string_equal(buf, "x:z");
    terms_str(&f->ranef[1].lhs, buf, sizeof buf);
    assert_string_equal(buf, "factor(t)");
    stats_formula_free(f);

    f = parse_ok("  y~x+(1|g)  ");
    assert_int_equal(f->nranef, 1);
    assert_string_equal(f->text, "  y~x+(1|g)  ");
    stats_formula_free(f);
}

static void test_errors(void **state)
{
    (void)state;
    struct { const char *f; int rc; size_t pos; const char *msg; } cases[] = {
        {"", STATS_FORMULA_E_SYNTAX, 1, "expected the outcome column name"},
        {"~ x", STATS_FORMULA_E_SYNTAX, 1, "expected the outcome"},
        {"y x", STATS_FORMULA_E_SYNTAX, 3, "expected '~', found 'x'"},
        {"y ~", STATS_FORMULA_E_SYNTAX, 4, "found end of formula"},
        {"y ~ x +", STATS_FORMULA_E_SYNTAX, 8, "expected a term"},
        {"y ~ x + + z", STATS_FORMULA_E_SYNTAX, 9, "found '+'"},
        {"y ~ x z", STATS_FORMULA_E_SYNTAX, 7, "found 'z'"},
        {"y ~ (x + z", STATS_FORMULA_E_SYNTAX, 11, "expected ')' or '|'"},
        {"y ~ x + (1 | g", STATS_FORMULA_E_SYNTAX, 15, "expected ')' closing the random-effects term"},
        {"y ~ x + (1 | )", STATS_FORMULA_E_SYNTAX, 14, "expected a grouping factor name"},
        {"y ~ x + (1 | g) : z", STATS_FORMULA_E_SYNTAX, 17, "cannot be an operand"},
        {"y ~ z:(1 | g)", STATS_FORMULA_E_SYNTAX, 10, "whole term"},
        {"y ~ (x + (1 | g))", STATS_FORMULA_E_SYNTAX, 13, "whole term"},
        {"y ~ x + (1 | g) * z", STATS_FORMULA_E_SYNTAX, 17, "cannot be an operand"},
        {"y ~ x + 2", STATS_FORMULA_E_SYNTAX, 9, "only 0 and 1"},
        {"y ~ x # z", STATS_FORMULA_E_SYNTAX, 7, "found '#'"},
        {"y ~ I(x / )", STATS_FORMULA_E_SYNTAX, 11, "in I()"},
        {"y ~ I(x", STATS_FORMULA_E_SYNTAX, 8, "')' closing I("},
        {"y ~ I((x + 1)", STATS_FORMULA_E_SYNTAX, 14, "')' closing I("},
        {"y ~ I((x + 1)", STATS_FORMULA_E_SYNTAX, 14, "found end of formula"},
        {"y ~ factor(1)", STATS_FORMULA_E_SYNTAX, 12, "a column name in factor()"},
        {"y ~ factor(x", STATS_FORMULA_E_SYNTAX, 13, "')' closing factor("},
        {"y ~ x + (0 | g)", STATS_FORMULA_E_SYNTAX, 9, "has no columns"},
        {"y ~ log(x)", STATS_FORMULA_E_UNSUPPORTED, 5, "function 'log'"},
        {"y ~ I(log(x))", STATS_FORMULA_E_UNSUPPORTED, 7, "function 'log'"},
        {"y ~ I(+x)", STATS_FORMULA_E_UNSUPPORTED, 7, "unary '+'"},
        {"y ~ (a + b)^2", STATS_FORMULA_E_UNSUPPORTED, 12, "'^'"},
        {"y ~ a:1", STATS_FORMULA_E_UNSUPPORTED, 6, "0 or 1 inside an interaction"},
        {"y ~ 1*a", STATS_FORMULA_E_UNSUPPORTED, 6, "0 or 1 inside an interaction"},
        {"y ~ x + (x || g)", STATS_FORMULA_E_UNSUPPORTED, 12, "'||'"},
        {"log(y) ~ x", STATS_FORMULA_E_SYNTAX, 1, "outcome column name"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        stats_formula *f = (stats_formula *)&cases;
        stats_formula_error e;
        int rc = stats_formula_parse(cases[i].f, &f, &e);
        if (rc != cases[i].rc || e.pos != cases[i].pos || !strstr(e.msg, cases[i].msg))
            fprintf(stderr, "'%s': rc %d pos %zu msg '%s'\n", cases[i].f, rc, e.pos, e.msg);
        assert_int_equal(rc, cases[i].rc);
        assert_null(f);
        assert_int_equal(e.pos, cases[i].pos);
        assert_non_null(strstr(e.msg, cases[i].msg));
    }
    /* NULL err is allowed; NULL text / out are argument errors. */
    stats_formula *f;
    assert_int_equal(stats_formula_parse("y ~", &f, NULL), STATS_FORMULA_E_SYNTAX);
    assert_int_equal(stats_formula_parse(NULL, &f, NULL), STATS_FORMULA_E_ARG);
    assert_null(f);
    assert_int_equal(stats_formula_parse("y ~ x", NULL, NULL), STATS_FORMULA_E_ARG);
    stats_formula_free(NULL);
}

static void test_limits(void **state)
{
    (void)state;
    /* 65 distinct variables: one too many. */
    char text[2048] = "y ~ v0";
    for (int v = 1; v <= STATS_FORMULA_MAX_VARS; v++) {
        char t[16];
        snprintf(t, sizeof t, " + v%d", v);
        strcat(text, t);
    }
    stats_formula *f;
    stats_formula_error e;
    assert_int_equal(stats_formula_parse(text, &f, &e), STATS_FORMULA_E_TOO_LARGE);
    assert_non_null(strstr(e.msg, "more than 64 variables"));
    /* exactly 64 is fine */
    *strrchr(text, '+') = 0;
    f = parse_ok(text);
    assert_int_equal(f->nvars, STATS_FORMULA_MAX_VARS);
    stats_formula_free(f);
    char *longtext = malloc(STATS_FORMULA_MAX_LENGTH + 2);
    memset(longtext, ' ', STATS_FORMULA_MAX_LENGTH + 1);
    longtext[0] = 'y';
    longtext[STATS_FORMULA_MAX_LENGTH + 1] = 0;
    assert_int_equal(stats_formula_parse(longtext, &f, &e), STATS_FORMULA_E_TOO_LARGE);
    free(longtext);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* "y ~ v0 * v1 * ... * v(k-1) + (1 | g)" */
static void crossed(char *text, size_t len, int k)
{
    snprintf(text, len, "y ~ v0");
    for (int v = 1; v < k; v++) snprintf(text + strlen(text), len - strlen(text), " * v%d", v);
    snprintf(text + strlen(text), len - strlen(text), " + (1 | g)");
}

/* Crossing k names gives 2^k - 1 terms: ten names (1023) fit STATS_FORMULA_MAX_TERMS, eleven do
 * not, and 18, 20 or 64 crossed names are refused at once (they used to take minutes). */
static void test_term_limit(void **state)
{
    (void)state;
    char text[1024];
    stats_formula *f;
    stats_formula_error e;
    crossed(text, sizeof text, 10);
    f = parse_ok(text);
    assert_int_equal(f->fixed.nterms, 1023);
    assert_string_equal(f->fixed.terms[1022].label, "v0:v1:v2:v3:v4:v5:v6:v7:v8:v9");
    stats_formula_free(f);
    const int ks[] = {11, 18, 20, 40, 64};
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        crossed(text, sizeof text, ks[i]);
        double t0 = now_s();
        f = (stats_formula *)&e;
        assert_int_equal(stats_formula_parse(text, &f, &e), STATS_FORMULA_E_TOO_LARGE);
        double dt = now_s() - t0;
        assert_null(f);
        assert_non_null(strstr(e.msg, "more than 1024 terms"));
        assert_true(dt < 0.5);
        /* the names-only parse lists every name, in linear time */
        t0 = now_s();
        assert_int_equal(stats_formula_parse_names(text, &f, &e), STATS_FORMULA_OK);
        assert_true(now_s() - t0 < 0.5);
        assert_int_equal(f->nvars, (size_t)ks[i]);
        assert_int_equal(f->fixed.nterms, (size_t)ks[i]);
        char last[16];
        snprintf(last, sizeof last, "v%d", ks[i] - 1);
        assert_string_equal(f->vars[ks[i] - 1].column, last);
        assert_string_equal(f->response, "y");
        assert_int_equal(f->nranef, 1);
        assert_string_equal(f->ranef[0].group[0], "g");
        stats_formula_free(f);
    }
    /* a/b and (a + b):(c + d) forms stay exact under the sort-based expansion */
    f = parse_ok("y ~ (a + b):(c + d) + a:c");
    char buf[256];
    terms_str(&f->fixed, buf, sizeof buf);
    assert_string_equal(buf, "a:c,a:d,b:c,b:d");
    stats_formula_free(f);
    f = parse_ok("y ~ a*b*c - a:b:c");
    terms_str(&f->fixed, buf, sizeof buf);
    assert_string_equal(buf, "a,b,c,a:b,a:c,b:c");
    stats_formula_free(f);
    /* the left side of a bar has the same limit */
    snprintf(text, sizeof text, "y ~ 1 + (a*b*c*d*e*f*g*h*i*j*k | s)");
    assert_int_equal(stats_formula_parse(text, &f, &e), STATS_FORMULA_E_TOO_LARGE);
}

/* within(x, g) / between(x, g): one variable each, labelled as the fixef rows are named. */
static void test_decomposed(void **state)
{
    (void)state;
    stats_formula *f = parse_ok("y ~ within(x,g) + between( x , g ) + within(x, g):t + (1 | g)");
    char buf[256];
    terms_str(&f->fixed, buf, sizeof buf);
    assert_string_equal(buf, "within(x, g),between(x, g),within(x, g):t");
    assert_int_equal(f->nvars, 3);
    assert_int_equal(f->vars[0].kind, STATS_FORMULA_VAR_WITHIN);
    assert_int_equal(f->vars[1].kind, STATS_FORMULA_VAR_BETWEEN);
    assert_string_equal(f->vars[0].column, "x");
    assert_string_equal(f->vars[0].group, "g");
    assert_string_equal(f->vars[1].group, "g");
    assert_null(f->vars[2].group);
    stats_formula_free(f);
    stats_formula_error e;
    const char *bad[] = {"y ~ within(x)", "y ~ within(x, )", "y ~ between(x, g, h)", "y ~ within(I(x), g)",
                         "y ~ within(x g)"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(stats_formula_parse(bad[i], &f, &e), STATS_FORMULA_E_SYNTAX);
        assert_null(f);
        assert_true(e.pos > 0);
    }
}

static void test_strerror(void **state)
{
    (void)state;
    for (int s = 0; s < STATS_FORMULA_STATUS_COUNT; s++)
        assert_null(strstr(stats_formula_strerror(s), "unknown"));
    assert_non_null(strstr(stats_formula_strerror(STATS_FORMULA_STATUS_COUNT), "unknown"));
    assert_non_null(strstr(stats_formula_strerror(-3), "unknown"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_terms), cmocka_unit_test(test_deparse),
        cmocka_unit_test(test_number_format), cmocka_unit_test(test_bars),
        cmocka_unit_test(test_errors),      cmocka_unit_test(test_limits),
        cmocka_unit_test(test_strerror),    cmocka_unit_test(test_term_limit),
        cmocka_unit_test(test_decomposed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
