/*
 * The CSV results sink of limber run and limber mc (declared in cli.h).
 *
 * Rows are formatted into a buffer (numbers by cli_num_format) and written with write(2) in
 * whole lines, so the file never holds a partial row: when SIZE_BUDGET bytes are waiting, when
 * TIME_BUDGET_NS has passed since the last write (a slow run still shows its progress), at
 * cli_csv_flush, and when SIGINT, SIGTERM or SIGHUP arrives. Writing each row on its own, as
 * this sink once did, cost a system call per row: one row per step made a run several times
 * slower (docs/benchmarks.md, bench_output).
 *
 * The signal handler writes out the complete rows of every live sink, then lets the signal end
 * the process as its default action would have (exit status 128 + signal number), so an
 * interrupted run leaves what it computed, as when every row was flushed at once. A sink's
 * buffer is only ever appended to past `ready`; whoever moves it (a write, compacting, growing)
 * first takes `busy`. The handler takes `busy` too, or, when it finds a sink busy (the handler
 * interrupted that very write, or the write runs in another thread), leaves that sink to finish
 * its write and end the process itself (after_unlock). Everything the handler calls is
 * async-signal-safe: atomics, write(2), lseek(2), ftruncate(2), signal(), raise().
 *
 * After cli_csv_stop_on_signal (limber run) the handler only records the signal: the next row
 * is written, then the sink refuses to go on, so the run stops at that output instant and the
 * command flushes, writes its sidecar and says why (cli_csv_signal). A second signal ends the
 * process at once (the handler is reset on entry).
 *
 * Whole rows only: when a write fails part-way (a full disk, a file size limit), the file is
 * cut back to the end of its last complete row (ftruncate), so it still parses.
 *
 * Header fields are quoted as RFC 4180 says when a name holds a comma, a double quote, CR or
 * LF (the quote doubled), so a name cannot forge columns or rows.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "tools/cli.h"
#include "tools/numfmt.h"

#define SIZE_BUDGET ((size_t)64 * 1024)
#define TIME_BUDGET_NS 1000000000LL
/* More than limber mc's 256 threads, each with one sink. */
#define MAX_LIVE 1024

static _Atomic(cli_csv *) live[MAX_LIVE];
static atomic_int handlers_running;
static atomic_int pending_signal;
static atomic_int graceful; /* cli_csv_stop_on_signal: record the signal, do not end */
static pthread_once_t install_once = PTHREAD_ONCE_INIT;

static long long now_ns(void)
{
    struct timespec ts;
    /* The coarse clock (a few ms of resolution) costs next to nothing per row. */
#ifdef CLOCK_MONOTONIC_COARSE
    clock_gettime(CLOCK_MONOTONIC_COARSE, &ts);
#else
    clock_gettime(CLOCK_MONOTONIC, &ts);
#endif
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

/* ---- the buffer and its lock ------------------------------------------------------------- */

static int try_lock(cli_csv *c)
{
    int free_ = 0;
    return atomic_compare_exchange_strong(&c->busy, &free_, 1);
}

/* Only a signal handler running in another thread can hold busy here, for one write. */
static void lock(cli_csv *c)
{
    while (!try_lock(c)) {
    }
}

static void unlock(cli_csv *c)
{
    atomic_store(&c->busy, 0);
}

/* After a write failed part-way: cut the file back to the end of the last complete row. buf[0,
 * done) has been written, and the write began at start, a row boundary. Only a regular file
 * can be cut (lseek fails on a pipe, and then nothing is done). */
static void cut_partial_row(const cli_csv *c, size_t start, size_t done)
{
    size_t keep = done;
    off_t end;
    while (keep > start && c->buf[keep - 1] != '\n') {
        keep--;
    }
    if (keep == done) {
        return;
    }
    end = lseek(c->fd, 0, SEEK_CUR);
    if (end >= (off_t)(done - keep)) {
        (void)ftruncate(c->fd, end - (off_t)(done - keep));
    }
}

/* Write buf[done, ready) with busy held. 0, or the errno of the failure. */
static int write_out(cli_csv *c)
{
    size_t done = atomic_load(&c->done), ready = atomic_load(&c->ready), start = done;
    while (done < ready) {
        ssize_t w = write(c->fd, c->buf + done, ready - done);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            int err = w < 0 ? errno : EIO;
            cut_partial_row(c, start, done);
            return err;
        }
        done += (size_t)w;
        atomic_store(&c->done, done);
    }
    return 0;
}

