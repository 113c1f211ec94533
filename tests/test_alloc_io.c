/*
 * Allocation failures in the readers, the writers and the expression language: for every k the
 * k-th allocation through the context's allocator fails, over loading a diagram (XML and JSON,
 * from a file with src= includes and from a string), writing it back in both formats, dumping
 * it, and parsing, evaluating and compiling expressions. Each attempt must end in LB_OK with the
 * same result as an undisturbed run, or in a clean LB_ERR_NOMEM with no output; every block the
 * allocator handed out is given back (the allocator counts them; ASan/LSan in the debug preset
 * catch the rest: crashes, and leaks of the C library's memory).
 *
 * Expected values are never written here: each is what the same call gives with nothing failed
 * (and the compiled program's value is also checked against one worked out by hand).
 */
#include <stdlib.h>
#include <string.h>

#include "engine/expr/expr.h"
#include "limber/limber.h"
#include "testlib.h"

/* ---- a counting allocator that fails the k-th call ------------------------------------- */

typedef struct failing {
    long calls;   /* malloc and realloc calls so far */
    long fail_at; /* the call that fails (1-based), 0: none */
    int failed;   /* a call was failed since the last arm */
    long live;    /* blocks handed out and not freed */
} failing;

static int should_fail(failing *F)
{
    F->calls++;
    if (F->fail_at != 0 && F->calls == F->fail_at) {
        F->failed = 1;
        return 1;
    }
    return 0;
}

static void *f_malloc(void *user, size_t size)
{
    failing *F = user;
    void *p;
    if (should_fail(F)) {
        return NULL;
    }
    p = malloc(size);
    F->live += p != NULL;
    return p;
}

static void *f_realloc(void *user, void *old, size_t size)
{
    failing *F = user;
    void *p;
    if (should_fail(F)) {
        return NULL;
    }
    p = realloc(old, size);
    F->live += p != NULL && old == NULL;
    return p;
}

static void f_free(void *user, void *p)
{
    failing *F = user;
    if (p != NULL) {
        F->live--;
        free(p);
    }
}

static void arm(failing *F, long k)
{
    F->fail_at = F->calls + k;
    F->failed = 0;
}

static void quiet(void *user, lb_log_level level, const char *message)
{
    (void)user;
    (void)level;
    (void)message;
}

/* ---- diagrams -------------------------------------------------------------------------- */

typedef enum op { OP_LOAD_FILE, OP_LOAD_STRING, OP_WRITE_XML, OP_WRITE_JSON, OP_DUMP } op;

typedef struct job {
    const char *what;
    op kind;
    const char *path; /* OP_LOAD_FILE, and the model the writers start from */
    const char *text; /* OP_LOAD_STRING */
    lb_format fmt;
} job;

static const char xml_text[] =
    "<diagram schema=\"1\" name=\"sweep\">\n"
    "  <simulation stop_time=\"2\" solver=\"rk4\" step=\"0.01\"/>\n"
    "  <parameters><param name=\"k\" value=\"[1 2; 3 4]\"/><param name=\"g\" value=\"k(2,1)*2\"/>"
    "</parameters>\n"
    "  <block name=\"src\" type=\"Constant\"><param name=\"value\" value=\"1\"/></block>\n"
    "  <block name=\"amp\" type=\"Gain\"><param name=\"gain\" value=\"g\"/></block>\n"
    "  <subsystem name=\"inner\">\n"
    "    <parameters><param name=\"h\" value=\"0.5\"/></parameters>\n"
    "    <inport name=\"u\"/><outport name=\"y\"/>\n"
    "    <block name=\"G\" type=\"Gain\"><param name=\"gain\" value=\"h\"/></block>\n"
    "    <connect from=\"u\" to=\"G.u\"/><connect from=\"G.y\" to=\"y\"/>\n"
    "  </subsystem>\n"
    "  <connect from=\"src.y\" to=\"amp.u, inner.u\"/>\n"
    "  <log signal=\"amp.y\" name=\"out\"/><log signal=\"inner.y\"/>\n"
    "</diagram>\n";

