/* test_report_html.c - report.html as a reader's browser shows it: a small synthetic cohort
 * (three pitchers, FF, CB and SL) goes through import, compute, the study plan and the
 * report, and headless Chromium (Debian package chromium; installed with apt-get when missing
 * and the test runs as root, as the Makefile installs packages) renders the page with a
 * checking script added to a copy of it.  The script reports: text outside tables, figures,
 * headings, paragraphs and lists (as the SVG DOCTYPE once was); text before a figure's image
 * or directly before a figure; a figure without a caption "Figure N." in order, or whose
 * image does not load; Tables 4 and 5 without every pair of the pitch types in their column
 * order.  Also the PDF is a PDF, the same file (but for its dates and structure-tree ids) as
 * Chromium's one-shot --print-to-pdf of the page (pdf_from_html), the figures' PNG and PDF
 * files are written, and the database is unchanged by the report.  Without Chromium the test
 * skips with a message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compute/compute_dyn.h"
#include "compute/compute_kin.h"
#include "base/db.h"
#include "fit/fit_plan.h"
#include "ingest/ingest.h"
#include "pdf.h"
#include "report.h"
#include "synth/synth.h"
#include "testutil.h"

static char dir[256];

static const char check_js[] =
    "<script>window.addEventListener('load',function(){var out=[];"
    "var ok={TABLE:1,FIGURE:1,H1:1,H2:1,H3:1,P:1,LI:1,NAV:1,TITLE:1,STYLE:1,SCRIPT:1};"
    "var w=document.createTreeWalker(document.body,NodeFilter.SHOW_TEXT),n;"
    "while((n=w.nextNode())){if(!n.nodeValue.trim())continue;var e=n.parentElement,in_ok=false;"
    "while(e&&e!==document.body){if(ok[e.tagName]){in_ok=true;break;}e=e.parentElement;}"
    "if(!in_ok)out.push('STRAY '+n.nodeValue.trim().slice(0,60));}"
    "var figs=document.querySelectorAll('figure');"
    "figs.forEach(function(f,i){var cap=f.querySelector('figcaption');"
    "if(!cap)out.push('NOCAPTION '+i);else if(cap.textContent.indexOf('Figure '+(i+1)+'. ')!==0)"
    "out.push('BADCAPTION '+cap.textContent.slice(0,40));"
    "for(var c=f.firstChild;c;c=c.nextSibling){if(c.nodeType===1&&(c.tagName==='IMG'||c.tagName==='svg'))break;"
    "if(c.nodeType===3&&c.nodeValue.trim())out.push('TEXTINFIG '+i);"
    "if(c.nodeType===1&&c.textContent.trim())out.push('ELEMINFIG '+i);}"
    "var p=f.previousSibling;while(p&&p.nodeType===3&&!p.nodeValue.trim())p=p.previousSibling;"
    "if(p&&p.nodeType===3)out.push('TEXTBEFORE '+i);"
    "var img=f.querySelector('img');if(!img||!img.naturalWidth)out.push('NOIMAGE '+i);});"
    "['table-4','table-5'].forEach(function(id){var s=document.getElementById(id);"
    "if(!s){out.push('NOTABLE '+id);return;}var t=s.querySelector('table');if(!t){out.push('EMPTY '+id);return;}"
    "var g=[].map.call(t.querySelectorAll('thead tr:first-child th[colspan=\"2\"]'),function(h){return h.textContent.trim();});"
    "var cells=[].map.call(t.querySelectorAll('tbody td'),function(d){return d.textContent.trim();});"
    "for(var a=0;a<g.length;a++)for(var b=a+1;b<g.length;b++){var want=g[a]+' - '+g[b];"
    "if(cells.indexOf(want)<0)out.push('NOPAIR '+id+' '+want);"
    "if(cells.indexOf(g[b]+' - '+g[a])>=0)out.push('REVERSED '+id+' '+want);}"
    "out.push('TYPES '+id+' '+g.join(','));});"
    "out.push('FIGURES '+figs.length);var pre=document.createElement('pre');pre.id='pitchlab-check';"
    "pre.textContent='BEGIN\\n'+out.join('\\n')+'\\nEND';document.body.appendChild(pre);});</script>";

static int have_chromium(void)
{
    if (system("command -v chromium >/dev/null 2>&1") == 0)
        return 1;
    if (geteuid() != 0)
        return 0;
    fprintf(stderr, "test_report_html: installing chromium (apt-get install chromium)\n");
    return system("DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null 2>&1") == 0 &&
           system("command -v chromium >/dev/null 2>&1") == 0;
}

static void test_rendered(void **state)
{
    (void)state;
    if (!have_chromium()) {
        fprintf(stderr, "SKIP test_report_html: no chromium (Debian: apt-get install chromium)\n");
        skip();
    }
    assert_int_equal(tu_mkdtemp(dir, sizeof dir, "test_report_html"), 0);
    synth_options o;
    synth_options_default(&o);
    o.n_pitchers = 3;
    o.type_mask = (1u << SYNTH_FF) | (1u << SYNTH_CB) | (1u << SYNTH_SL);
    o.pitches = 2;
    o.seed = 3;
    o.threads = 2;
    synth_cohort *c;
    synth_error se;
    assert_int_equal(synth_cohort_alloc(&o, &c, &se), SYNTH_OK);
    char cohort[400], path[700], dbpath[400], out[400];
    snprintf(cohort, sizeof cohort, "%s/cohort", dir);
    synth_summary sum;
    assert_int_equal(synth_cohort_write(c, cohort, &sum, &se), SYNTH_OK);
    synth_cohort_free(c);

    sqlite3 *db;
    pl_err err;
    snprintf(dbpath, sizeof dbpath, "%s/pitchlab.db", dir);
    assert_int_equal(db_open(dbpath, DB_OPEN_CREATE, &db, &err), PL_OK);
    size_t rows;
    snprintf(path, sizeof path, "%s/subjects.csv", cohort);
    assert_int_equal(ingest_subjects_csv(db, path, &rows, &err), PL_OK);
    snprintf(path, sizeof path, "%s/trials.csv", cohort);
    assert_int_equal(ingest_trials_csv(db, path, &rows, &err), PL_OK);
    FILE *devnull = fopen("/dev/null", "w");
    ingest_options io = {.msg = devnull, .jobs = 2};
    ingest_stats ist;
    snprintf(path, sizeof path, "%s/c3d", cohort);
    char *paths[] = {path};
    assert_int_equal(ingest_c3d(db, paths, 1, &io, &ist, &err), PL_OK);
    compute_kin_options ko = {.jobs = 2, .msg = devnull};
    compute_kin_stats ks;
    assert_int_equal(compute_kin(db, &ko, &ks, &err), PL_OK);
    compute_dyn_options dopt = {.models = COMPUTE_DYN_LAGRANGE | COMPUTE_DYN_NEWTON, .jobs = 2, .msg = devnull};
    compute_dyn_stats ds;
    assert_int_equal(compute_dyn_run(db, &dopt, &ds, &err), PL_OK);
    fit_plan_step *steps = calloc(FIT_PLAN_MAX_STEPS, sizeof *steps);
    size_t n;
    assert_int_equal(fit_plan_builtin(steps, FIT_PLAN_MAX_STEPS, &n, &err), PL_OK);
    assert_int_equal(fit_plan_prepare(db, NULL, NULL, &err), PL_OK);
    fit_plan_stats fst;
    int prc = fit_plan_run(db, steps, n, NULL, devnull, &fst, &err);
    assert_true(prc == PL_OK || prc == PL_EPARTIAL);
    assert_true(fst.run >= 8);
    free(steps);
    db_close(db);

    size_t len0 = 0, len1 = 0;
    char *before = tu_read_file(dbpath, &len0);
    assert_int_equal(db_open(dbpath, 0, &db, &err), PL_OK);
    snprintf(out, sizeof out, "%s/report", dir);
    report_options ro = {.out_dir = out, .msg = devnull};
    report_stats rs;
    assert_int_equal(report_write(db, &ro, &rs, &err), PL_OK);
    db_close(db);
    char *after = tu_read_file(dbpath, &len1);
    assert_int_equal(len0, len1);
    assert_memory_equal(before, after, len0);
    free(before);
    free(after);
    assert_true(rs.figures >= 4);
    assert_int_equal(rs.pdf, 1);
    snprintf(path, sizeof path, "%s/report.pdf", out);
    char *pdf = tu_read_file(path, &len0);
    assert_non_null(pdf);
    assert_memory_equal(pdf, "%PDF", 4);
    /* The printer started with the report (its DevTools pipe) writes the file Chromium's own
     * --print-to-pdf writes from the same page, but for the dates and the numbers of the
     * structure tree's element ids ("(node00000068)": the page's nodes are counted from the
     * first page the browser showed), which no reader sees. */
    char html_path[500], pdf2[500], why[512];
    snprintf(html_path, sizeof html_path, "%s/report.html", out);
    snprintf(pdf2, sizeof pdf2, "%s/oneshot.pdf", dir);
    assert_int_equal(pdf_from_html(html_path, pdf2, why, sizeof why), PDF_OK);
    char *one = tu_read_file(pdf2, &len1);
    assert_non_null(one);
    assert_int_equal(len0, len1);
    size_t differ = 0;
    for (size_t i = 0; i < len0; i++)
        if (pdf[i] != one[i]) {
            assert_true(pdf[i] >= '0' && pdf[i] <= '9' && one[i] >= '0' && one[i] <= '9');
            size_t b = i;
            while (b > 0 && pdf[b - 1] >= '0' && pdf[b - 1] <= '9')
                b--;
            int node = b >= 5 && !memcmp(pdf + b - 5, "(node", 5) && !memcmp(one + b - 5, "(node", 5);
            int date = b >= 3 && !memcmp(pdf + b - 3, "(D:", 3) && !memcmp(one + b - 3, "(D:", 3);
            assert_true(node || date);
            differ++;
        }
    assert_true(differ < len0 / 20);
    free(one);
    free(pdf);
    /* The figures' PNG and PDF files, drawn while Chromium printed, are there when the report
     * returns. */
    static const char *const fig_names[] = {"fig_angles", "fig_net"};
    for (size_t k = 0; k < sizeof fig_names / sizeof fig_names[0]; k++)
        for (int f = 0; f < 2; f++) {
            snprintf(path, sizeof path, "%s/figures/%s.%s", out, fig_names[k], f ? "pdf" : "png");
            char *data = tu_read_file(path, &len1);
            assert_non_null(data);
            assert_true(len1 > 1000);
            assert_memory_equal(data, f ? "%PDF" : "\x89PNG", 4);
            free(data);
        }

    /* A copy of the page with the checking script at its end. */
    snprintf(path, sizeof path, "%s/report.html", out);
    char *html = tu_read_file(path, &len0);
    assert_non_null(html);
    char *end = strstr(html, "</body>");
    assert_non_null(end);
    snprintf(path, sizeof path, "%s/check.html", out);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fwrite(html, 1, (size_t)(end - html), f);
    fputs(check_js, f);
    fputs(end, f);
    fclose(f);
    free(html);
    char cmd[2000], dom[700];
    snprintf(dom, sizeof dom, "%s/dom.html", dir);
    snprintf(cmd, sizeof cmd,
             "chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir=%s/profile "
             "--virtual-time-budget=10000 --dump-dom 'file://%s' > '%s' 2>/dev/null",
             dir, path, dom);
    assert_int_equal(system(cmd), 0);
    char *d = tu_read_file(dom, NULL);
    assert_non_null(d);
    char *res = strstr(d, "<pre id=\"pitchlab-check\">BEGIN");
    assert_non_null(res);
    char *stop = strstr(res, "END");
    assert_non_null(stop);
    *stop = '\0';
    fprintf(stderr, "%s\n", res);
    static const char *const bad[] = {"STRAY", "NOCAPTION", "BADCAPTION", "TEXTINFIG", "ELEMINFIG", "TEXTBEFORE",
                                      "NOIMAGE", "NOTABLE", "EMPTY", "NOPAIR", "REVERSED"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_null(strstr(res, bad[i]));
    /* The column order of report_pitch_type, and every pair (3 types: 3 pairs) was looked for. */
    assert_non_null(strstr(res, "TYPES table-4 FF,SL,CB"));
    assert_non_null(strstr(res, "TYPES table-5 FF,SL,CB"));
    int nfig = 0;
    char *fl = strstr(res, "FIGURES ");
    assert_non_null(fl);
    assert_int_equal(sscanf(fl, "FIGURES %d", &nfig), 1);
    assert_int_equal(nfig, rs.figures);
    free(d);
    fclose(devnull);
    tu_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_rendered)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
