/*
 * The block conformance suite (limber/conformance.h): drives one block type outside any diagram,
 * on buffers laid out the way the engine lays them out, and checks the rules of block.h.
 *
 * It plays both the compiler (parameter evaluation with the expression language, setup calls)
 * and the run loop (init, the pure callbacks, update, terminate). Everything it allocates is
 * made outside the windows in which allocations are counted, so the count sees only what the
 * block's own callbacks do.
 *
 * The allocation check counts the allocations a block makes through its host: a call of
 * aux_resize or expr_compile, the host's only services that allocate (log, randn and expr_eval
 * do not). The suite puts counting forwarders in front of the runner's two services. A block
 * that calls malloc itself is not seen: the engine no longer replaces the C library's malloc
 * (that hooked the whole process, every library included), and a hook that is both exact and
 * clean does not exist in glibc since 2.34 removed __malloc_hook. The caller's alloc_count, when
 * given, is added (for example a sanitizer's allocation hook, which sees every malloc).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/engine.h"
#include "engine/core/host.h"
#include "engine/core/runner.h"
#include "engine/expr/expr.h"
#include "limber/conformance.h"
#include "limber/extensions.h"
#include "limber/limber.h"

#define TYPE_MIN_SIZE (offsetof(lb_block_type, extension) + sizeof(lb_extension_fn))

typedef lb_runner_shape shape;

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
    lb_runner R; /* the block, its host, parameters and buffers */
    /* The runner's own allocating services, behind the counting forwarders of R.host. */
    lb_expr_fn *(*inner_compile)(void *data, const char *text, const char *const *vars,
                                 const int *widths, int n_vars);
    void *(*inner_aux_resize)(void *data, size_t bytes);
    unsigned long host_allocs; /* calls of the two since the suite began */
} suite;

/* ---- memory ------------------------------------------------------------------------------ */

/* The suite's own scratch (snapshots, Jacobians, widths), zeroed, from the runner's allocator:
 * the C library's, since the suite runs outside any context. */
static void *scratch(size_t count, size_t size)
{
    if (size != 0 && count > SIZE_MAX / size) {
        return NULL;
    }
    return lb__alloc_with(lb__std_allocator(), count * size);
}

static void scratch_free(void *p)
{
    lb__free_with(lb__std_allocator(), p);
}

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

/* The host's data is the runner, which lives inside the suite. */
static suite *suite_of(void *data)
{
    return (suite *)(void *)((char *)data - offsetof(suite, R));
}

static lb_expr_fn *counting_compile(void *data, const char *text, const char *const *vars,
                                    const int *widths, int n_vars)
{
    suite *S = suite_of(data);
    S->host_allocs++;
    return S->inner_compile(data, text, vars, widths, n_vars);
}

static void *counting_aux_resize(void *data, size_t bytes)
{
    suite *S = suite_of(data);
    S->host_allocs++;
    return S->inner_aux_resize(data, bytes);
}

static void count_host_allocs(suite *S)
{
    S->inner_compile = S->R.host.expr_compile;
    S->inner_aux_resize = S->R.host.aux_resize;
    S->R.host.expr_compile = counting_compile;
    S->R.host.aux_resize = counting_aux_resize;
}

static unsigned long allocs(const suite *S)
{
    return S->host_allocs + (S->o->alloc_count ? S->o->alloc_count(S->o->alloc_user) : 0);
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
    lb_value v = {0, 0, NULL, NULL};
    lb_expr_error err = {0, ""};
    lb_status st;
    if (p->kind != LB_PARAM_REAL || !p->default_value || !p->default_value[0]) {
        return;
    }
    st = lb__expr_parse(NULL, p->default_value, &e, &err);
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
    for (int i = 0; i < n; i++) {
        const lb_param_decl *pd = &t->params[i];
        const char *text = pair_value(S->o->params, S->o->n_params, pd->name);
        int given = text != NULL;
        char msg[256];
        if (!text && ex) {
            text = pair_value(ex->params, ex->n_params, pd->name);
            given = text != NULL;
        }
        if (!text) {
            text = pd->default_value;
        }
        if (!text) {
            skip(S, "run time",
                 "parameter '%s' is required and has no example value (give one, or implement "
                 "the '%s' extension)",
                 pd->name, LB_EXT_EXAMPLE);
            return 0;
        }
        msg[0] = 0;
        if (!check(S, lb__runner_param(&S->R, i, text, given, msg, sizeof msg) == LB_OK,
                   "parameters", "parameter '%s' = '%s' does not evaluate: %s", pd->name, text,
                   msg)) {
            return 0;
        }
    }
    return 1;
}