static const char json_text[] =
    "{\n"
    "  \"schema\": 1, \"name\": \"sweep\",\n"
    "  \"simulation\": {\"stop_time\": 2, \"solver\": \"rk4\", \"step\": 0.01},\n"
    "  \"parameters\": {\"k\": [[1, 2], [3, 4]], \"g\": \"k(2,1)*2\"},\n"
    "  \"blocks\": {\n"
    "    \"src\": {\"type\": \"Constant\", \"params\": {\"value\": 1}},\n"
    "    \"amp\": {\"type\": \"Gain\", \"params\": {\"gain\": \"g\"}},\n"
    "    \"inner\": {\"type\": \"subsystem\", \"parameters\": {\"h\": 0.5},\n"
    "      \"inports\": [\"u\"], \"outports\": [\"y\"],\n"
    "      \"blocks\": {\"G\": {\"type\": \"Gain\", \"params\": {\"gain\": \"h\"}}},\n"
    "      \"connections\": [{\"from\": \"u\", \"to\": \"G.u\"}, {\"from\": \"G.y\", \"to\": "
    "\"y\"}]}\n"
    "  },\n"
    "  \"connections\": [{\"from\": \"src.y\", \"to\": [\"amp.u\", \"inner.u\"]}],\n"
    "  \"log\": [{\"signal\": \"amp.y\", \"name\": \"out\"}, {\"signal\": \"inner.y\"}]\n"
    "}\n";

/* Run one job on ctx; on LB_OK *result is the model's dump (or the written text), to compare
 * with an undisturbed run. src is the model the writers and the dump start from. */
static lb_status run_job(lb_context *ctx, const job *j, const lb_model *src, char **result)
{
    lb_model *m = NULL;
    lb_diag d;
    lb_status rc;
    *result = NULL;
    lb_diag_clear(&d);
    switch (j->kind) {
    case OP_LOAD_FILE:
        rc = lb_model_load(ctx, j->path, LB_FORMAT_AUTO, &m, &d);
        break;
    case OP_LOAD_STRING:
        rc = lb_model_load_string(ctx, j->text, strlen(j->text), j->fmt, "sweep", &m, &d);
        break;
    case OP_WRITE_XML:
    case OP_WRITE_JSON:
        rc = lb_model_write_string(src, j->kind == OP_WRITE_XML ? LB_FORMAT_XML : LB_FORMAT_JSON,
                                   result, &d);
        CHECK(rc == LB_OK ? *result != NULL : *result == NULL);
        return rc;
    default:
        *result = lb_model_dump(src);
        return *result != NULL ? LB_OK : LB_ERR_NOMEM;
    }
    CHECK(rc == LB_OK ? m != NULL : m == NULL);
    if (rc != LB_OK && d.status != rc) {
        lb_test_fail(__FILE__, __LINE__, "%s: status %d but diag status %d", j->what, (int)rc,
                     (int)d.status);
    }
    if (rc == LB_OK) {
        *result = lb_model_dump(m);
        if (*result == NULL) {
            rc = LB_ERR_NOMEM; /* the dump itself ran out: also a clean failure */
        }
    }
    lb_model_destroy(m);
    return rc;
}

