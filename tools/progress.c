/*
 * The progress line of run, mc and linearize (tools/cli.h "progress"): one line on standard
 * error, rewritten in place (carriage return, erase to the end of the line) at most four times a
 * second, and erased when the work ends, so that what stays on the terminal is what the command
 * printed before. Only when standard error is a terminal and --quiet is not given: a log file
 * or a pipe never sees it. The line is cut to the terminal's width, as a wrapped line could not
 * be rewritten.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include "tools/cli.h"

#define PROGRESS_INTERVAL_NS 250000000LL /* four updates a second */

static long long now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

void cli_progress_start(cli_progress *p, const char *cmd, int quiet)
{
    memset(p, 0, sizeof *p);
    p->cmd = cmd;
    p->on = !quiet && isatty(STDERR_FILENO);
    p->t0 = now_ns();
    p->last = p->t0;
}

/* "12 s", "3 min 20 s", "2 h 05 min": the time left, coarser as it grows. */
static void format_duration(char *buf, size_t size, double s)
{
    if (!(s >= 0) || s > 1e8) {
        snprintf(buf, size, "?");
    } else if (s < 1) {
        snprintf(buf, size, "<1 s");
    } else if (s < 60) {
        snprintf(buf, size, "%d s", (int)s);
    } else if (s < 3600) {
        snprintf(buf, size, "%d min %02d s", (int)(s / 60), (int)fmod(s, 60));
    } else {
        snprintf(buf, size, "%d h %02d min", (int)(s / 3600), (int)fmod(s / 60, 60));
    }
}

int cli_progress_format_sim(char *buf, size_t size, const char *cmd, double t, double start,
                            double stop, double elapsed)
{
    double done = t - start, span = stop - start;
    double frac = span > 0 ? fmin(fmax(done / span, 0), 1) : 1;
    double rate = elapsed > 0 ? done / elapsed : 0; /* simulated seconds per second */
    char left[32];
    format_duration(left, sizeof left, rate > 0 ? (stop - t) / rate : NAN);
    /* The percentage is rounded down: 99.7% done is not "100%". */
    return snprintf(buf, size, "limber %s: t = %.6g of %.6g (%d%%), %.3g simulated s/s, %s left",
                    cmd, t, stop, (int)floor(100 * frac), rate, left);
}

int cli_progress_format_runs(char *buf, size_t size, const char *cmd, long done, long failed,
                             long total, double elapsed)
{
    double rate = elapsed > 0 ? (double)done / elapsed : 0; /* runs per second */
    char left[32], fails[48] = "";
    format_duration(left, sizeof left, rate > 0 ? (double)(total - done) / rate : NAN);
    if (failed > 0) {
        snprintf(fails, sizeof fails, ", %ld failed", failed);
    }
    return snprintf(buf, size, "limber %s: %ld of %ld runs (%ld%%)%s, %.3g runs/s, %s left", cmd,
                    done, total, total > 0 ? 100 * done / total : 100, fails, rate, left);
}

/* Write the line over the previous one, cut to the terminal's width. */
static void show(cli_progress *p, const char *line)
{
    char buf[512];
    struct winsize ws;
    int cols = ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 80;
    int n = snprintf(buf, sizeof buf, "\r%.*s\033[K", cols - 1, line);
    if (n > 0 && (size_t)n < sizeof buf) {
        /* One write: the line is never interleaved with another thread's. */
        ssize_t w = write(STDERR_FILENO, buf, (size_t)n);
        (void)w;
        p->shown = 1;
    }
}

/* Due for an update: a quarter of a second since the last (the first after a quarter of a
 * second too, so that quick commands never flash one). */
static int due(cli_progress *p, double *elapsed)
{
    long long t = now_ns();
    if (!p->on || t - p->last < PROGRESS_INTERVAL_NS) {
        return 0;
    }
    p->last = t;
    *elapsed = (double)(t - p->t0) * 1e-9;
    return 1;
}

void cli_progress_sim(cli_progress *p, double t, double start, double stop)
{
    char line[256];
    double elapsed;
    if (due(p, &elapsed)) {
        cli_progress_format_sim(line, sizeof line, p->cmd, t, start, stop, elapsed);
        show(p, line);
    }
}

void cli_progress_runs(cli_progress *p, long done, long failed, long total)
{
    char line[256];
    double elapsed;
    if (due(p, &elapsed)) {
        cli_progress_format_runs(line, sizeof line, p->cmd, done, failed, total, elapsed);
        show(p, line);
    }
}

void cli_progress_clear(cli_progress *p)
{
    if (p->on && p->shown) {
        ssize_t w = write(STDERR_FILENO, "\r\033[K", 4);
        (void)w;
        p->shown = 0;
    }
}

/* ---- the ticker: elapsed time only, for work that reports no progress of its own ------------ */

typedef struct ticker {
    cli_progress *p;
    const char *what;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    int stop;
} ticker;

static void *tick_main(void *arg)
{
    ticker *k = arg;
    pthread_mutex_lock(&k->lock);
    while (!k->stop) {
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += PROGRESS_INTERVAL_NS;
        until.tv_sec += until.tv_nsec / 1000000000L;
        until.tv_nsec %= 1000000000L;
        if (pthread_cond_timedwait(&k->wake, &k->lock, &until) == ETIMEDOUT && !k->stop) {
            char line[256];
            double elapsed = (double)(now_ns() - k->p->t0) * 1e-9;
            snprintf(line, sizeof line, "limber %s: %s, %.1f s", k->p->cmd, k->what, elapsed);
            show(k->p, line);
        }
    }
    pthread_mutex_unlock(&k->lock);
    return NULL;
}

static ticker the_ticker;
static pthread_t the_thread;

int cli_progress_ticker_start(cli_progress *p, const char *what)
{
    ticker *k = &the_ticker;
    if (!p->on) {
        return 0;
    }
    memset(k, 0, sizeof *k);
    k->p = p;
    k->what = what;
    if (pthread_mutex_init(&k->lock, NULL) != 0) {
        return 0;
    }
    if (pthread_cond_init(&k->wake, NULL) != 0) {
        pthread_mutex_destroy(&k->lock);
        return 0;
    }
    if (pthread_create(&the_thread, NULL, tick_main, k) != 0) {
        pthread_cond_destroy(&k->wake);
        pthread_mutex_destroy(&k->lock);
        return 0;
    }
    p->ticking = 1;
    return 1;
}

void cli_progress_ticker_stop(cli_progress *p)
{
    ticker *k = &the_ticker;
    if (!p->ticking) {
        return;
    }
    pthread_mutex_lock(&k->lock);
    k->stop = 1;
    pthread_cond_signal(&k->wake);
    pthread_mutex_unlock(&k->lock);
    pthread_join(the_thread, NULL);
    pthread_cond_destroy(&k->wake);
    pthread_mutex_destroy(&k->lock);
    p->ticking = 0;
    cli_progress_clear(p);
}
