/*
 * Benchmark: how loading and compiling grow with the size of a diagram (what `limber check`
 * does before it prints anything).
 *
 *   chain     N second-order TransferFcn sections in series behind a Step (bench_chain's
 *             diagram), N = 1000 and 10000, in XML and in JSON: the 10000-section time
 *             against the 1000-section time (linear scaling is a ratio near 10).
 *             The 20000-section chain also written last section first (against the data
 *             flow, which made width and sample-time propagation quadratic).
 *   hier      a 20000-block diagram: 4000 subsystem sections, each with its own parameter,
 *             an inport and an outport and 5 blocks (Gain, Sum with feedback through a
 *             TransferFcn, Saturation, Integrator), chained, with names reversed against the
 *             data flow.
 *
 * Times are CPU time of the process (CLOCK_PROCESS_CPUTIME_ID), so that other work on a shared
 * machine does not count. The reference is libxml2 parsing the same XML text into a tree (xmlReadMemory), in the same
 * process: the least any XML reader must spend. Each figure is the best of several repetitions.
 * The diagrams are generated in memory. Last, the issue's own measure: the `limber check`
 * command run on the 1000- and 10000-section chains written to temporary files, whole process
 * (CPU time of the child, user + system, and wall time), best of the repetitions.
 * Run: build/bench/bench_check [repetitions (5)]
 */

extern char **environ;
#include <fcntl.h>
#include <libxml/parser.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "limber/limber.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- a growable string ------------------------------------------------------------------ */

typedef struct text {
    char *s;
    size_t len, cap;
} text;

static void put(text *t, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (t->cap - t->len < 512) {
        t->cap = t->cap ? 2 * t->cap : 1 << 16;
        t->s = realloc(t->s, t->cap);
        if (!t->s) {
            fprintf(stderr, "bench_check: out of memory\n");
            exit(1);
        }
    }
    va_start(ap, fmt);
    n = vsnprintf(t->s + t->len, t->cap - t->len, fmt, ap);
    va_end(ap);
    t->len += (size_t)n;
}

/* ---- the diagrams ----------------------------------------------------------------------- */

/* backwards: the sections written last to first, against the data flow. */
static char *chain_xml(int n, int backwards)
{
    text t = {NULL, 0, 0};
    put(&t, "<diagram schema=\"1\" name=\"chain\">\n"
            "  <parameters><param name=\"wn\" value=\"10\"/><param name=\"zeta\" "
            "value=\"0.2\"/></parameters>\n"
            "  <block name=\"input\" type=\"Step\"/>\n");
    for (int j = 0; j < n; j++) {
        int i = backwards ? n - 1 - j : j;
        put(&t,
            "  <block name=\"s%d\" type=\"TransferFcn\"><param name=\"num\" value=\"wn^2\"/>"
            "<param name=\"den\" value=\"[1 2*zeta*wn wn^2]\"/></block>\n",
            i);
        if (i == 0) {
            put(&t, "  <connect from=\"input.y\" to=\"s0.u\"/>\n");
        } else {
            put(&t, "  <connect from=\"s%d.y\" to=\"s%d.u\"/>\n", i - 1, i);
        }
    }
    put(&t, "  <log signal=\"s%d\" name=\"out\"/>\n</diagram>\n", n - 1);
    return t.s;
}

static char *chain_json(int n)
{
    text t = {NULL, 0, 0};
    put(&t, "{\"schema\": 1, \"name\": \"chain\",\n \"parameters\": {\"wn\": 10, \"zeta\": 0.2},\n"
            " \"blocks\": {\n  \"input\": {\"type\": \"Step\"}");
    for (int i = 0; i < n; i++) {
        put(&t,
            ",\n  \"s%d\": {\"type\": \"TransferFcn\", \"params\": {\"num\": \"wn^2\", "
            "\"den\": \"[1 2*zeta*wn wn^2]\"}}",
            i);
    }
    put(&t, "},\n \"connections\": [\n  {\"from\": \"input.y\", \"to\": \"s0.u\"}");
    for (int i = 1; i < n; i++) {
        put(&t, ",\n  {\"from\": \"s%d.y\", \"to\": \"s%d.u\"}", i - 1, i);
    }
    put(&t, "],\n \"log\": [{\"signal\": \"s%d\", \"name\": \"out\"}]}\n", n - 1);
    return t.s;
}

