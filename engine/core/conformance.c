/*
 * The block conformance suite (limber/conformance.h): drives one block type outside any diagram,
 * on buffers laid out the way the engine lays them out, and checks the rules of block.h.
 *
 * It plays both the compiler (parameter evaluation with the expression language, setup calls)
 * and the run loop (init, the pure callbacks, update, terminate). Everything it allocates is
 * made outside the windows in which allocations are counted, so the count sees only what the
 * block's own callbacks do.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"
#include "engine/core/host.h"
#include "engine/expr/expr.h"
#include "limber/conformance.h"
#include "limber/extensions.h"
#include "limber/limber.h"

#define TYPE_MIN_SIZE (offsetof(lb_block_type, extension) + sizeof(lb_extension_fn))

/* What setup fixed. Feedthrough is compact: ft[o * n_in + i]. */
typedef struct shape {
    int n_in, n_out;
    int *in_w, *out_w;
    unsigned char *ft;
    int nx, nz, nzc, nmode;
    size_t work;
    lb_sample_time st;
} shape;

/* Checks made per category, for the verbose summary. */
#define N_CATEGORIES 12
typedef struct tally {
    const char *name;
    int checks, failures;
} tally;

typedef struct suite {
    tally tallies[N_CATEGORIES];
    const lb_block_type *t;
    const lb_conformance_options *o;
    lb_conformance_result *r;
    lb_host host;
    int host_refuses; /* expr_compile fails: how init is made to fail */
    char log[512];    /* the first error the block logged since the last clear */
    lb_expr_prog **progs;
    int n_progs, cap_progs;
    lb_param *params;
    lb_value *vals;
    shape sh;
    int n_u, n_y; /* total input and output widths */
    double *ubuf, *ybuf, *x, *dx, *z, *zc;
    int *mode;
    unsigned char *work;
    unsigned char *aux; /* the auxiliary buffer (lb_host.aux_resize) */
    size_t aux_size;
    const double **u;
    double **y;
    lb_block b;
} suite;

/* ---- reporting --------------------------------------------------------------------------- */

static void emit(suite *S, const char *kind, const char *check, const char *msg)
{
    char line[1200];
    snprintf(line, sizeof line, "%s %s: %s%s%s", kind, S->t->name ? S->t->name : "?", check,
             msg[0] ? ": " : "", msg);
    if (S->o->report) {
        S->o->report(S->o->report_user, line);
    } else {
        fprintf(stderr, "%s\n", line);
    }
}

