/* pdf.c - see pdf.h. */
#define _XOPEN_SOURCE 700 /* nftw */
#include "pdf.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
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

/* ---- a printer started early: Chromium's DevTools protocol over a pipe ---------------------- */

/* The flags of the one-shot run but --no-pdf-header-footer (a headless command switch: with
 * it Chromium runs its own command page and exits) and --print-to-pdf; one process. */
static const char *const printer_flags[] = {"--headless",
                                            "--no-sandbox",
                                            "--disable-gpu",
                                            "--disable-dev-shm-usage",
                                            "--no-first-run",
                                            "--disable-extensions",
                                            "--disable-background-networking",
                                            "--disable-component-update",
                                            "--disable-sync",
                                            "--no-default-browser-check",
                                            "--single-process",
                                            "--no-zygote",
                                            "--remote-debugging-pipe"};

#define PDF_MAX_LOADS 8

struct pdf_printer {
    pid_t pid;
    int fd;                          /* our end of the socket pair that is the child's fds 3 and 4 */
    char profile[32];                /* scratch profile folder, also holding the first page */
    char *buf;                       /* bytes read and not yet returned as a message */
    size_t len, cap, scanned;        /* scanned: buf[0, scanned) holds no NUL */
    int next_id;
    char target[64];                 /* the first page target announced (Target.targetCreated) */
    char loads[PDF_MAX_LOADS][64];   /* loader ids of the latest 'load' lifecycle events */
    size_t nloads;
};

static void remove_tree(const char *path)
{
    if (path[0])
        nftw(path, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}

pdf_printer *pdf_printer_start(void)
{
    char prog[PATH_MAX];
    if (!find_program("chromium", prog, sizeof prog) && !find_program("chromium-browser", prog, sizeof prog))
        return NULL;
    pdf_printer *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->fd = -1;
    p->next_id = 1;
    snprintf(p->profile, sizeof p->profile, "/tmp/pitchlab_chromium_XXXXXX");
    if (!mkdtemp(p->profile)) {
        p->profile[0] = '\0';
        pdf_printer_free(p);
        return NULL;
    }
    /* The first page is a file, so that the report (a file too) loads in the same renderer:
     * from about:blank Chromium would move it to another and end the DevTools session. */
    char first[sizeof p->profile + 16], url[sizeof first + 16], prof_opt[sizeof p->profile + 32];
    snprintf(first, sizeof first, "%s/blank.html", p->profile);
    FILE *f = fopen(first, "w");
    if (!f || fclose(f) != 0) {
        pdf_printer_free(p);
        return NULL;
    }
    snprintf(url, sizeof url, "file://%s", first);
    snprintf(prof_opt, sizeof prof_opt, "--user-data-dir=%s", p->profile);
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
        pdf_printer_free(p);
        return NULL;
    }
    /* The child's end above 4, so that putting it at 3 and 4 never meets itself. */
    int child = fcntl(sv[1], F_DUPFD_CLOEXEC, 10);
    close(sv[1]);
    p->fd = sv[0];
    if (child < 0) {
        pdf_printer_free(p);
        return NULL;
    }
    char *argv[sizeof printer_flags / sizeof printer_flags[0] + 4];
    size_t k = 0;
    argv[k++] = prog;
    for (size_t c = 0; c < sizeof printer_flags / sizeof printer_flags[0]; c++)
        argv[k++] = (char *)printer_flags[c];
    argv[k++] = prof_opt;
    argv[k++] = url;
    argv[k] = NULL;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, child, 3);
    posix_spawn_file_actions_adddup2(&fa, child, 4);
    int src = posix_spawn(&p->pid, prog, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(child);
    if (src != 0) {
        p->pid = 0;
        pdf_printer_free(p);
        return NULL;
    }
    return p;
}

void pdf_printer_free(pdf_printer *p)
{
    if (!p)
        return;
    if (p->fd >= 0)
        close(p->fd); /* Chromium ends when its pipe closes; the signals are for one that does not */
    if (p->pid > 0) {
        int status;
        pid_t w = 0;
        for (int i = 0; i < 50 && (w = waitpid(p->pid, &status, WNOHANG)) == 0; i++) {
            if (i == 20)
                kill(p->pid, SIGTERM);
            struct timespec ts = {0, 100 * 1000 * 1000};
            nanosleep(&ts, NULL);
        }
        if (w == 0) {
            kill(p->pid, SIGKILL);
            waitpid(p->pid, &status, 0);
        }
    }
    remove_tree(p->profile);
    free(p->buf);
    free(p);
}

/* The next whole message from Chromium, parsed (the caller frees it); NULL when the pipe
 * closed, a message is not JSON, or the deadline passed. */