static void sweep_job(const job *j)
{
    failing F = {0, 0, 0, 0};
    lb_allocator a = {f_malloc, f_realloc, f_free, &F};
    lb_context *ctx = lb_context_create(&a);
    lb_model *src = NULL;
    char *want = NULL;
    lb_diag d;
    long k, n_fail = 0;
    lb_status rc;

    CHECK(ctx != NULL);
    if (ctx == NULL) {
        return;
    }
    lb_context_set_logger(ctx, quiet, NULL);
    if (j->path != NULL) {
        CHECK(lb_model_load(ctx, j->path, LB_FORMAT_AUTO, &src, &d) == LB_OK);
    }
    rc = run_job(ctx, j, src, &want);
    CHECK(rc == LB_OK && want != NULL);
    for (k = 1; rc == LB_OK; k++) {
        char *got = NULL;
        long live = F.live;
        arm(&F, k);
        rc = run_job(ctx, j, src, &got);
        F.fail_at = 0;
        if (!F.failed) {
            /* k is past the last allocation: the sweep is complete. */
            CHECK(rc == LB_OK && got != NULL && strcmp(got, want) == 0);
            lb_free(ctx, got);
            break;
        }
        n_fail++;
        if (rc == LB_OK) {
            /* The failure was absorbed (a fallback); the result must still be right. */
            if (got == NULL || strcmp(got, want) != 0) {
                lb_test_fail(__FILE__, __LINE__,
                             "%s: allocation %ld failed and the result "
                             "differs",
                             j->what, k);
            }
        } else if (rc != LB_ERR_NOMEM) {
            lb_test_fail(__FILE__, __LINE__, "%s: allocation %ld failed: status %d, not NOMEM",
                         j->what, k, (int)rc);
        }
        lb_free(ctx, got);
        if (F.live != live) {
            lb_test_fail(__FILE__, __LINE__, "%s: allocation %ld failed: %ld blocks leaked",
                         j->what, k, F.live - live);
        }
        rc = LB_OK;
        if (k > 100000) {
            lb_test_fail(__FILE__, __LINE__, "%s: no end to the allocations", j->what);
            break;
        }
    }
    /* A sweep that never failed anything would prove nothing. (The diagram tree is still made
     * with the C library's allocator by model.c, so loading an XML string reaches the context
     * only for the returned dump.) */
    if (n_fail < 1) {
        lb_test_fail(__FILE__, __LINE__, "%s: only %ld allocations went through the context",
                     j->what, n_fail);
    }
    printf("%-28s %4ld allocations failed one at a time\n", j->what, n_fail);
    lb_free(ctx, want);
    lb_model_destroy(src);
    lb_context_destroy(ctx);
    CHECK(F.live == 0);
}

/* ---- expressions ----------------------------------------------------------------------- */

static const double k_data[] = {1, 2, 3};
static const lb_value k_value = {1, 3, (double *)k_data, NULL};

static int lookup_k(void *user, const char *name, const lb_value **out)
{
    (void)user;
    if (strcmp(name, "K") == 0) {
        *out = &k_value;
        return 1;
    }
    return 0;
}

/* Evaluate text with the allocator a (NULL: libc) into out (a copy, libc, caller frees). */
static lb_status eval_text(const lb_allocator *a, const char *text, lb_value *out)
{
    lb_expr *e = NULL;
    lb_expr_error err;
    lb_value v = {0, 0, NULL, NULL};
    lb_status rc = lb__expr_parse(a, text, &e, &err);
    out->rows = out->cols = 0;
    out->v = NULL;
    out->alloc = NULL;
    if (rc == LB_OK) {
        rc = lb__expr_eval(e, lookup_k, NULL, &v, &err);
    }
    if (rc == LB_OK) {
        rc = lb__value_copy(out, NULL, &v);
    }
    lb__value_free(&v);
    lb__expr_free(e);
    return rc;
}

static int same_value(const lb_value *x, const lb_value *y)
{
    return x->rows == y->rows && x->cols == y->cols &&
           memcmp(x->v, y->v, (size_t)(x->rows * x->cols) * sizeof *x->v) == 0;
}

static void sweep_eval(const char *text)
{
    failing F = {0, 0, 0, 0};
    lb_allocator a = {f_malloc, f_realloc, f_free, &F};
    lb_value want, got;
    long k, n_fail = 0;
    CHECK(eval_text(NULL, text, &want) == LB_OK);
    for (k = 1; k < 100000; k++) {
        lb_status rc;
        arm(&F, k);
        rc = eval_text(&a, text, &got);
        if (!F.failed) {
            CHECK(rc == LB_OK && same_value(&got, &want));
            lb__value_free(&got);
            break;
        }
        n_fail++;
        if (rc == LB_OK ? !same_value(&got, &want) : rc != LB_ERR_NOMEM) {
            lb_test_fail(__FILE__, __LINE__, "'%s': allocation %ld failed: status %d", text, k,
                         (int)rc);
        }
        lb__value_free(&got);
        if (F.live != 0) {
            lb_test_fail(__FILE__, __LINE__, "'%s': allocation %ld failed: %ld blocks leaked", text,
                         k, F.live);
            F.live = 0;
        }
    }
    CHECK(n_fail >= 3);
    printf("%-28.28s %4ld allocations failed one at a time\n", text, n_fail);
    lb__value_free(&want);
}

