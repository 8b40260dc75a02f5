/* pdf.c - see pdf.h. */
#define _XOPEN_SOURCE 700 /* nftw */
#include "pdf.h"

#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

/* A PDF of a long report takes Chromium a few seconds; a hung browser is stopped here. */
#define PDF_TIME_LIMIT_S 180

static int find_program(const char *name, char *out, size_t n)
{
    const char *path = getenv("PATH");
    if (!path || !*path)
        path = "/usr/local/bin:/usr/bin:/bin";
    while (*path) {
        size_t len = strcspn(path, ":");
        snprintf(out, n, "%.*s/%s", (int)len, path, name);
        if (len && access(out, X_OK) == 0)
            return 1;
        path += len + (path[len] == ':');
    }
    return 0;
}

static int rm_entry(const char *p, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    remove(p);
    return 0;
}

/* Runs Chromium with argv (output to /dev/null): 1 when pdf_path then holds a PDF, -1 when
 * it was stopped after PDF_TIME_LIMIT_S (not worth a second try), else 0.  *spawn_rc:
 * posix_spawn's result. */
static int run_chromium(const char *prog, char **argv, const char *pdf_path, int *spawn_rc)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    int src = posix_spawn(&pid, prog, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    *spawn_rc = src;
    if (src != 0)
        return 0;
    time_t start = time(NULL);
    int status = 0, stopped = 0;
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid)
            break;
        if (w < 0 && errno != EINTR)
            break;
        if (time(NULL) - start > PDF_TIME_LIMIT_S) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            stopped = 1;
            break;
        }
        struct timespec ts = {0, 100 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    struct stat sb;
    if (stat(pdf_path, &sb) == 0 && sb.st_size > 0)
        return 1;
    return stopped ? -1 : 0;
}

int pdf_from_html(const char *html_path, const char *pdf_path, char *why, size_t n)
{
    char prog[PATH_MAX];
    if (!find_program("chromium", prog, sizeof prog) && !find_program("chromium-browser", prog, sizeof prog)) {
        snprintf(why, n, "no chromium on PATH (Debian: apt-get install chromium); report.html prints to the same layout");
        return PDF_ENOTFOUND;
    }
    char abs_html[PATH_MAX], url[PATH_MAX + 16], out_opt[PATH_MAX + 32], profile[] = "/tmp/pitchlab_chromium_XXXXXX",
                                                                             prof_opt[64];
    if (!realpath(html_path, abs_html)) {
        snprintf(why, n, "%s: %s", html_path, strerror(errno));
        return PDF_EFAILED;
    }
    if (!mkdtemp(profile)) {
        snprintf(why, n, "no scratch folder for chromium: %s", strerror(errno));
        return PDF_EFAILED;
    }
    snprintf(url, sizeof url, "file://%s", abs_html);
    snprintf(out_opt, sizeof out_opt, "--print-to-pdf=%s", pdf_path);
    snprintf(prof_opt, sizeof prof_opt, "--user-data-dir=%s", profile);
    /* One process first: the browser, renderer and GPU processes of a default start cost
     * about 2 s of CPU more for the same PDF (the same text and fonts, each font embedded
     * once); Chromium calls --single-process unsupported, so a run that writes no PDF is
     * repeated the default way. */
    int ok = 0, src = -1;
    for (int attempt = 0; attempt < 2 && ok == 0; attempt++) {
        char *argv[24];
        int k = 0;
        char *common[] = {"--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                          "--no-pdf-header-footer", "--disable-extensions", "--disable-background-networking",
                          "--disable-component-update", "--disable-sync", "--no-default-browser-check"};
        argv[k++] = prog;
        for (size_t c = 0; c < sizeof common / sizeof common[0]; c++)
            argv[k++] = common[c];
        if (attempt == 0) {
            argv[k++] = "--single-process";
            argv[k++] = "--no-zygote";
        }
        argv[k++] = prof_opt;
        argv[k++] = out_opt;
        argv[k++] = url;
        argv[k] = NULL;
        remove(pdf_path);
        ok = run_chromium(prog, argv, pdf_path, &src);
    }
    ok = ok == 1;
    nftw(profile, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    if (!ok) {
        snprintf(why, n, "%s ran but wrote no PDF%s", prog, src ? " (it could not be started)" : "");
        return PDF_EFAILED;
    }
    return PDF_OK;
}
