/*
 * Benchmark: linearize a 50-state diagram (a chain of 25 second-order TransferFcn sections,
 * each through a Gain and a Sum with a Fcn feedback, so numeric and exact block models mix) at
 * 100 instants in one call: one simulation to the instants, then 100 restores and assemblies.
 * Floor (issue 4): under 2 s. Run: build/bench/bench_linearize [sections] [instants]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchlib.h"
#include "limber/linearize.h"

static char *diagram(int n)
{
    size_t cap = 8192 + (size_t)n * 900, len = 0;
    char *s = malloc(cap);
    if (!s) {
        return NULL;
    }
    len += (size_t)snprintf(s + len, cap - len,
                            "<diagram schema=\"1\" name=\"lin_chain\">\n"
                            "  <simulation stop_time=\"10\" solver=\"rk4\" step=\"1e-3\"/>\n"
                            "  <block name=\"input\" type=\"Sine\"/>\n");
    for (int i = 0; i < n; i++) {
        /* e_i = u_i - 0.1 sin(y_i): a nonlinear (numeric) feedback around each section. */
        len += (size_t)snprintf(
            s + len, cap - len,
            "  <block name=\"e%d\" type=\"Sum\"><param name=\"signs\" value=\"+-\"/></block>\n"
            "  <block name=\"f%d\" type=\"Fcn\"><param name=\"expr\" "
            "value=\"0.1*sin(u)\"/></block>\n"
            "  <block name=\"s%d\" type=\"TransferFcn\"><param name=\"num\" value=\"100\"/>"
            "<param name=\"den\" value=\"[1 4 100]\"/></block>\n"
            "  <connect from=\"%s%d.y\" to=\"e%d.u1\"/>\n"
            "  <connect from=\"e%d.y\" to=\"s%d.u\"/>\n"
            "  <connect from=\"s%d.y\" to=\"f%d.u\"/>\n"
            "  <connect from=\"f%d.y\" to=\"e%d.u2\"/>\n",
            i, i, i, i ? "s" : "input", i ? i - 1 : 0, i, i, i, i, i, i, i);
    }
    {
        char *p = strstr(s, "input0.y");
        if (p) {
            memmove(p + 5, p + 6, strlen(p + 6) + 1);
        }
    }
    snprintf(s + strlen(s), cap - strlen(s), "</diagram>\n");
    return s;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 25, k = argc > 2 ? atoi(argv[2]) : 100;
    char *xml = diagram(n), out[64];
    lb_context *ctx = lb_context_create(NULL);
    lb_model *m = NULL;
    lb_system *sys = NULL;
    lb_lti_set *set = NULL;
    lb_lin_options o;
    lb_diag d;
    double *times = malloc((size_t)k * sizeof *times), t0;
    const char *ins[1] = {"input.y"}, *outs[1] = {out};
    snprintf(out, sizeof out, "s%d.y", n - 1);
    lb_diag_clear(&d);
    if (lb_model_load_string(ctx, xml, strlen(xml), LB_FORMAT_XML, "lin_chain.xml", &m, &d) !=
            LB_OK ||
        lb_system_compile(ctx, m, &sys, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return 1;
    }
    for (int i = 0; i < k; i++) {
        times[i] = 10.0 * (i + 1) / k;
    }
    lb_lin_options_init(&o);
    o.times = times;
    o.n_times = k;
    o.inputs = ins;
    o.n_inputs = 1;
    o.outputs = outs;
    o.n_outputs = 1;
    t0 = bench_now();
    if (lb_system_linearize(sys, &o, &set, &d) != LB_OK) {
        char buf[2048];
        lb_diag_format(&d, buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
        return 1;
    }
    t0 = bench_now() - t0;
    printf("linearized a %d-state diagram (%d blocks) at %d instants in one call: %.3f s "
           "(floor: 2 s), %.2f ms per instant including the simulation to them\n",
           set->models[0]->n, lb_system_block_count(sys), set->n, t0, 1e3 * t0 / set->n);
    lb_lti_set_destroy(set);
    lb_system_destroy(sys);
    lb_model_destroy(m);
    lb_context_destroy(ctx);
    free(times);
    free(xml);
    return 0;
}