/* Parse and compile text over u (width 3) and run it at t = 0.5, u = (1, 2, 3). */
static lb_status compile_run(const lb_allocator *a, const char *text, double *y)
{
    static const char *const vars[] = {"u"};
    static const int widths[] = {3};
    static const double u[] = {1, 2, 3};
    lb_expr *e = NULL;
    lb_expr_prog *p = NULL;
    lb_expr_error err;
    lb_status rc = lb__expr_parse(a, text, &e, &err);
    if (rc == LB_OK) {
        rc = lb__expr_compile_scalar(e, vars, widths, 1, lookup_k, NULL, &p, &err);
    }
    if (rc == LB_OK) {
        CHECK(p != NULL);
        *y = lb__expr_prog_eval(p, 0.5, u);
    } else {
        CHECK(p == NULL);
    }
    lb__expr_prog_free(p);
    lb__expr_free(e);
    return rc;
}

static void sweep_compile(const char *text, double want)
{
    failing F = {0, 0, 0, 0};
    lb_allocator a = {f_malloc, f_realloc, f_free, &F};
    long k, n_fail = 0;
    double y = 0.0;
    CHECK(compile_run(NULL, text, &y) == LB_OK);
    CHECK_NEAR(y, want, 1e-12);
    for (k = 1; k < 100000; k++) {
        lb_status rc;
        y = 0.0;
        arm(&F, k);
        rc = compile_run(&a, text, &y);
        if (!F.failed) {
            CHECK(rc == LB_OK);
            CHECK_NEAR(y, want, 1e-12);
            break;
        }
        n_fail++;
        if (rc == LB_OK ? !(y == want || fabs(y - want) <= 1e-12) : rc != LB_ERR_NOMEM) {
            lb_test_fail(__FILE__, __LINE__, "'%s': allocation %ld failed: status %d", text, k,
                         (int)rc);
        }
        if (F.live != 0) {
            lb_test_fail(__FILE__, __LINE__, "'%s': allocation %ld failed: %ld blocks leaked", text,
                         k, F.live);
            F.live = 0;
        }
    }
    CHECK(n_fail >= 3);
    printf("%-28.28s %4ld allocations failed one at a time\n", text, n_fail);
}

int main(void)
{
    static const job jobs[] = {
        {"load io/inc_main.xml", OP_LOAD_FILE, "io/inc_main.xml", NULL, LB_FORMAT_AUTO},
        {"load io/inc_main.json", OP_LOAD_FILE, "io/inc_main.json", NULL, LB_FORMAT_AUTO},
        {"load io/pitch.json", OP_LOAD_FILE, "io/pitch.json", NULL, LB_FORMAT_AUTO},
        {"load string (XML)", OP_LOAD_STRING, NULL, xml_text, LB_FORMAT_XML},
        {"load string (JSON)", OP_LOAD_STRING, NULL, json_text, LB_FORMAT_JSON},
        {"write io/pitch.xml as XML", OP_WRITE_XML, "io/pitch.xml", NULL, LB_FORMAT_AUTO},
        {"write io/pitch.xml as JSON", OP_WRITE_JSON, "io/pitch.xml", NULL, LB_FORMAT_AUTO},
        {"dump io/pitch.xml", OP_DUMP, "io/pitch.xml", NULL, LB_FORMAT_AUTO},
    };
    for (size_t i = 0; i < sizeof jobs / sizeof jobs[0]; i++) {
        sweep_job(&jobs[i]);
    }
    /* Matrix algebra (product, inverse power, transpose, concatenation), indexing, builtins. */
    sweep_eval("[1 2; 3 4]^-2 * [K(1) 5; 6 7]' + K(3) + max(max(zeros(2, 3) + 1))");
    sweep_eval("[eye(3), diag(K)'; ones(1, 6) .* size(K, 2)] ./ 2 - min(K) ^ numel(K)");
    /* A reference computed by hand: sin(2) + 2 * 0.5 + 3 + (1 < 2) = sin(2) + 5. */
    sweep_compile("sin(u(2)) + K(2) * t + max(K) + (u(1) < u(2))", sin(2.0) + 5.0);
    return lb_test_report("test_alloc_io");
}