/* ---- setup ------------------------------------------------------------------------------- */

/* One setup call the way the compiler makes it (growing the port arrays when asked). prev NULL
 * is the probe: port counts from the descriptor, every width unknown. */
static lb_status call_setup(suite *S, int final, const shape *prev, shape *out)
{
    return lb__runner_setup_call(&S->R, final, prev, out);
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
    int *widths = scratch(1, (size_t)probe->n_in * sizeof(int) + 1);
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
            lb__runner_shape_free(&cur);
        } else {
            scratch_free(widths);
        }
        cur = *fin;
        own = 1;
    }
    if (own) {
        lb__runner_shape_free(&cur);
    } else {
        scratch_free(widths);
    }
    if (st != LB_OK) {
        lb__runner_shape_free(fin);
    }
    return st;
}

/* Inputs of width 1 first; a block that cannot take that (a Demux into several outputs) gets
 * the next width that a driver could have. The first error is the one reported. */
static lb_status final_setup(suite *S, const shape *probe, shape *fin)
{
    static const int widths[] = {1, 2, 3, 4, 6, 12};
    char first[sizeof S->R.log];
    lb_status st = LB_OK, st0 = LB_OK;
    first[0] = 0;
    for (size_t k = 0; k < sizeof widths / sizeof widths[0]; k++) {
        S->R.log[0] = 0;
        st = final_with(S, probe, widths[k], fin);
        if (st == LB_OK || st == LB_ERR_NOMEM || probe->n_in == 0) {
            break;
        }
        if (k == 0) {
            st0 = st;
            memcpy(first, S->R.log, sizeof first);
        }
    }
    if (st != LB_OK && st0 != LB_OK) {
        memcpy(S->R.log, first, sizeof first);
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
    S->R.log[0] = 0;
    st = call_setup(S, 0, NULL, &probe);
    if (!check(S, st == LB_OK, "setup", "the probe call (widths unknown) failed: %s",
               S->R.log[0] ? S->R.log : lb_status_str(st))) {
        lb__runner_shape_free(&probe);
        return 0;
    }
    st = final_setup(S, &probe, &fin);
    lb__runner_shape_free(&probe);
    if (!check(S, st == LB_OK, "setup", "the final call failed: %s",
               S->R.log[0] ? S->R.log : lb_status_str(st)) ||
        !check_shape(S, &fin)) {
        lb__runner_shape_free(&fin);
        return 0;
    }
    st = call_setup(S, 1, &fin, &again);
    ok = check(S, st == LB_OK && lb__runner_shape_equal(&fin, &again), "setup",
               "a second final call with the same widths gives a different result");
    lb__runner_shape_free(&again);
    S->R.sh = fin;
    return ok;
}

/* ---- instance buffers -------------------------------------------------------------------- */

/* Distinct values in (0.3, 0.7): inside the domain of nearly any block (a delay, a square
 * root, a table), so a run-time refusal means a fault, not an unlucky input. */
static double input_value(int k)
{
    return 0.3 + 0.4 * fabs(sin(1.3 * (k + 1)));
}

/* The engine's layout for the final shape, the inputs set to input_value. */
static int alloc_instance(suite *S)
{
    if (lb__runner_alloc(&S->R) != LB_OK) {
        return 0;
    }
    for (int k = 0; k < S->R.n_u; k++) {
        S->R.ubuf[k] = input_value(k);
    }
    return 1;
}

static void zero_state(suite *S)
{
    lb__runner_zero(&S->R);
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
    p->x = scratch(1, (size_t)S->R.sh.nx * sizeof(double) + 1);
    p->z = scratch(1, (size_t)S->R.sh.nz * sizeof(double) + 1);
    p->mode = scratch(1, (size_t)S->R.sh.nmode * sizeof(int) + 1);
    p->work = scratch(1, S->R.sh.work + 1);
    p->aux = scratch(1, S->R.aux_size + 1);
    p->aux_size = S->R.aux_size;
    if (!p->x || !p->z || !p->mode || !p->work || !p->aux) {
        return 0;
    }
    if (S->R.aux_size) {
        memcpy(p->aux, S->R.aux, S->R.aux_size);
    }
    memcpy(p->x, S->R.x, (size_t)S->R.sh.nx * sizeof(double));
    memcpy(p->z, S->R.z, (size_t)S->R.sh.nz * sizeof(double));
    memcpy(p->mode, S->R.mode, (size_t)S->R.sh.nmode * sizeof(int));
    memcpy(p->work, S->R.work, S->R.sh.work);
    return 1;
}

static void snap_free(snap *p)
{
    scratch_free(p->x);
    scratch_free(p->z);
    scratch_free(p->mode);
    scratch_free(p->work);
    scratch_free(p->aux);
}

/* Name of the first part of the state that differs from the snapshot, or NULL; restores it. */
static const char *snap_diff(suite *S, const snap *p)
{
    const char *what = NULL;
    if (memcmp(p->x, S->R.x, (size_t)S->R.sh.nx * sizeof(double)) != 0) {
        what = "the continuous states x";
    } else if (memcmp(p->z, S->R.z, (size_t)S->R.sh.nz * sizeof(double)) != 0) {
        what = "the discrete states z";
    } else if (memcmp(p->mode, S->R.mode, (size_t)S->R.sh.nmode * sizeof(int)) != 0) {
        what = "the modes";
    } else if (memcmp(p->work, S->R.work, S->R.sh.work) != 0) {
        what = "the work memory";
    } else if (p->aux_size != S->R.aux_size || S->R.b.aux != S->R.aux ||
               (p->aux_size && memcmp(p->aux, S->R.aux, p->aux_size) != 0)) {
        what = "the auxiliary buffer";
    }
    memcpy(S->R.x, p->x, (size_t)S->R.sh.nx * sizeof(double));
    memcpy(S->R.z, p->z, (size_t)S->R.sh.nz * sizeof(double));
    memcpy(S->R.mode, p->mode, (size_t)S->R.sh.nmode * sizeof(int));
    memcpy(S->R.work, p->work, S->R.sh.work);
    if (p->aux_size == S->R.aux_size && p->aux_size) {
        memcpy(S->R.aux, p->aux, p->aux_size);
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
        t->terminate(&S->R.b);
        check(S, 1, "lifecycle", "terminate on a zeroed instance");
    }
    if (t->init) {
        S->R.host_refuses = 1;
        S->R.log[0] = 0;
        st = t->init(&S->R.b);
        S->R.host_refuses = 0;
        if (t->terminate) {
            t->terminate(&S->R.b);
            check(S, 1, "lifecycle", "terminate after an init that %s",
                  st == LB_OK ? "succeeded without the host" : "failed");
        }
        zero_state(S);
        S->R.log[0] = 0;
        st = t->init(&S->R.b);
        if (!check(S, st == LB_OK, "lifecycle", "init with the default parameters failed: %s",
                   S->R.log[0] ? S->R.log : lb_status_str(st))) {
            if (t->terminate) {
                t->terminate(&S->R.b);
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
    check(S, after == before, "allocation", "%s made %lu allocations", name, after - before);
}

/* Call a pure callback twice on the same state; its results are out[0..n). */
static void pure_call(suite *S, const char *name, lb_block_fn fn, double *out, int n)
{
    double *first = scratch(1, (size_t)n * sizeof(double) + 1);
    const char *changed;
    unsigned long a0, a1;
    lb_status st1, st2;
    snap p;
    int bad = 0;
    if (!first || !snap_take(S, &p)) {
        scratch_free(first);
        snap_free(&p);
        return;
    }
    for (int k = 0; k < n; k++) {
        out[k] = NAN; /* a value the callback does not write shows up as not finite */
    }
    S->R.log[0] = 0;
    a0 = allocs(S);
    st1 = fn(&S->R.b);
    memcpy(first, out, (size_t)n * sizeof(double));
    changed = snap_diff(S, &p);
    st2 = fn(&S->R.b);
    a1 = allocs(S);
    check(S, st1 == LB_OK && st2 == LB_OK, "purity", "%s returned '%s' with the defaults%s%s", name,
          lb_status_str(st1 != LB_OK ? st1 : st2), S->R.log[0] ? ": " : "", S->R.log);
    check(S, changed == NULL, "purity", "%s changed %s", name, changed);
    changed = snap_diff(S, &p);
    check(S, changed == NULL && memcmp(first, out, (size_t)n * sizeof(double)) == 0, "purity",
          "%s called twice on the same state gave different results", name);
    check(S, all_finite(first, n, &bad), "finite", "%s value %d is %g", name, bad + 1,
          n > 0 ? first[bad] : 0.0);
    check_allocs(S, name, a0, a1);
    snap_free(&p);
    scratch_free(first);
}

/* An output declared independent of an input must not move when only that input moves. */
static void check_feedthrough(suite *S)
{
    const shape *sh = &S->R.sh;
    double *base = scratch(1, (size_t)S->R.n_y * sizeof(double) + 1);
    double *saved = scratch(1, (size_t)S->R.n_u * sizeof(double) + 1);
    if (!base || !saved || !S->t->output) {
        scratch_free(base);
        scratch_free(saved);
        return;
    }
    S->t->output(&S->R.b);
    memcpy(base, S->R.ybuf, (size_t)S->R.n_y * sizeof(double));
    memcpy(saved, S->R.ubuf, (size_t)S->R.n_u * sizeof(double));
    for (int i = 0; i < sh->n_in; i++) {
        double *u = (double *)S->R.u[i];
        for (int trial = 0; trial < 2; trial++) {
            for (int k = 0; k < sh->in_w[i]; k++) {
                u[k] = trial == 0 ? u[k] + 0.15 : 0.5 * u[k];
            }
            S->t->output(&S->R.b);
            for (int o = 0; o < sh->n_out; o++) {
                size_t at = (size_t)(S->R.y[o] - S->R.ybuf);
                if (sh->ft[o * sh->n_in + i]) {
                    continue;
                }
                check(S, memcmp(S->R.y[o], base + at, (size_t)sh->out_w[o] * sizeof(double)) == 0,
                      "feedthrough",
                      "output %d changed when input %d changed, but setup declared that it "
                      "does not depend on it directly",
                      o + 1, i + 1);
            }
            memcpy(S->R.ubuf, saved, (size_t)S->R.n_u * sizeof(double));
        }
    }
    S->t->output(&S->R.b);
    scratch_free(base);
    scratch_free(saved);
}

/* ---- the Jacobian extension -------------------------------------------------------------- */

typedef struct jac {
    double *fx, *fu, *yx, *yu; /* the block's */
    double *dp, *dm, *yp, *ym; /* scratch for differences */
} jac;

static void jac_free(jac *J)
{
    scratch_free(J->fx);
    scratch_free(J->fu);
    scratch_free(J->yx);
    scratch_free(J->yu);
    scratch_free(J->dp);
    scratch_free(J->dm);
    scratch_free(J->yp);
    scratch_free(J->ym);
}

/* Evaluate derivatives and outputs into d and y (either may be skipped when absent). */
static void eval_fy(suite *S, double *d, double *y)
{
    if (S->R.sh.nx > 0 && S->t->derivatives) {
        S->t->derivatives(&S->R.b);
        memcpy(d, S->R.dx, (size_t)S->R.sh.nx * sizeof(double));
    }
    if (S->t->output) {
        S->t->output(&S->R.b);
        memcpy(y, S->R.ybuf, (size_t)S->R.n_y * sizeof(double));
    }
}

/* Compare column j of the block's matrices with central differences in variable v. */
static void jac_column(suite *S, jac *J, double *v, int j, int cols, const double *Jf,
                       const double *Jy, const char *wrt)
{
    int n = S->R.sh.nx, p = S->R.n_y;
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
    int n = S->R.sh.nx, m = S->R.n_u, p = S->R.n_y;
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
    J.fx = scratch((size_t)(n * n) + 1, sizeof(double));
    J.fu = scratch((size_t)(n * m) + 1, sizeof(double));
    J.yx = scratch((size_t)(p * n) + 1, sizeof(double));
    J.yu = scratch((size_t)(p * m) + 1, sizeof(double));
    J.dp = scratch((size_t)n + 1, sizeof(double));
    J.dm = scratch((size_t)n + 1, sizeof(double));
    J.yp = scratch((size_t)p + 1, sizeof(double));
    J.ym = scratch((size_t)p + 1, sizeof(double));
    if (!J.fx || !J.fu || !J.yx || !J.yu || !J.dp || !J.dm || !J.yp || !J.ym ||
        !snap_take(S, &sp)) {
        jac_free(&J);
        return;
    }
    a0 = allocs(S);
    st = ext->jacobian(&S->R.b, J.fx, J.fu, J.yx, J.yu);
    a1 = allocs(S);
    changed = snap_diff(S, &sp);
    check(S, st == LB_OK, "extensions", "lb.jacobian returned '%s'", lb_status_str(st));
    check(S, changed == NULL, "purity", "lb.jacobian changed %s", changed);
    check_allocs(S, "lb.jacobian", a0, a1);
    for (int j = 0; st == LB_OK && j < n; j++) {
        jac_column(S, &J, &S->R.x[j], j, n, J.fx, J.yx, "x");
    }
    for (int j = 0; st == LB_OK && j < m; j++) {
        jac_column(S, &J, &S->R.ubuf[j], j, m, J.fu, J.yu, "u");
    }
    snap_diff(S, &sp);
    snap_free(&sp);
    jac_free(&J);
}

/* "lb.output_derivatives" (block.h) must give what output() then derivatives() give. */
static void check_fused(suite *S, const lb_ext_output_derivatives *ext)
{
    double *y = scratch(1, (size_t)S->R.n_y * sizeof(double) + 1);
    double *d = scratch(1, (size_t)S->R.sh.nx * sizeof(double) + 1);
    lb_block *one = &S->R.b;
    unsigned long a0, a1;
    const char *changed;
    lb_status st;
    snap p;
    if (!y || !d || !snap_take(S, &p)) {
        scratch_free(y);
        scratch_free(d);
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
        memset(S->R.ybuf, 0, (size_t)S->R.n_y * sizeof(double));
        memset(S->R.dx, 0, (size_t)S->R.sh.nx * sizeof(double));
        a0 = allocs(S);
        st = pass == 0 ? ext->output_derivatives(&S->R.b)
                       : ext->output_derivatives_n(&one, 1, S->R.b.t);
        a1 = allocs(S);
        changed = snap_diff(S, &p);
        check(S, st == LB_OK, "extensions", "lb.output_derivatives returned '%s'",
              lb_status_str(st));
        check(S, changed == NULL, "purity", "lb.output_derivatives changed %s", changed);
        check(S,
              memcmp(y, S->R.ybuf, (size_t)S->R.n_y * sizeof(double)) == 0 &&
                  (!S->t->derivatives ||
                   memcmp(d, S->R.dx, (size_t)S->R.sh.nx * sizeof(double)) == 0),
              "extensions", "lb.output_derivatives%s differs from output() then derivatives()",
              pass ? " (the n-block form)" : "");
        check_allocs(S, "lb.output_derivatives", a0, a1);
    }
    snap_free(&p);
    scratch_free(y);
    scratch_free(d);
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
    S->R.log[0] = 0;
    a0 = allocs(S);
    st = S->t->update(&S->R.b);
    a1 = allocs(S);
    check(S, st == LB_OK, "update", "update returned '%s'%s%s", lb_status_str(st),
          S->R.log[0] ? ": " : "", S->R.log);
    check_allocs(S, "update", a0, a1);
    check(S, all_finite(S->R.z, S->R.sh.nz, &bad) && all_finite(S->R.x, S->R.sh.nx, &bad), "finite",
          "a state is not finite after update");
}

static void run_hot(suite *S)
{
    const lb_block_type *t = S->t;
    if (t->output) {
        pure_call(S, "output", t->output, S->R.ybuf, S->R.n_y);
    }
    if (S->R.sh.nx > 0 && t->derivatives) {
        pure_call(S, "derivatives", t->derivatives, S->R.dx, S->R.sh.nx);
    }
    if (S->R.sh.nzc > 0 && t->zero_crossings) {
        pure_call(S, "zero_crossings", t->zero_crossings, S->R.zc, S->R.sh.nzc);
    }
    check_feedthrough(S);
    check_extensions(S);
    check_update(S);
}

/* ---- the suite --------------------------------------------------------------------------- */

static void suite_free(suite *S)
{
    lb__runner_free(&S->R);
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
    if (!t) {
        return LB_ERR_USAGE;
    }
    if (lb__runner_begin(&S.R, t, "conformance") != LB_OK) {
        suite_free(&S);
        return LB_ERR_NOMEM;
    }
    count_host_allocs(&S);
    if (check_descriptor(&S) && eval_params(&S) && run_setup(&S)) {
        if (!alloc_instance(&S)) {
            st = LB_ERR_NOMEM;
        } else if (run_lifecycle(&S)) {
            run_hot(&S);
            if (t->terminate) {
                t->terminate(&S.R.b);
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