static cJSON *cdp_read(pdf_printer *p, time_t deadline)
{
    for (;;) {
        char *nul = p->buf ? memchr(p->buf + p->scanned, '\0', p->len - p->scanned) : NULL;
        if (nul) {
            size_t m = (size_t)(nul - p->buf);
            cJSON *msg = cJSON_ParseWithLength(p->buf, m);
            memmove(p->buf, nul + 1, p->len - m - 1);
            p->len -= m + 1;
            p->scanned = 0;
            return msg;
        }
        p->scanned = p->len;
        if (p->cap - p->len < 65536) {
            size_t cap = p->cap ? p->cap * 2 : 1 << 20;
            char *b = realloc(p->buf, cap);
            if (!b)
                return NULL;
            p->buf = b;
            p->cap = cap;
        }
        time_t now = time(NULL);
        if (now > deadline)
            return NULL;
        struct pollfd pf = {.fd = p->fd, .events = POLLIN};
        int pr = poll(&pf, 1, 1000);
        if (pr < 0 && errno != EINTR)
            return NULL;
        if (pr <= 0)
            continue;
        ssize_t got = read(p->fd, p->buf + p->len, p->cap - p->len);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return NULL;
        p->len += (size_t)got;
    }
}

static const char *json_str(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

/* Keeps what the printer waits for from an event: the first page target, the 'load' events. */
static void cdp_event(pdf_printer *p, const cJSON *msg)
{
    const char *method = json_str(msg, "method");
    const cJSON *params = cJSON_GetObjectItemCaseSensitive(msg, "params");
    if (!method || !params)
        return;
    if (!strcmp(method, "Target.targetCreated") && !p->target[0]) {
        const cJSON *info = cJSON_GetObjectItemCaseSensitive(params, "targetInfo");
        const char *type = json_str(info, "type"), *id = json_str(info, "targetId");
        if (type && id && !strcmp(type, "page") && strlen(id) < sizeof p->target)
            snprintf(p->target, sizeof p->target, "%s", id);
    } else if (!strcmp(method, "Page.lifecycleEvent")) {
        const char *name = json_str(params, "name"), *loader = json_str(params, "loaderId");
        if (name && loader && !strcmp(name, "load") && strlen(loader) < sizeof p->loads[0])
            snprintf(p->loads[p->nloads++ % PDF_MAX_LOADS], sizeof p->loads[0], "%s", loader);
    }
}

/* Sends method with params (taken; NULL for none) on session (NULL: the browser) and returns
 * its reply's "result" object, detached from the reply (the caller frees it); NULL on an error
 * reply, a closed pipe or the deadline.  Events read meanwhile go to cdp_event. */
static cJSON *cdp_call(pdf_printer *p, const char *session, const char *method, cJSON *params, time_t deadline)
{
    cJSON *cmd = cJSON_CreateObject();
    int id = p->next_id++;
    if (!cmd) {
        cJSON_Delete(params);
        return NULL;
    }
    cJSON_AddNumberToObject(cmd, "id", id);
    cJSON_AddStringToObject(cmd, "method", method);
    cJSON_AddItemToObject(cmd, "params", params ? params : cJSON_CreateObject());
    if (session)
        cJSON_AddStringToObject(cmd, "sessionId", session);
    char *text = cJSON_PrintUnformatted(cmd);
    cJSON_Delete(cmd);
    if (!text)
        return NULL;
    size_t len = strlen(text) + 1, off = 0; /* the NUL ends the message */
    while (off < len) {
        ssize_t put = send(p->fd, text + off, len - off, MSG_NOSIGNAL);
        if (put < 0 && errno == EINTR)
            continue;
        if (put <= 0)
            break;
        off += (size_t)put;
    }
    free(text);
    if (off < len)
        return NULL;
    for (;;) {
        cJSON *msg = cdp_read(p, deadline);
        if (!msg)
            return NULL;
        const cJSON *mid = cJSON_GetObjectItemCaseSensitive(msg, "id");
        if (cJSON_IsNumber(mid) && mid->valueint == id) {
            cJSON *result = cJSON_DetachItemFromObjectCaseSensitive(msg, "result");
            cJSON_Delete(msg);
            return result;
        }
        cdp_event(p, msg);
        cJSON_Delete(msg);
    }
}

static cJSON *cdp_params(const char *key, const char *value)
{
    cJSON *o = cJSON_CreateObject();
    if (o && key)
        cJSON_AddStringToObject(o, key, value);
    return o;
}

/* The file URL of an absolute path: bytes other than unreserved ones and '/' percent-encoded. */
static void file_url(const char *path, char *out, size_t n)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t k = (size_t)snprintf(out, n, "file://");
    for (const unsigned char *c = (const unsigned char *)path; *c && k + 4 < n; c++) {
        if ((*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || strchr("/-._~", *c)) {
            out[k++] = (char)*c;
        } else {
            out[k++] = '%';
            out[k++] = hex[*c >> 4];
            out[k++] = hex[*c & 15];
        }
    }
    out[k < n ? k : n - 1] = '\0';
}

/* Decodes base64 text in place; returns the byte count, or -1 on a character outside it. */
static long base64_decode(char *s)
{
    unsigned acc = 0;
    int bits = 0;
    long n = 0;
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (const char *c = s; *c && *c != '='; c++) {
        const char *q = strchr(a, *c);
        if (!q)
            return -1;
        acc = (acc << 6 | (unsigned)(q - a)) & 0xffffff;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            s[n++] = (char)(acc >> bits & 0xff);
        }
    }
    return n;
}