/* Section i is named x(n - 1 - i), so names sort against the data flow. */
static char *hier_xml(int n)
{
    text t = {NULL, 0, 0};
    put(&t, "<diagram schema=\"1\" name=\"hier\">\n  <block name=\"input\" type=\"Step\"/>\n");
    for (int i = 0; i < n; i++) {
        int k = n - 1 - i;
        put(&t,
            "  <subsystem name=\"x%d\">\n"
            "    <parameters><param name=\"k\" value=\"1 + %d/%d\"/></parameters>\n"
            "    <inport name=\"u\"/> <outport name=\"y\"/>\n"
            "    <block name=\"g\" type=\"Gain\"><param name=\"K\" value=\"k\"/></block>\n"
            "    <block name=\"e\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
            "    <block name=\"f\" type=\"TransferFcn\"><param name=\"num\" value=\"1\"/>"
            "<param name=\"den\" value=\"[1 1]\"/></block>\n"
            "    <block name=\"s\" type=\"Saturation\"><param name=\"upper\" value=\"2\"/>"
            "<param name=\"lower\" value=\"-2\"/></block>\n"
            "    <block name=\"i\" type=\"Integrator\"/>\n"
            "    <connect from=\"u\" to=\"g.u\"/> <connect from=\"g.y\" to=\"e.u1\"/>\n"
            "    <connect from=\"f.y\" to=\"e.u2\"/> <connect from=\"e.y\" to=\"s.u\"/>\n"
            "    <connect from=\"s.y\" to=\"i.u f.u\"/> <connect from=\"i.y\" to=\"y\"/>\n"
            "  </subsystem>\n",
            k, i, n);
        if (i == 0) {
            put(&t, "  <connect from=\"input.y\" to=\"x%d.u\"/>\n", k);
        } else {
            put(&t, "  <connect from=\"x%d.y\" to=\"x%d.u\"/>\n", k + 1, k);
        }
    }
    put(&t, "  <log signal=\"x0.y\" name=\"out\"/>\n</diagram>\n");
    return t.s;
}

/* ---- timing ----------------------------------------------------------------------------- */

typedef struct timing {
    double load, compile, ref; /* best of the repetitions, seconds */
    int blocks;
} timing;

typedef struct bench {
    const char *name;
    char *src;
    lb_format fmt;
    timing t;
} bench;

/* One load + compile (and one reference parse for XML); keeps the best times in t. */
static int measure_once(lb_context *ctx, const char *src, lb_format fmt, timing *t)
{
    size_t len = strlen(src);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_diag d;
    double t0, t1, t2;
    lb_diag_clear(&d);
    /* The reference first, so that it meets the heap in the state the reader will. */
    if (fmt == LB_FORMAT_XML) {
        xmlDoc *doc;
        t0 = now();
        doc = xmlReadMemory(src, (int)len, "b.xml", NULL, XML_PARSE_NONET);
        t1 = now();
        xmlFreeDoc(doc);
        t->ref = t1 - t0 < t->ref ? t1 - t0 : t->ref;
    }
    t0 = now();
    if (lb_model_load_string(ctx, src, len, fmt, fmt == LB_FORMAT_XML ? "b.xml" : "b.json", &m,
                             &d) != LB_OK) {
        char buf[1400];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "bench_check: %s\n", buf);
        return -1;
    }
    t1 = now();
    if (lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        char buf[1400];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "bench_check: %s\n", buf);
        lb_model_destroy(m);
        return -1;
    }
    t2 = now();
    t->blocks = lb_system_block_count(sys);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    t->load = t1 - t0 < t->load ? t1 - t0 : t->load;
    t->compile = t2 - t1 < t->compile ? t2 - t1 : t->compile;
    return 0;
}

static void row(const bench *b)
{
    const timing *t = &b->t;
    double total = t->load + t->compile;
    printf("%-18s %7d %9.4f %9.4f %9.4f %8.2f", b->name, t->blocks, t->load, t->compile, total,
           1e6 * total / t->blocks);
    if (t->ref < 1e29) {
        printf(" %9.4f %6.1f\n", t->ref, total / t->ref);
    } else {
        printf("         -      -\n");
    }
}

/* `limber check path` in a child process: its CPU time (user + system) and wall time. */
static int run_check(const char *path, double *cpu, double *wall)
{
    char *argv[] = {LIMBER_BINARY_DIR "/limber", "check", (char *)path, NULL};
    posix_spawn_file_actions_t fa;
    struct rusage before, after;
    struct timespec w0, w1;
    pid_t pid;
    int status = 0, rc;
    getrusage(RUSAGE_CHILDREN, &before);
    clock_gettime(CLOCK_MONOTONIC, &w0);
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench_check: '%s check %s' failed\n", argv[0], path);
        return -1;
    }
    clock_gettime(CLOCK_MONOTONIC, &w1);
    getrusage(RUSAGE_CHILDREN, &after);
    *cpu = (double)(after.ru_utime.tv_sec - before.ru_utime.tv_sec) +
           1e-6 * (double)(after.ru_utime.tv_usec - before.ru_utime.tv_usec) +
           (double)(after.ru_stime.tv_sec - before.ru_stime.tv_sec) +
           1e-6 * (double)(after.ru_stime.tv_usec - before.ru_stime.tv_usec);
    *wall = (double)(w1.tv_sec - w0.tv_sec) + 1e-9 * (double)(w1.tv_nsec - w0.tv_nsec);
    return 0;
}