static int check(suite *S, int ok, const char *what, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static int check(suite *S, int ok, const char *what, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    int k = 0;
    while (k < N_CATEGORIES - 1 && S->tallies[k].name && strcmp(S->tallies[k].name, what) != 0) {
        k++;
    }
    S->tallies[k].name = what;
    S->tallies[k].checks++;
    S->r->checks++;
    if (ok) {
        return 1;
    }
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    S->tallies[k].failures++;
    S->r->failures++;
    emit(S, "FAIL", what, msg);
    return 0;
}

static void emit_tallies(suite *S)
{
    for (int k = 0; S->o->verbose && k < N_CATEGORIES && S->tallies[k].name; k++) {
        char msg[64];
        snprintf(msg, sizeof msg, "%d checks, %d failed", S->tallies[k].checks,
                 S->tallies[k].failures);
        emit(S, S->tallies[k].failures ? "FAIL" : "ok", S->tallies[k].name, msg);
    }
}

static void skip(suite *S, const char *what, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void skip(suite *S, const char *what, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    S->r->skipped++;
    emit(S, "SKIP", what, msg);
}

/* ---- the host ---------------------------------------------------------------------------- */

static void host_log(void *data, lb_log_level level, const char *fmt, ...)
{
    suite *S = data;
    va_list ap;
    if (level != LB_LOG_ERROR || S->log[0]) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(S->log, sizeof S->log, fmt, ap);
    va_end(ap);
}

static lb_expr_fn *host_compile(void *data, const char *text, const char *const *vars,
                                const int *widths, int n_vars)
{
    suite *S = data;
    lb_expr_prog *prog;
    char msg[700];
    if (S->host_refuses) {
        host_log(S, LB_LOG_ERROR, "the test host refuses to compile '%s'", text);
        return NULL;
    }
    if (S->n_progs == S->cap_progs) {
        int cap = S->cap_progs ? 2 * S->cap_progs : 8;
        lb_expr_prog **a = realloc(S->progs, (size_t)cap * sizeof *a);
        if (!a) {
            return NULL;
        }
        S->progs = a;
        S->cap_progs = cap;
    }
    /* The engine's compiler; outside a diagram there are no other names than the variables. */
    prog = lb__host_expr_compile(text, vars, widths, n_vars, NULL, NULL, msg, sizeof msg);
    if (!prog) {
        host_log(S, LB_LOG_ERROR, "%s", msg);
        return NULL;
    }
    S->progs[S->n_progs++] = prog;
    return (lb_expr_fn *)prog;
}

/* The engine's noise, for a block at path "conformance" in a run with the default seed 1. */
static double host_randn(void *data, uint64_t stream, uint64_t index)
{
    (void)data;
    return lb__host_randn(1, "conformance", stream, index);
}

static void *host_aux_resize(void *data, size_t bytes)
{
    suite *S = data;
    unsigned char *p = realloc(S->aux, bytes ? bytes : 1);
    if (!p) {
        return NULL;
    }
    if (bytes > S->aux_size) {
        memset(p + S->aux_size, 0, bytes - S->aux_size);
    }
    S->aux = p;
    S->aux_size = bytes;
    S->b.aux = p;
    S->b.aux_size = bytes;
    return p;
}

static void host_init(suite *S)
{
    S->host.struct_size = sizeof S->host;
    S->host.data = S;
    S->host.log = host_log;
    S->host.expr_compile = host_compile;
    S->host.expr_eval = lb__host_expr_eval;
    S->host.randn = host_randn;
    S->host.aux_resize = host_aux_resize;
}

static unsigned long allocs(const suite *S)
{
    return S->o->alloc_count ? S->o->alloc_count(S->o->alloc_user) : 0;
}

/* ---- descriptor -------------------------------------------------------------------------- */

static int is_ident(const char *s)
{
    if (!s || !((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || *s == '_')) {
        return 0;
    }
    for (s++; *s; s++) {
        if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
              *s == '_')) {
            return 0;
        }
    }
    return 1;
}

/* Identifiers joined by single dots. */
static int valid_type_name(const char *s, int *dots)
{
    char part[128];
    *dots = 0;
    while (s) {
        const char *dot = strchr(s, '.');
        size_t n = dot ? (size_t)(dot - s) : strlen(s);
        if (n == 0 || n >= sizeof part) {
            return 0;
        }
        memcpy(part, s, n);
        part[n] = 0;
        if (!is_ident(part)) {
            return 0;
        }
        *dots += dot != NULL;
        s = dot ? dot + 1 : NULL;
    }
    return 1;
}

static void check_ports(suite *S, const lb_port_decl *p, int n, const char *what)
{
    if (n == LB_PORTS_VARIADIC) {
        return;
    }
    if (!check(S, n >= 0 && (n == 0 || p != NULL), "descriptor", "%s: count %d with %s", what, n,
               p ? "declarations" : "no declarations")) {
        return;
    }
    for (int i = 0; i < n; i++) {
        int unique = 1;
        for (int k = 0; k < i && p[i].name; k++) {
            unique &= p[k].name == NULL || strcmp(p[k].name, p[i].name) != 0;
        }
        check(S, is_ident(p[i].name) && unique, "descriptor",
              "%s %d: the name '%s' is not a unique identifier", what, i + 1,
              p[i].name ? p[i].name : "(null)");
    }
}

/* A default must read as a diagram value would: parse and evaluate with no names known. */
static void check_default(suite *S, const lb_param_decl *p)
{
    lb_expr *e = NULL;
    lb_value v = {0, 0, NULL};
    lb_expr_error err = {0, ""};
    lb_status st;
    if (p->kind != LB_PARAM_REAL || !p->default_value || !p->default_value[0]) {
        return;
    }
    st = lb__expr_parse(p->default_value, &e, &err);
    if (st == LB_OK) {
        st = lb__expr_eval(e, NULL, NULL, &v, &err);
    }
    check(S, st == LB_OK, "descriptor", "the default '%s' of parameter '%s' does not evaluate: %s",
          p->default_value, p->name, err.message);
    lb__value_free(&v);
    lb__expr_free(e);
}

/* Returns 0 when the declarations cannot be used to evaluate parameters. */
static int check_params(suite *S)
{
    const lb_block_type *t = S->t;
    int usable = 1;
    if (!check(S, t->n_params >= 0 && (t->n_params == 0 || t->params), "descriptor",
               "parameters: count %d with %s", t->n_params,
               t->params ? "declarations" : "no declarations")) {
        return 0;
    }
    for (int i = 0; i < t->n_params; i++) {
        const lb_param_decl *p = &t->params[i];
        int unique = 1;
        for (int k = 0; k < i && p->name; k++) {
            unique &= t->params[k].name == NULL || strcmp(t->params[k].name, p->name) != 0;
        }
        if (!check(S, is_ident(p->name) && unique, "descriptor",
                   "parameter %d: the name '%s' is not a unique identifier", i + 1,
                   p->name ? p->name : "(null)")) {
            usable &= p->name != NULL;
            continue;
        }
        check(S, p->kind == LB_PARAM_REAL || p->kind == LB_PARAM_STRING, "descriptor",
              "parameter '%s' has an unknown kind %d", p->name, (int)p->kind);
        check_default(S, p);
    }
    return usable;
}

/* Returns 0 when the descriptor cannot be used any further. */
static int check_descriptor(suite *S)
{
    const lb_block_type *t = S->t;
    int dots = 0;
    if (!check(S, t->struct_size >= TYPE_MIN_SIZE, "descriptor",
               "struct_size %zu is less than the %zu bytes of block ABI %d.0", t->struct_size,
               TYPE_MIN_SIZE, LB_ABI_VERSION_MAJOR) ||
        !check(S, LB_ABI_MAJOR(t->abi_version) == LB_ABI_VERSION_MAJOR, "descriptor",
               "built for block ABI %u, this limber has ABI %d",
               (unsigned)LB_ABI_MAJOR(t->abi_version), LB_ABI_VERSION_MAJOR)) {
        return 0;
    }
    if (!check(S, t->name && valid_type_name(t->name, &dots), "descriptor",
               "the name '%s' is not identifiers joined by dots", t->name ? t->name : "(null)")) {
        return 0;
    }
    if (S->o->plugin) {
        check(S, dots > 0, "descriptor", "a plugin type needs a namespace: name it 'namespace.%s'",
              t->name);
    }
    check(S, t->doc && t->doc[0], "descriptor", "no doc string");
    check_ports(S, t->inputs, t->n_inputs, "inputs");
    check_ports(S, t->outputs, t->n_outputs, "outputs");
    if (!check_params(S)) {
        return 0;
    }
    return check(S, t->setup != NULL, "descriptor", "no setup callback");
}

/* ---- parameters -------------------------------------------------------------------------- */

static const lb_ext_example *example_of(const lb_block_type *t)
{
    const lb_ext_example *ex = t->extension ? t->extension(LB_EXT_EXAMPLE) : NULL;
    if (ex && ex->struct_size >= offsetof(lb_ext_example, n_params) + sizeof ex->n_params) {
        return ex;
    }
    return NULL;
}

static const char *pair_value(const char *const *pairs, int n, const char *name)
{
    for (int k = 0; pairs && k < n; k++) {
        if (pairs[2 * k] && strcmp(pairs[2 * k], name) == 0) {
            return pairs[2 * k + 1];
        }
    }
    return NULL;
}

/* Where a value given by name does not name a parameter, it is a mistake of the caller. */
static void check_pair_names(suite *S, const char *const *pairs, int n, const char *from)
{
    for (int k = 0; pairs && k < n; k++) {
        int found = 0;
        for (int i = 0; i < S->t->n_params; i++) {
            found |= pairs[2 * k] && strcmp(pairs[2 * k], S->t->params[i].name) == 0;
        }
        check(S, found, "parameters", "%s names an unknown parameter '%s'", from,
              pairs[2 * k] ? pairs[2 * k] : "(null)");
    }
}

/* Returns 0 when the parameters cannot be evaluated (reported). */
static int eval_params(suite *S)
{
    const lb_block_type *t = S->t;
    const lb_ext_example *ex = example_of(t);
    int n = t->n_params;
    check_pair_names(S, S->o->params, S->o->n_params, "a given value");
    if (ex) {
        check_pair_names(S, ex->params, ex->n_params, "the 'lb.example' extension");
    }
    S->params = calloc((size_t)(n ? n : 1), sizeof *S->params);
    S->vals = calloc((size_t)(n ? n : 1), sizeof *S->vals);
    if (!S->params || !S->vals) {
        return 0;
    }
    for (int i = 0; i < n; i++) {
        const lb_param_decl *pd = &t->params[i];
        const char *text = pair_value(S->o->params, S->o->n_params, pd->name);
        lb_param *p = &S->params[i];
        lb_expr *e = NULL;
        lb_expr_error err = {0, ""};
        lb_status st;
        p->given = text != NULL;
        if (!text && ex) {
            text = pair_value(ex->params, ex->n_params, pd->name);
            p->given = text != NULL;
        }
        if (!text) {
            text = pd->default_value;
        }
        p->kind = pd->kind;
        if (!text) {
            skip(S, "run time",
                 "parameter '%s' is required and has no example value (give one, or implement "
                 "the '%s' extension)",
                 pd->name, LB_EXT_EXAMPLE);
            return 0;
        }
        if (pd->kind == LB_PARAM_STRING) {
            p->str = text;
            continue;
        }
        if (!p->given && !text[0]) {
            continue; /* optional and not given: an empty matrix */
        }
        st = lb__expr_parse(text, &e, &err);
        if (st == LB_OK) {
            st = lb__expr_eval(e, NULL, NULL, &S->vals[i], &err);
        }
        lb__expr_free(e);
        if (!check(S, st == LB_OK, "parameters", "parameter '%s' = '%s' does not evaluate: %s",
                   pd->name, text, err.message)) {
            return 0;
        }
        p->rows = S->vals[i].rows;
        p->cols = S->vals[i].cols;
        p->v = S->vals[i].v;
    }
    return 1;
}

/* ---- setup ------------------------------------------------------------------------------- */

static void shape_free(shape *sh)
{
    free(sh->in_w);
    free(sh->out_w);
    free(sh->ft);
    memset(sh, 0, sizeof *sh);
}

static int shape_equal(const shape *a, const shape *b)
{
    return a->n_in == b->n_in && a->n_out == b->n_out && a->nx == b->nx && a->nz == b->nz &&
           a->nzc == b->nzc && a->nmode == b->nmode && a->work == b->work &&
           a->st.kind == b->st.kind && a->st.period == b->st.period &&
           a->st.offset == b->st.offset &&
           memcmp(a->in_w, b->in_w, (size_t)a->n_in * sizeof(int)) == 0 &&
           memcmp(a->out_w, b->out_w, (size_t)a->n_out * sizeof(int)) == 0 &&
           memcmp(a->ft, b->ft, (size_t)a->n_in * (size_t)a->n_out) == 0;
}

static lb_status copy_shape(const lb_setup *s, shape *out)
{
    out->n_in = s->n_in;
    out->n_out = s->n_out;
    out->in_w = calloc((size_t)s->n_in + 1, sizeof(int));
    out->out_w = calloc((size_t)s->n_out + 1, sizeof(int));
    out->ft = calloc((size_t)s->n_in * (size_t)s->n_out + 1, 1);
    if (!out->in_w || !out->out_w || !out->ft) {
        return LB_ERR_NOMEM;
    }
    memcpy(out->in_w, s->in_width, (size_t)s->n_in * sizeof(int));
    memcpy(out->out_w, s->out_width, (size_t)s->n_out * sizeof(int));
    for (int o = 0; o < s->n_out; o++) {
        for (int i = 0; i < s->n_in; i++) {
            out->ft[o * s->n_in + i] = s->feedthrough[o * s->in_cap + i] ? 1 : 0;
        }
    }
    out->nx = s->n_cstates;
    out->nz = s->n_dstates;
    out->nzc = s->n_zc;
    out->nmode = s->n_modes;
    out->work = s->work_size;
    out->st = s->sample_time;
    return LB_OK;
}

/* One setup call the way the compiler makes it (growing the port arrays when asked). widths
 * NULL is the probe: port counts from the descriptor, every width unknown. */
static lb_status call_setup(suite *S, int final, const shape *prev, shape *out)
{
    const lb_block_type *t = S->t;
    int n_in = prev ? prev->n_in : (t->n_inputs == LB_PORTS_VARIADIC ? 1 : t->n_inputs);
    int n_out = prev ? prev->n_out : (t->n_outputs == LB_PORTS_VARIADIC ? 1 : t->n_outputs);
    lb_setup s;
    lb_status st;
    memset(out, 0, sizeof *out);
    st = lb__setup_call(t, &S->host, S->params, final, n_in, n_out, prev ? prev->in_w : NULL,
                        prev ? prev->out_w : NULL, &s);
    if (st == LB_ERR_USAGE) {
        return LB_ERROR; /* keeps asking for more ports */
    }
    if (st != LB_OK) {
        return st;
    }
    if (s.n_in < 0 || s.n_out < 0) {
        st = LB_ERROR;
        snprintf(S->log, sizeof S->log, "negative port counts %d, %d", s.n_in, s.n_out);
    } else {
        st = copy_shape(&s, out);
    }
    lb__setup_free(&s);
    return st;
}

static int check_shape(suite *S, const shape *sh)
{
    const lb_block_type *t = S->t;
    int ok = 1;
    ok &= check(S,
                (t->n_inputs == LB_PORTS_VARIADIC || sh->n_in == t->n_inputs) &&
                    (t->n_outputs == LB_PORTS_VARIADIC || sh->n_out == t->n_outputs),
                "setup", "port counts %d, %d differ from the descriptor's %d, %d", sh->n_in,
                sh->n_out, t->n_inputs, t->n_outputs);
    ok &= check(S, sh->nx >= 0 && sh->nz >= 0 && sh->nzc >= 0 && sh->nmode >= 0, "setup",
                "negative state counts");
    for (int i = 0; i < sh->n_in; i++) {
        ok &= check(S, sh->in_w[i] > 0, "setup", "input %d has width %d on the final call", i + 1,
                    sh->in_w[i]);
    }
    for (int o = 0; o < sh->n_out; o++) {
        ok &= check(S, sh->out_w[o] > 0, "setup", "output %d has width %d on the final call", o + 1,
                    sh->out_w[o]);
    }
    ok &= check(S, sh->nx == 0 || t->derivatives, "setup",
                "%d continuous states but no derivatives callback", sh->nx);
    ok &= check(S, sh->nzc == 0 || t->zero_crossings, "setup",
                "%d zero-crossing surfaces but no zero_crossings callback", sh->nzc);
    ok &= check(S, sh->st.kind >= LB_SAMPLE_CONTINUOUS && sh->st.kind <= LB_SAMPLE_CONSTANT,
                "setup", "unknown sample-time kind %d", (int)sh->st.kind);
    if (sh->st.kind == LB_SAMPLE_DISCRETE) {
        ok &= check(S, sh->st.period > 0 && sh->st.offset >= 0 && sh->st.offset < sh->st.period,
                    "setup", "discrete sample time with period %g and offset %g", sh->st.period,
                    sh->st.offset);
    }
    return ok;
}

/* Final calls with the inputs the block did not fix given width w; when the block asks for other
 * widths, again with those, as the compiler would. */
static lb_status final_with(suite *S, const shape *probe, int w, shape *fin)
{
    shape cur = *probe;
    lb_status st = LB_OK;
    int own = 0;
    int *widths = malloc((size_t)probe->n_in * sizeof(int) + 1);
    if (!widths) {
        return LB_ERR_NOMEM;
    }
    for (int i = 0; i < probe->n_in; i++) {
        widths[i] = probe->in_w[i] > 0 ? probe->in_w[i] : w;
    }
    cur.in_w = widths;
    for (int round = 0;; round++) {
        st = call_setup(S, 1, &cur, fin);
        if (st != LB_OK || round == 2 ||
            memcmp(fin->in_w, cur.in_w, (size_t)fin->n_in * sizeof(int)) == 0) {
            break;
        }
        if (own) {
            shape_free(&cur);
        } else {
            free(widths);
        }
        cur = *fin;
        own = 1;
    }
    if (own) {
        shape_free(&cur);
    } else {
        free(widths);
    }
    if (st != LB_OK) {
        shape_free(fin);
    }
    return st;
}

/* Inputs of width 1 first; a block that cannot take that (a Demux into several outputs) gets
 * the next width that a driver could have. The first error is the one reported. */
static lb_status final_setup(suite *S, const shape *probe, shape *fin)
{
    static const int widths[] = {1, 2, 3, 4, 6, 12};
    char first[sizeof S->log];
    lb_status st = LB_OK, st0 = LB_OK;
    first[0] = 0;
    for (size_t k = 0; k < sizeof widths / sizeof widths[0]; k++) {
        S->log[0] = 0;
        st = final_with(S, probe, widths[k], fin);
        if (st == LB_OK || st == LB_ERR_NOMEM || probe->n_in == 0) {
            break;
        }
        if (k == 0) {
            st0 = st;
            memcpy(first, S->log, sizeof first);
        }
    }
    if (st != LB_OK && st0 != LB_OK) {
        memcpy(S->log, first, sizeof first);
        st = st0;
    }
    return st;
}

/* Probe, then final calls with every input of width 1 unless the block asks for another (as
 * a connected driver would adapt), then once more to see that setup answers the same. */
static int run_setup(suite *S)
{
    shape probe, fin, again;
    lb_status st;
    int ok = 0;
    S->log[0] = 0;
    st = call_setup(S, 0, NULL, &probe);
    if (!check(S, st == LB_OK, "setup", "the probe call (widths unknown) failed: %s",
               S->log[0] ? S->log : lb_status_str(st))) {
        shape_free(&probe);
        return 0;
    }
    st = final_setup(S, &probe, &fin);
    shape_free(&probe);
    if (!check(S, st == LB_OK, "setup", "the final call failed: %s",
               S->log[0] ? S->log : lb_status_str(st)) ||
        !check_shape(S, &fin)) {
        shape_free(&fin);
        return 0;
    }
    st = call_setup(S, 1, &fin, &again);
    ok = check(S, st == LB_OK && shape_equal(&fin, &again), "setup",
               "a second final call with the same widths gives a different result");
    shape_free(&again);
    S->sh = fin;
    return ok;
}

/* ---- instance buffers -------------------------------------------------------------------- */

/* Distinct values in (0.3, 0.7): inside the domain of nearly any block (a delay, a square
 * root, a table), so a run-time refusal means a fault, not an unlucky input. */
static double input_value(int k)
{
    return 0.3 + 0.4 * fabs(sin(1.3 * (k + 1)));
}

static int alloc_instance(suite *S)
{
    const shape *sh = &S->sh;
    size_t off = 0;
    S->n_u = 0;
    S->n_y = 0;
    for (int i = 0; i < sh->n_in; i++) {
        S->n_u += sh->in_w[i];
    }
    for (int o = 0; o < sh->n_out; o++) {
        S->n_y += sh->out_w[o];
    }
    S->ubuf = calloc((size_t)S->n_u + 1, sizeof(double));
    S->ybuf = calloc((size_t)S->n_y + 1, sizeof(double));
    S->u = calloc((size_t)sh->n_in + 1, sizeof *S->u);
    S->y = calloc((size_t)sh->n_out + 1, sizeof *S->y);
    S->x = calloc((size_t)sh->nx + 1, sizeof(double));
    S->dx = calloc((size_t)sh->nx + 1, sizeof(double));
    S->z = calloc((size_t)sh->nz + 1, sizeof(double));
    S->zc = calloc((size_t)sh->nzc + 1, sizeof(double));
    S->mode = calloc((size_t)sh->nmode + 1, sizeof(int));
    S->work = calloc(sh->work + 1, 1);
    if (!S->ubuf || !S->ybuf || !S->u || !S->y || !S->x || !S->dx || !S->z || !S->zc || !S->mode ||
        !S->work) {
        return 0;
    }
    for (int k = 0; k < S->n_u; k++) {
        S->ubuf[k] = input_value(k);
    }
    for (int i = 0; i < sh->n_in; i++) {
        S->u[i] = S->ubuf + off;
        off += (size_t)sh->in_w[i];
    }
    off = 0;
    for (int o = 0; o < sh->n_out; o++) {
        S->y[o] = S->ybuf + off;
        off += (size_t)sh->out_w[o];
    }
    memset(&S->b, 0, sizeof S->b);
    S->b.struct_size = sizeof S->b;
    S->b.type = S->t;
    S->b.host = &S->host;
    S->b.path = "conformance";
    S->b.params = S->params;
    S->b.n_params = S->t->n_params;
    S->b.n_in = sh->n_in;
    S->b.n_out = sh->n_out;
    S->b.in_width = sh->in_w;
    S->b.out_width = sh->out_w;
    S->b.u = S->u;
    S->b.y = S->y;
    S->b.x = S->x;
    S->b.dx = S->dx;
    S->b.z = S->z;
    S->b.mode = S->mode;
    S->b.zc = S->zc;
    S->b.work = S->work;
    S->b.n_x = sh->nx;
    S->b.n_z = sh->nz;
    S->b.n_zc = sh->nzc;
    S->b.n_mode = sh->nmode;
    S->b.work_size = sh->work;
    S->b.zc_index = -1;
    return 1;
}

static void zero_state(suite *S)
{
    memset(S->x, 0, (size_t)S->sh.nx * sizeof(double));
    memset(S->z, 0, (size_t)S->sh.nz * sizeof(double));
    memset(S->mode, 0, (size_t)S->sh.nmode * sizeof(int));
    memset(S->work, 0, S->sh.work);
    free(S->aux);
    S->aux = NULL;
    S->aux_size = 0;
    S->b.aux = NULL;
    S->b.aux_size = 0;
}

/* A copy of what the pure callbacks must not touch. */
typedef struct snap {
    double *x, *z;
    int *mode;
    unsigned char *work, *aux;
    size_t aux_size;
} snap;

static int snap_take(const suite *S, snap *p)
{
    p->x = malloc((size_t)S->sh.nx * sizeof(double) + 1);
    p->z = malloc((size_t)S->sh.nz * sizeof(double) + 1);
    p->mode = malloc((size_t)S->sh.nmode * sizeof(int) + 1);
    p->work = malloc(S->sh.work + 1);
    p->aux = malloc(S->aux_size + 1);
    p->aux_size = S->aux_size;
    if (!p->x || !p->z || !p->mode || !p->work || !p->aux) {
        return 0;
    }
    if (S->aux_size) {
        memcpy(p->aux, S->aux, S->aux_size);
    }
    memcpy(p->x, S->x, (size_t)S->sh.nx * sizeof(double));
    memcpy(p->z, S->z, (size_t)S->sh.nz * sizeof(double));
    memcpy(p->mode, S->mode, (size_t)S->sh.nmode * sizeof(int));
    memcpy(p->work, S->work, S->sh.work);
    return 1;
}

static void snap_free(snap *p)
{
    free(p->x);
    free(p->z);
    free(p->mode);
    free(p->work);
    free(p->aux);
}

/* Name of the first part of the state that differs from the snapshot, or NULL; restores it. */
static const char *snap_diff(suite *S, const snap *p)
{
    const char *what = NULL;
    if (memcmp(p->x, S->x, (size_t)S->sh.nx * sizeof(double)) != 0) {
        what = "the continuous states x";
    } else if (memcmp(p->z, S->z, (size_t)S->sh.nz * sizeof(double)) != 0) {
        what = "the discrete states z";
    } else if (memcmp(p->mode, S->mode, (size_t)S->sh.nmode * sizeof(int)) != 0) {
        what = "the modes";
    } else if (memcmp(p->work, S->work, S->sh.work) != 0) {
        what = "the work memory";
    } else if (p->aux_size != S->aux_size || S->b.aux != S->aux ||
               (p->aux_size && memcmp(p->aux, S->aux, p->aux_size) != 0)) {
        what = "the auxiliary buffer";
    }
    memcpy(S->x, p->x, (size_t)S->sh.nx * sizeof(double));
    memcpy(S->z, p->z, (size_t)S->sh.nz * sizeof(double));
    memcpy(S->mode, p->mode, (size_t)S->sh.nmode * sizeof(int));
    memcpy(S->work, p->work, S->sh.work);
    if (p->aux_size == S->aux_size && p->aux_size) {
        memcpy(S->aux, p->aux, p->aux_size);
    }
    return what;
}

/* ---- lifecycle --------------------------------------------------------------------------- */

static int run_lifecycle(suite *S)
{
    const lb_block_type *t = S->t;
    lb_status st;
    /* The engine calls terminate for every block whose init it attempted, and an init may fail
     * before touching anything: terminate must cope with zeroed memory. */
    if (t->terminate) {
        t->terminate(&S->b);
        check(S, 1, "lifecycle", "terminate on a zeroed instance");
    }
    if (t->init) {
        S->host_refuses = 1;
        S->log[0] = 0;
        st = t->init(&S->b);
        S->host_refuses = 0;
        if (t->terminate) {
            t->terminate(&S->b);
            check(S, 1, "lifecycle", "terminate after an init that %s",
                  st == LB_OK ? "succeeded without the host" : "failed");
        }
        zero_state(S);
        S->log[0] = 0;
        st = t->init(&S->b);
        if (!check(S, st == LB_OK, "lifecycle", "init with the default parameters failed: %s",
                   S->log[0] ? S->log : lb_status_str(st))) {
            if (t->terminate) {
                t->terminate(&S->b);
            }
            return 0;
        }
    }
    return 1;
}

/* ---- the pure callbacks ------------------------------------------------------------------ */

static int all_finite(const double *v, int n, int *bad)
{
    for (int k = 0; k < n; k++) {
        if (!isfinite(v[k])) {
            *bad = k;
            return 0;
        }
    }
    return 1;
}

static void check_allocs(suite *S, const char *name, unsigned long before, unsigned long after)
{
    if (!S->o->alloc_count) {
        return;
    }
    check(S, after == before, "allocation", "%s made %lu allocations", name, after - before);
}

/* Call a pure callback twice on the same state; its results are out[0..n). */
static void pure_call(suite *S, const char *name, lb_block_fn fn, double *out, int n)
{
    double *first = malloc((size_t)n * sizeof(double) + 1);
    const char *changed;
    unsigned long a0, a1;
    lb_status st1, st2;
    snap p;
    int bad = 0;
    if (!first || !snap_take(S, &p)) {
        free(first);
        snap_free(&p);
        return;
    }
    for (int k = 0; k < n; k++) {
        out[k] = NAN; /* a value the callback does not write shows up as not finite */
    }
    S->log[0] = 0;
    a0 = allocs(S);
    st1 = fn(&S->b);
    memcpy(first, out, (size_t)n * sizeof(double));
    changed = snap_diff(S, &p);
    st2 = fn(&S->b);
    a1 = allocs(S);
    check(S, st1 == LB_OK && st2 == LB_OK, "purity", "%s returned '%s' with the defaults%s%s", name,
          lb_status_str(st1 != LB_OK ? st1 : st2), S->log[0] ? ": " : "", S->log);
    check(S, changed == NULL, "purity", "%s changed %s", name, changed);
    changed = snap_diff(S, &p);
    check(S, changed == NULL && memcmp(first, out, (size_t)n * sizeof(double)) == 0, "purity",
          "%s called twice on the same state gave different results", name);
    check(S, all_finite(first, n, &bad), "finite", "%s value %d is %g", name, bad + 1,
          n > 0 ? first[bad] : 0.0);
    check_allocs(S, name, a0, a1);
    snap_free(&p);
    free(first);
}

/* An output declared independent of an input must not move when only that input moves. */
static void check_feedthrough(suite *S)
{
    const shape *sh = &S->sh;
    double *base = malloc((size_t)S->n_y * sizeof(double) + 1);
    double *saved = malloc((size_t)S->n_u * sizeof(double) + 1);
    if (!base || !saved || !S->t->output) {
        free(base);
        free(saved);
        return;
    }
    S->t->output(&S->b);
    memcpy(base, S->ybuf, (size_t)S->n_y * sizeof(double));
    memcpy(saved, S->ubuf, (size_t)S->n_u * sizeof(double));
    for (int i = 0; i < sh->n_in; i++) {
        double *u = (double *)S->u[i];
        for (int trial = 0; trial < 2; trial++) {
            for (int k = 0; k < sh->in_w[i]; k++) {
                u[k] = trial == 0 ? u[k] + 0.15 : 0.5 * u[k];
            }
            S->t->output(&S->b);
            for (int o = 0; o < sh->n_out; o++) {
                size_t at = (size_t)(S->y[o] - S->ybuf);
                if (sh->ft[o * sh->n_in + i]) {
                    continue;
                }
                check(S, memcmp(S->y[o], base + at, (size_t)sh->out_w[o] * sizeof(double)) == 0,
                      "feedthrough",
                      "output %d changed when input %d changed, but setup declared that it "
                      "does not depend on it directly",
                      o + 1, i + 1);
            }
            memcpy(S->ubuf, saved, (size_t)S->n_u * sizeof(double));
        }
    }
    S->t->output(&S->b);
    free(base);
    free(saved);
}

/* ---- the Jacobian extension -------------------------------------------------------------- */

typedef struct jac {
    double *fx, *fu, *yx, *yu; /* the block's */
    double *dp, *dm, *yp, *ym; /* scratch for differences */
} jac;

static void jac_free(jac *J)
{
    free(J->fx);
    free(J->fu);
    free(J->yx);
    free(J->yu);
    free(J->dp);
    free(J->dm);
    free(J->yp);
    free(J->ym);
}

/* Evaluate derivatives and outputs into d and y (either may be skipped when absent). */
static void eval_fy(suite *S, double *d, double *y)
{
    if (S->sh.nx > 0 && S->t->derivatives) {
        S->t->derivatives(&S->b);
        memcpy(d, S->dx, (size_t)S->sh.nx * sizeof(double));
    }
    if (S->t->output) {
        S->t->output(&S->b);
        memcpy(y, S->ybuf, (size_t)S->n_y * sizeof(double));
    }
}

/* Compare column j of the block's matrices with central differences in variable v. */
static void jac_column(suite *S, jac *J, double *v, int j, int cols, const double *Jf,
                       const double *Jy, const char *wrt)
{
    int n = S->sh.nx, p = S->n_y;
    double v0 = *v, h = 1e-6 * (1.0 + fabs(v0));
    *v = v0 + h;
    eval_fy(S, J->dp, J->yp);
    *v = v0 - h;
    eval_fy(S, J->dm, J->ym);
    *v = v0;
    for (int i = 0; i < n && S->t->derivatives; i++) {
        double fd = (J->dp[i] - J->dm[i]) / (2 * h), ex = Jf[i * cols + j];
        check(S, fabs(fd - ex) <= 1e-5 * (1.0 + fabs(fd)), "extensions",
              "lb.jacobian: d(dx%d)/d(%s%d) is %g, central differences give %g", i + 1, wrt, j + 1,
              ex, fd);
    }
    for (int i = 0; i < p && S->t->output; i++) {
        double fd = (J->yp[i] - J->ym[i]) / (2 * h), ex = Jy[i * cols + j];
        check(S, fabs(fd - ex) <= 1e-5 * (1.0 + fabs(fd)), "extensions",
              "lb.jacobian: d(y%d)/d(%s%d) is %g, central differences give %g", i + 1, wrt, j + 1,
              ex, fd);
    }
}

static void check_jacobian(suite *S, const lb_ext_jacobian *ext)
{
    int n = S->sh.nx, m = S->n_u, p = S->n_y;
    unsigned long a0, a1;
    const char *changed;
    lb_status st;
    jac J;
    snap sp;
    if (!check(S,
               ext->struct_size >= offsetof(lb_ext_jacobian, jacobian) + sizeof ext->jacobian &&
                   ext->jacobian != NULL,
               "extensions", "lb.jacobian: struct_size %zu too small or no jacobian function",
               ext->struct_size)) {
        return;
    }
    J.fx = calloc((size_t)(n * n) + 1, sizeof(double));
    J.fu = calloc((size_t)(n * m) + 1, sizeof(double));
    J.yx = calloc((size_t)(p * n) + 1, sizeof(double));
    J.yu = calloc((size_t)(p * m) + 1, sizeof(double));
    J.dp = calloc((size_t)n + 1, sizeof(double));
    J.dm = calloc((size_t)n + 1, sizeof(double));
    J.yp = calloc((size_t)p + 1, sizeof(double));
    J.ym = calloc((size_t)p + 1, sizeof(double));
    if (!J.fx || !J.fu || !J.yx || !J.yu || !J.dp || !J.dm || !J.yp || !J.ym ||
        !snap_take(S, &sp)) {
        jac_free(&J);
        return;
    }
    a0 = allocs(S);
    st = ext->jacobian(&S->b, J.fx, J.fu, J.yx, J.yu);
    a1 = allocs(S);
    changed = snap_diff(S, &sp);
    check(S, st == LB_OK, "extensions", "lb.jacobian returned '%s'", lb_status_str(st));
    check(S, changed == NULL, "purity", "lb.jacobian changed %s", changed);
    check_allocs(S, "lb.jacobian", a0, a1);
    for (int j = 0; st == LB_OK && j < n; j++) {
        jac_column(S, &J, &S->x[j], j, n, J.fx, J.yx, "x");
    }
    for (int j = 0; st == LB_OK && j < m; j++) {
        jac_column(S, &J, &S->ubuf[j], j, m, J.fu, J.yu, "u");
    }
    snap_diff(S, &sp);
    snap_free(&sp);
    jac_free(&J);
}

/* "lb.output_derivatives" (block.h) must give what output() then derivatives() give. */
static void check_fused(suite *S, const lb_ext_output_derivatives *ext)
{
    double *y = malloc((size_t)S->n_y * sizeof(double) + 1);
    double *d = malloc((size_t)S->sh.nx * sizeof(double) + 1);
    lb_block *one = &S->b;
    unsigned long a0, a1;
    const char *changed;
    lb_status st;
    snap p;
    if (!y || !d || !snap_take(S, &p)) {
        free(y);
        free(d);
        snap_free(&p);
        return;
    }
    eval_fy(S, d, y);
    for (int pass = 0; pass < 2; pass++) {
        int has = pass == 0 ? ext->output_derivatives != NULL
                            : ext->struct_size >= sizeof *ext && ext->output_derivatives_n;
        if (!has) {
            continue;
        }
        memset(S->ybuf, 0, (size_t)S->n_y * sizeof(double));
        memset(S->dx, 0, (size_t)S->sh.nx * sizeof(double));
        a0 = allocs(S);
        st = pass == 0 ? ext->output_derivatives(&S->b) : ext->output_derivatives_n(&one, 1, S->b.t);
        a1 = allocs(S);
        changed = snap_diff(S, &p);
        check(S, st == LB_OK, "extensions", "lb.output_derivatives returned '%s'",
              lb_status_str(st));
        check(S, changed == NULL, "purity", "lb.output_derivatives changed %s", changed);
        check(S,
              memcmp(y, S->ybuf, (size_t)S->n_y * sizeof(double)) == 0 &&
                  (!S->t->derivatives || memcmp(d, S->dx, (size_t)S->sh.nx * sizeof(double)) == 0),
              "extensions", "lb.output_derivatives%s differs from output() then derivatives()",
              pass ? " (the n-block form)" : "");
        check_allocs(S, "lb.output_derivatives", a0, a1);
    }
    snap_free(&p);
    free(y);
    free(d);
}

static void check_extensions(suite *S)
{
    const lb_block_type *t = S->t;
    const lb_ext_jacobian *jx;
    const lb_ext_output_derivatives *fx;
    if (!t->extension) {
        return;
    }
    fx = t->extension(LB_EXT_OUTPUT_DERIVATIVES);
    if (fx &&
        check(S,
              fx->struct_size >= offsetof(lb_ext_output_derivatives, output_derivatives) +
                                     sizeof fx->output_derivatives,
              "extensions", "lb.output_derivatives: struct_size %zu too small", fx->struct_size)) {
        check_fused(S, fx);
    }
    check(S, t->extension("lb.conformance-no-such-interface") == NULL, "extensions",
          "extension() returns non-NULL for a name it cannot know");
    jx = t->extension(LB_EXT_JACOBIAN);
    if (jx) {
        check_jacobian(S, jx);
    }
}

/* ---- update ------------------------------------------------------------------------------ */

static void check_update(suite *S)
{
    unsigned long a0, a1;
    lb_status st;
    int bad = 0;
    if (!S->t->update) {
        return;
    }
    S->log[0] = 0;
    a0 = allocs(S);
    st = S->t->update(&S->b);
    a1 = allocs(S);
    check(S, st == LB_OK, "update", "update returned '%s'%s%s", lb_status_str(st),
          S->log[0] ? ": " : "", S->log);
    check_allocs(S, "update", a0, a1);
    check(S, all_finite(S->z, S->sh.nz, &bad) && all_finite(S->x, S->sh.nx, &bad), "finite",
          "a state is not finite after update");
}

static void run_hot(suite *S)
{
    const lb_block_type *t = S->t;
    if (!S->o->alloc_count) {
        skip(S, "allocation", "no allocation counter was given");
    }
    if (t->output) {
        pure_call(S, "output", t->output, S->ybuf, S->n_y);
    }
    if (S->sh.nx > 0 && t->derivatives) {
        pure_call(S, "derivatives", t->derivatives, S->dx, S->sh.nx);
    }
    if (S->sh.nzc > 0 && t->zero_crossings) {
        pure_call(S, "zero_crossings", t->zero_crossings, S->zc, S->sh.nzc);
    }
    check_feedthrough(S);
    check_extensions(S);
    check_update(S);
}

/* ---- the suite --------------------------------------------------------------------------- */

static void suite_free(suite *S)
{
    for (int i = 0; i < S->n_progs; i++) {
        lb__expr_prog_free(S->progs[i]);
    }
    free(S->progs);
    for (int i = 0; S->vals && i < S->t->n_params; i++) {
        lb__value_free(&S->vals[i]);
    }
    free(S->vals);
    free(S->params);
    shape_free(&S->sh);
    free(S->ubuf);
    free(S->ybuf);
    free(S->u);
    free(S->y);
    free(S->x);
    free(S->dx);
    free(S->z);
    free(S->zc);
    free(S->mode);
    free(S->work);
    free(S->aux);
}

void lb_conformance_options_init(lb_conformance_options *o)
{
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
}

lb_status lb_conformance_run(const lb_block_type *t, const lb_conformance_options *opts,
                             lb_conformance_result *res)
{
    lb_conformance_options defaults;
    lb_conformance_result local;
    lb_status st = LB_OK;
    suite S;
    lb_conformance_options_init(&defaults);
    memset(&S, 0, sizeof S);
    memset(&local, 0, sizeof local);
    S.t = t;
    S.o = opts ? opts : &defaults;
    S.r = &local;
    host_init(&S);
    if (!t) {
        return LB_ERR_USAGE;
    }
    if (check_descriptor(&S) && eval_params(&S) && run_setup(&S)) {
        if (!alloc_instance(&S)) {
            st = LB_ERR_NOMEM;
        } else if (run_lifecycle(&S)) {
            run_hot(&S);
            if (t->terminate) {
                t->terminate(&S.b);
            }
        }
    }
    emit_tallies(&S);
    suite_free(&S);
    if (res) {
        *res = local;
    }
    if (st != LB_OK) {
        return st;
    }
    return local.failures ? LB_ERROR : LB_OK;
}
