/*
 * Benchmark: how loading and compiling grow with the size of a diagram (what `limber check`
 * does before it prints anything).
 *
 *   chain     N second-order TransferFcn sections in series behind a Step (bench_chain's
 *             diagram), N = 1000 and 10000, in XML and in JSON: the 10000-section time
 *             against the 1000-section time (linear scaling is a ratio near 10).
 *   hier      a 20000-block diagram: 4000 subsystem sections, each with its own parameter,
 *             an inport and an outport and 5 blocks (Gain, Sum with feedback through a
 *             TransferFcn, Saturation, Integrator), chained, with names reversed against the
 *             data flow.
 *
 * Times are CPU time of the process (CLOCK_PROCESS_CPUTIME_ID), so that other work on a shared
 * machine does not count. The reference is libxml2 parsing the same XML text into a tree (xmlReadMemory), in the same
 * process: the least any XML reader must spend. Each figure is the best of several repetitions.
 * The diagrams are generated in memory. Run: build/bench/bench_check [repetitions (3)]
 */
#include <libxml/parser.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

static char *chain_xml(int n)
{
    text t = {NULL, 0, 0};
    put(&t, "<diagram schema=\"1\" name=\"chain\">\n"
            "  <parameters><param name=\"wn\" value=\"10\"/><param name=\"zeta\" "
            "value=\"0.2\"/></parameters>\n"
            "  <block name=\"input\" type=\"Step\"/>\n");
    for (int i = 0; i < n; i++) {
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
    if (fmt == LB_FORMAT_XML) {
        xmlDoc *doc;
        t0 = now();
        doc = xmlReadMemory(src, (int)len, "b.xml", NULL, XML_PARSE_NONET);
        t1 = now();
        xmlFreeDoc(doc);
        t->ref = t1 - t0 < t->ref ? t1 - t0 : t->ref;
    }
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

static double total(const bench *b)
{
    return b->t.load + b->t.compile;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    lb_context *ctx = lb_context_create(NULL);
    bench b[] = {
        {"chain 1000 xml", chain_xml(1000), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"chain 10000 xml", chain_xml(10000), LB_FORMAT_XML, {0, 0, 0, 0}},
        {"chain 1000 json", chain_json(1000), LB_FORMAT_JSON, {0, 0, 0, 0}},
        {"chain 10000 json", chain_json(10000), LB_FORMAT_JSON, {0, 0, 0, 0}},
        {"chain 20000 xml", chain_xml(20000), LB_FORMAT_XML, {0, 0, 0, 0}},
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
        printf("%-18s %7s %9s %9s %9s %8s %9s %6s\n", "diagram", "blocks", "load [s]",
               "compile", "total", "us/block", "ref [s]", "x ref");
        for (int k = 0; k < nb; k++) {
            row(&b[k]);
        }
        printf("10000 / 1000 sections: xml %.1f x, json %.1f x (limit 12); libxml2 alone %.1f x\n",
               total(&b[1]) / total(&b[0]), total(&b[3]) / total(&b[2]),
               b[1].t.ref / b[0].t.ref);
        printf("20000-block diagrams: flat chain %.3f s, subsystems %.3f s (limit 0.5 s)\n",
               total(&b[4]), total(&b[5]));
    }
    for (int k = 0; k < nb; k++) {
        free(b[k].src);
    }
    lb_context_destroy(ctx);
    return rc ? 1 : 0;
}