/* The chain of n sections as the file dir/chainN.xml; its path in path. */
static int write_temp(const char *dir, int n, char *path, size_t size)
{
    char *src = chain_xml(n, 0);
    FILE *f;
    snprintf(path, size, "%s/chain%d.xml", dir, n);
    f = fopen(path, "w");
    if (!f || fputs(src, f) < 0 || fclose(f) != 0) {
        fprintf(stderr, "bench_check: cannot write %s\n", path);
        free(src);
        return -1;
    }
    free(src);
    return 0;
}

/* The measure: `limber check` of the 1000- and 10000-section chains. */
static int check_processes(int reps)
{
    static const int sizes[2] = {1000, 10000};
    char dir[] = "/tmp/bench_check_XXXXXX", path[2][256] = {"", ""};
    double cpu[2] = {1e30, 1e30}, wall[2] = {1e30, 1e30};
    int rc = 0;
    if (!mkdtemp(dir)) {
        fprintf(stderr, "bench_check: cannot make a temporary folder\n");
        return -1;
    }
    for (int k = 0; k < 2 && rc == 0; k++) {
        rc = write_temp(dir, sizes[k], path[k], sizeof path[k]);
    }
    for (int r = 0; r < reps && rc == 0; r++) {
        for (int k = 0; k < 2 && rc == 0; k++) {
            double c, w;
            rc = run_check(path[k], &c, &w);
            cpu[k] = rc == 0 && c < cpu[k] ? c : cpu[k];
            wall[k] = rc == 0 && w < wall[k] ? w : wall[k];
        }
    }
    for (int k = 0; k < 2; k++) {
        if (path[k][0]) {
            remove(path[k]);
        }
    }
    rmdir(dir);
    if (rc == 0) {
        printf("limber check, whole process: 1000 sections %.3f s CPU (%.3f s wall), 10000 "
               "sections %.3f s CPU (%.3f s wall): %.1f x CPU, %.1f x wall (limit 12)\n",
               cpu[0], wall[0], cpu[1], wall[1], cpu[1] / cpu[0], wall[1] / wall[0]);
    }
    return rc;
}

static double total(const bench *b)
{
    return b->t.load + b->t.compile;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    lb_context *ctx = lb_context_create(NULL);
    bench b[] = {
        {"chain 1000 xml", chain_xml(1000, 0), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"chain 10000 xml", chain_xml(10000, 0), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"chain 1000 json", chain_json(1000), LB_FORMAT_JSON, {0, 0, 0, 0}},
        {"chain 10000 json", chain_json(10000), LB_FORMAT_JSON, {0, 0, 0, 0}},
        {"chain 20000 xml", chain_xml(20000, 0), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"chain 20000 bw xml", chain_xml(20000, 1), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"hier 4000x5 xml", hier_xml(4000), LB_FORMAT_XML, {0, 0, 0, 0}},
    };
    int nb = (int)(sizeof b / sizeof b[0]), rc = 0;
    if (!ctx || reps < 1) {
        fprintf(stderr, "usage: bench_check [repetitions (5)]\n");
        return 2;
    }
    for (int k = 0; k < nb; k++) {
        b[k].t.load = b[k].t.compile = b[k].t.ref = 1e30;
    }
    /* The repetitions of one diagram run back to back: the first one after a larger diagram
     * pays for glibc consolidating the free memory that diagram left, the best one does not.
     * CPU time keeps the other work of a shared machine out. */
    for (int k = 0; k < nb && rc == 0; k++) {
        for (int r = 0; r < reps && rc == 0; r++) {
            rc = measure_once(ctx, b[k].src, b[k].fmt, &b[k].t);
        }
    }
    if (rc == 0) {
        printf("load + compile (what `limber check` does), best of %d; ref = libxml2 parse of "
               "the same XML\n",
               reps);
        printf("%-18s %7s %9s %9s %9s %8s %9s %6s\n", "diagram", "blocks", "load [s]", "compile",
               "total", "us/block", "ref [s]", "x ref");
        for (int k = 0; k < nb; k++) {
            row(&b[k]);
        }
        printf("10000 / 1000 sections: xml %.1f x, json %.1f x (limit 12); libxml2 alone %.1f x\n",
               total(&b[1]) / total(&b[0]), total(&b[3]) / total(&b[2]), b[1].t.ref / b[0].t.ref);
        printf("20000-block diagrams: chain %.3f s, chain written backwards %.3f s, subsystems "
               "%.3f s (limit 0.5 s)\n",
               total(&b[4]), total(&b[5]), total(&b[6]));
    }
    if (rc == 0) {
        rc = check_processes(reps);
    }
    for (int k = 0; k < nb; k++) {
        free(b[k].src);
    }
    lb_context_destroy(ctx);
    return rc ? 1 : 0;
}