/* ---- signals ----------------------------------------------------------------------------- */

/* Write the complete rows of every live sink nobody is moving; 1 when that was all of them. */
static int flush_live(void)
{
    int all = 1;
    for (int i = 0; i < MAX_LIVE; i++) {
        cli_csv *c = atomic_load(&live[i]);
        if (!c) {
            continue;
        }
        if (!try_lock(c)) {
            all = 0;
            continue;
        }
        (void)write_out(c);
        unlock(c);
    }
    return all;
}

static void die_by(int sig)
{
    signal(sig, SIG_DFL);
    raise(sig);
}

static void on_signal(int sig)
{
    int saved = errno, all;
    if (atomic_load(&graceful)) {
        int none = 0;
        atomic_compare_exchange_strong(&pending_signal, &none, sig);
        errno = saved;
        return;
    }
    atomic_fetch_add(&handlers_running, 1);
    atomic_store(&pending_signal, sig);
    all = flush_live();
    atomic_fetch_sub(&handlers_running, 1);
    if (all) {
        die_by(sig);
    }
    errno = saved;
}

/* After a sink let go of busy: when a signal came while it (or another) was busy, the rows are
 * written now and the process ends. */
static void after_unlock(void)
{
    int sig = atomic_load(&pending_signal);
    if (sig != 0 && !atomic_load(&graceful) && flush_live()) {
        die_by(sig);
    }
}

/* Handle the signals that end a run, unless they are ignored (nohup) or handled already. The
 * handler is reset on entry (SA_RESETHAND), so a second signal ends the process at once. */
static void install(void)
{
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction old, sa;
        if (sigaction(sigs[i], NULL, &old) != 0 || old.sa_handler != SIG_DFL) {
            continue;
        }
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART | SA_RESETHAND | SA_NODEFER;
        sigaction(sigs[i], &sa, NULL);
    }
}

static void enlist(cli_csv *c)
{
    pthread_once(&install_once, install);
    c->slot = 0;
    for (int i = 0; i < MAX_LIVE; i++) {
        cli_csv *none = NULL;
        if (atomic_compare_exchange_strong(&live[i], &none, c)) {
            c->slot = i + 1;
            return;
        }
    }
}

static void delist(cli_csv *c)
{
    if (c->slot == 0) {
        return;
    }
    atomic_store(&live[c->slot - 1], NULL);
    c->slot = 0;
    /* A handler in another thread may have picked c up before it left the list. */
    while (atomic_load(&handlers_running) > 0) {
    }
}

/* ---- the sink ------------------------------------------------------------------------------ */

/* Room for more bytes past ready: the unwritten rows move to the front, the buffer grows. */
static int reserve(cli_csv *c, size_t more)
{
    size_t ready = atomic_load(&c->ready), done;
    int ok = 1;
    if (ready + more <= c->cap) {
        return 0;
    }
    lock(c);
    done = atomic_load(&c->done);
    if (done > 0) {
        memmove(c->buf, c->buf + done, ready - done);
        ready -= done;
        atomic_store(&c->done, 0);
        atomic_store(&c->ready, ready);
    }
    if (ready + more > c->cap) {
        size_t cap = c->cap ? c->cap : 2 * SIZE_BUDGET;
        char *p;
        while (cap < ready + more) {
            cap *= 2;
        }
        p = realloc(c->buf, cap);
        if (p) {
            c->buf = p;
            c->cap = cap;
        } else {
            ok = 0;
        }
    }
    unlock(c);
    after_unlock();
    if (!ok) {
        /* Counted as a write failure, so the run ends with a reason, not "aborted". */
        c->failed = 1;
        c->err = ENOMEM;
        return -1;
    }
    return 0;
}

