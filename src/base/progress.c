/* progress.c - see progress.h. */
#include "base/progress.h"

#include <time.h>
#include <unistd.h>

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_start(progress *p, FILE *stream, const char *what, uint64_t total)
{
    p->out = (stream && isatty(fileno(stream))) ? stream : NULL;
    p->what = what;
    p->total = total;
    p->started = progress_now();
    p->last_draw = 0;
}

void progress_update(progress *p, uint64_t done, uint64_t bytes)
{
    if (!p->out)
        return;
    double now = progress_now();
    if (done < p->total && now - p->last_draw < 0.1)
        return;
    p->last_draw = now;
    enum { WIDTH = 30 };
    int fill = p->total ? (int)(WIDTH * done / p->total) : WIDTH;
    char bar[WIDTH + 1];
    for (int i = 0; i < WIDTH; i++)
        bar[i] = i < fill ? '=' : ' ';
    bar[WIDTH] = '\0';
    fprintf(p->out, "\r%s [%s] %llu/%llu", p->what, bar, (unsigned long long)done, (unsigned long long)p->total);
    double dt = now - p->started;
    if (bytes && dt > 0)
        fprintf(p->out, "  %.1f MB/s", (double)bytes / 1e6 / dt);
    fflush(p->out);
}

void progress_end(progress *p)
{
    if (!p->out)
        return;
    fprintf(p->out, "\r%*s\r", 79, "");
    fflush(p->out);
}