static int loaded(const pdf_printer *p, const char *loader)
{
    for (size_t i = 0; i < PDF_MAX_LOADS && i < p->nloads; i++)
        if (!strcmp(p->loads[i], loader))
            return 1;
    return 0;
}

/* Loads the page in the printer's tab (when its load event has fired, as the one-shot run
 * waits) and writes the PDF; 1 when pdf_path then holds it. */
static int printer_print(pdf_printer *p, const char *abs_html, const char *pdf_path)
{
    time_t deadline = time(NULL) + PDF_TIME_LIMIT_S;
    char session[128] = "", loader[128] = "", url[3 * PATH_MAX + 16];
    cJSON *params = cJSON_CreateObject(), *r;
    cJSON_AddBoolToObject(params, "discover", 1);
    if (!(r = cdp_call(p, NULL, "Target.setDiscoverTargets", params, deadline)))
        return 0;
    cJSON_Delete(r);
    while (!p->target[0]) {
        cJSON *msg = cdp_read(p, deadline);
        if (!msg)
            return 0;
        cdp_event(p, msg);
        cJSON_Delete(msg);
    }
    params = cdp_params("targetId", p->target);
    cJSON_AddBoolToObject(params, "flatten", 1);
    if (!(r = cdp_call(p, NULL, "Target.attachToTarget", params, deadline)))
        return 0;
    const char *sid = json_str(r, "sessionId");
    if (sid && strlen(sid) < sizeof session)
        snprintf(session, sizeof session, "%s", sid);
    cJSON_Delete(r);
    if (!session[0] || !(r = cdp_call(p, session, "Page.enable", NULL, deadline)))
        return 0;
    cJSON_Delete(r);
    params = cJSON_CreateObject();
    cJSON_AddBoolToObject(params, "enabled", 1);
    if (!(r = cdp_call(p, session, "Page.setLifecycleEventsEnabled", params, deadline)))
        return 0;
    cJSON_Delete(r);
    file_url(abs_html, url, sizeof url);
    if (!(r = cdp_call(p, session, "Page.navigate", cdp_params("url", url), deadline)))
        return 0;
    const char *lid = json_str(r, "loaderId");
    if (lid && strlen(lid) < sizeof loader && !json_str(r, "errorText"))
        snprintf(loader, sizeof loader, "%s", lid);
    cJSON_Delete(r);
    if (!loader[0])
        return 0;
    while (!loaded(p, loader)) {
        cJSON *msg = cdp_read(p, deadline);
        if (!msg)
            return 0;
        cdp_event(p, msg);
        cJSON_Delete(msg);
    }
    /* The parameters of `--print-to-pdf --no-pdf-header-footer` (Chromium's headless command
     * page: components/headless/command_handler/headless_command.js). */
    params = cJSON_CreateObject();
    cJSON_AddBoolToObject(params, "displayHeaderFooter", 0);
    cJSON_AddBoolToObject(params, "generateTaggedPDF", 1);
    cJSON_AddBoolToObject(params, "printBackground", 1);
    cJSON_AddBoolToObject(params, "preferCSSPageSize", 1);
    if (!(r = cdp_call(p, session, "Page.printToPDF", params, deadline)))
        return 0;
    cJSON *data = cJSON_GetObjectItemCaseSensitive(r, "data");
    long n = cJSON_IsString(data) ? base64_decode(data->valuestring) : -1;
    int ok = 0;
    if (n > 0) {
        FILE *f = fopen(pdf_path, "wb");
        ok = f && fwrite(data->valuestring, 1, (size_t)n, f) == (size_t)n;
        if (f && fclose(f) != 0)
            ok = 0;
        if (!ok)
            remove(pdf_path);
    }
    cJSON_Delete(r);
    /* Closing the browser ends the process; pdf_printer_free waits for that. */
    cJSON_Delete(cdp_call(p, NULL, "Browser.close", NULL, time(NULL) + 10));
    return ok;
}

int pdf_printer_print(pdf_printer *p, const char *html_path, const char *pdf_path, char *why, size_t n)
{
    char abs_html[PATH_MAX];
    int ok = 0;
    if (p && realpath(html_path, abs_html)) {
        remove(pdf_path);
        ok = printer_print(p, abs_html, pdf_path);
    }
    pdf_printer_free(p);
    return ok ? PDF_OK : pdf_from_html(html_path, pdf_path, why, n);
}