int cli_csv_flush(cli_csv *c)
{
    int err;
    lock(c);
    err = write_out(c);
    /* Written, or dropped after a failure: a later write must not repeat or reorder rows. */
    atomic_store(&c->done, 0);
    atomic_store(&c->ready, 0);
    unlock(c);
    c->last_write = now_ns();
    after_unlock();
    if (err != 0 && !c->failed) {
        c->failed = 1;
        c->err = err;
    }
    return c->failed ? -1 : 0;
}

/* The line just completed ends at end; write when a budget is used up. */
static int commit(cli_csv *c, const char *end)
{
    size_t ready = (size_t)(end - c->buf);
    atomic_store_explicit(&c->ready, ready, memory_order_release);
    if (c->slot == 0 ||
        ready - atomic_load_explicit(&c->done, memory_order_relaxed) >= SIZE_BUDGET ||
        now_ns() - c->last_write >= TIME_BUDGET_NS) {
        /* Outside the handler's list a row is written at once, as the guarantee needs. */
        return cli_csv_flush(c);
    }
    return 0;
}

/* One header field, quoted (RFC 4180) when it holds a comma, a quote, CR or LF; k > 0 appends
 * "[k]". Needs 2 * strlen(name) + 16 bytes. */
static char *put_name(char *p, const char *name, int k)
{
    int quote = strpbrk(name, ",\"\r\n") != NULL;
    if (quote) {
        *p++ = '"';
        for (const char *q = name; *q; q++) {
            if (*q == '"') {
                *p++ = '"';
            }
            *p++ = *q;
        }
    } else {
        size_t len = strlen(name);
        memcpy(p, name, len);
        p += len;
    }
    if (k > 0) {
        p += sprintf(p, "[%d]", k);
    }
    if (quote) {
        *p++ = '"';
    }
    return p;
}

static int csv_begin(void *user, int n, const char *const *names, const int *widths)
{
    cli_csv *c = user;
    size_t need = 8;
    char *p;
    c->begun = 1;
    for (int i = 0; i < n; i++) {
        need += (2 * strlen(names[i]) + 16) * (size_t)widths[i];
    }
    if (reserve(c, need) != 0) {
        return -1;
    }
    p = c->buf + atomic_load(&c->ready);
    memcpy(p, "time", 4);
    p += 4;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < widths[i]; k++) {
            *p++ = ',';
            p = put_name(p, names[i], widths[i] == 1 ? 0 : k + 1);
        }
    }
    *p++ = '\n';
    return commit(c, p);
}

static int csv_row(void *user, double t, const double *v, int n)
{
    cli_csv *c = user;
    char *p;
    if (c->failed || reserve(c, (size_t)(n + 1) * CLI_NUM_MAX + 2) != 0) {
        return -1;
    }
    p = c->buf + atomic_load_explicit(&c->ready, memory_order_relaxed);
    p += cli_num_format(p, t);
    for (int i = 0; i < n; i++) {
        *p++ = ',';
        p += cli_num_format(p, v[i]);
    }
    *p++ = '\n';
    c->last_t = t;
    if (commit(c, p) != 0) {
        return -1;
    }
    /* Interrupted (cli_csv_stop_on_signal): this row was the last; the run stops here. */
    return atomic_load_explicit(&pending_signal, memory_order_relaxed) != 0 &&
                   atomic_load_explicit(&graceful, memory_order_relaxed)
               ? -1
               : 0;
}

void cli_csv_stop_on_signal(void)
{
    atomic_store(&graceful, 1);
    pthread_once(&install_once, install);
}

int cli_csv_signal(void)
{
    return atomic_load(&pending_signal);
}

void cli_csv_sink(cli_csv *c, FILE *f, lb_sink *sink)
{
    memset(c, 0, sizeof *c);
    atomic_init(&c->done, 0);
    atomic_init(&c->ready, 0);
    atomic_init(&c->busy, 0);
    /* Whatever f buffered goes first; from here on the sink writes f's descriptor itself. */
    fflush(f);
    c->fd = fileno(f);
    c->last_write = now_ns();
    c->last_t = NAN;
    enlist(c);
    memset(sink, 0, sizeof *sink);
    sink->user = c;
    sink->begin = csv_begin;
    sink->row = csv_row;
}

void cli_csv_free(cli_csv *c)
{
    delist(c);
    free(c->buf);
    c->buf = NULL;
    c->cap = 0;
}
