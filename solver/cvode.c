/*
 * bdf, bdf-dq, adams and adams-fixed: CVODE with variable-order BDF (stiff) or Adams-Moulton
 * (non-stiff, smooth) formulas.
 *
 * bdf and adams iterate with Newton. When the engine supplies df/dx (lb_ode.jac, assembled from
 * the blocks' own partial derivatives) the iteration matrix comes from it, in a dense, band or
 * sparse (KLU) matrix chosen from its structure (lb__solver_pick_linear); otherwise CVODE forms
 * a dense difference-quotient Jacobian, one rhs evaluation per state. bdf-dq always does the
 * latter (the behaviour before block Jacobians: for comparison, or when a plugin's Jacobian is
 * suspect). Newton keeps adams robust on mildly stiff parts of a flight; adams-fixed uses
 * fixed-point (functional) iteration instead (SUNNonlinSol_FixedPoint, no acceleration): no
 * Jacobian and no linear algebra, cheaper steps, but only steps short against the fastest
 * dynamics converge, so it suits non-stiff runs whose Jacobian is costly.
 * One internal step per call, the stop time keeps steps inside t_limit, CVodeGetDky gives dense
 * output and CVODE's root finding locates zero crossings.
 */
#include "engine/core/size.h"
#include "solver/solver.h"
#include "solver/solver_ops.h"
#include "solver/sun_adapter.h"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Default for settings.max_steps == 0. */
#define DEFAULT_MAX_STEPS 1000000L

/* How a variant iterates. */
typedef enum cv_iter {
    CV_ITER_NEWTON,    /* Newton with the caller's Jacobian when given, else CVODE's DQ one */
    CV_ITER_NEWTON_DQ, /* Newton with CVODE's dense difference-quotient Jacobian */
    CV_ITER_FIXED      /* fixed-point iteration, no Jacobian */
} cv_iter;

typedef struct cv_solver {
    lb__sun_base base; /* first: CVODE's user data points at it, and so at the solver */
    void *mem;
    SUNMatrix A;
    SUNLinearSolver LS;
    SUNNonlinearSolver NLS;  /* fixed-point iteration only */
    lb_linear_solver linsol; /* with a caller's Jacobian: the matrix kind in use */
    double *vals;            /* the pattern's values, scattered into a dense or band A */
    long jac_evals;
} cv_solver;

static const lb__sun_flag cv_flags[] = {
    {CV_TOO_MUCH_WORK, "CV_TOO_MUCH_WORK", "too many internal steps"},
    {CV_TOO_MUCH_ACC, "CV_TOO_MUCH_ACC", "the requested accuracy could not be reached"},
    {CV_ERR_FAILURE, "CV_ERR_FAILURE",
     "the error test failed repeatedly or with the minimum step size"},
    {CV_CONV_FAILURE, "CV_CONV_FAILURE", "the corrector convergence failed repeatedly"},
    {CV_LINIT_FAIL, "CV_LINIT_FAIL", "the linear solver could not be initialized"},
    {CV_LSETUP_FAIL, "CV_LSETUP_FAIL",
     "the linear solver setup failed (singular iteration matrix?)"},
    {CV_LSOLVE_FAIL, "CV_LSOLVE_FAIL", "the linear solve failed"},
    {CV_RHSFUNC_FAIL, "CV_RHSFUNC_FAIL", "the right-hand side failed unrecoverably"},
    {CV_FIRST_RHSFUNC_ERR, "CV_FIRST_RHSFUNC_ERR", "the right-hand side failed at the first call"},
    {CV_REPTD_RHSFUNC_ERR, "CV_REPTD_RHSFUNC_ERR", "the right-hand side kept discarding steps"},
    {CV_UNREC_RHSFUNC_ERR, "CV_UNREC_RHSFUNC_ERR",
     "the right-hand side discarded a step that could not be retried"},
    {CV_RTFUNC_FAIL, "CV_RTFUNC_FAIL", "a root function failed"},
    {CV_NLS_INIT_FAIL, "CV_NLS_INIT_FAIL", "the nonlinear solver could not be initialized"},
    {CV_NLS_SETUP_FAIL, "CV_NLS_SETUP_FAIL", "the nonlinear solver setup failed"},
    {CV_NLS_FAIL, "CV_NLS_FAIL", "the nonlinear solver failed"},
    {CV_MEM_FAIL, "CV_MEM_FAIL", "out of memory"},
    {CV_MEM_NULL, "CV_MEM_NULL", "no solver memory"},
    {CV_ILL_INPUT, "CV_ILL_INPUT", "an input was illegal"},
    {CV_NO_MALLOC, "CV_NO_MALLOC", "the solver was not allocated"},
    {CV_BAD_K, "CV_BAD_K", "bad derivative order for dense output"},
    {CV_BAD_T, "CV_BAD_T", "time outside the last step for dense output"},
    {CV_BAD_DKY, "CV_BAD_DKY", "no dense output vector"},
    {CV_TOO_CLOSE, "CV_TOO_CLOSE", "the stop time is too close to the current time"},
    {CV_VECTOROP_ERR, "CV_VECTOROP_ERR", "a vector operation failed"},
    {0, NULL, NULL},
};

static cv_solver *cv_of(lb_solver *s)
{
    return (cv_solver *)s;
}

static const cv_solver *cv_of_const(const lb_solver *s)
{
    return (const cv_solver *)s;
}

/* df/dx from the caller, written into the matrix CVODE hands over (the kind cv_set_iteration
 * made). The pattern's diagonal is always present, so CVODE's I - gamma J keeps a sparse
 * matrix's structure and KLU reuses its symbolic factorization. */
static int cv_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *data, N_Vector tmp1,
                  N_Vector tmp2, N_Vector tmp3)
{
    cv_solver *c = data;
    const lb_jac_pattern *p = c->base.ode.jac_pattern;
    double *vals = c->linsol == LB_LINSOL_SPARSE ? SUNSparseMatrix_Data(J) : c->vals;
    int rc;
    (void)fy;
    (void)tmp1;
    (void)tmp2;
    (void)tmp3;
    c->jac_evals++;
    if (c->linsol == LB_LINSOL_SPARSE) {
        sunindextype *rp = SUNSparseMatrix_IndexPointers(J), *ci = SUNSparseMatrix_IndexValues(J);
        for (int i = 0; i <= p->n; i++) {
            rp[i] = p->row_ptr[i];
        }
        for (int k = 0; k < p->nnz; k++) {
            ci[k] = p->col[k];
        }
    }
    rc = c->base.ode.jac(c->base.ode.user, t, N_VGetArrayPointer(y), vals);
    if (rc != 0 || c->linsol == LB_LINSOL_SPARSE) {
        return rc;
    }
    SUNMatZero(J);
    for (int i = 0; i < p->n; i++) {
        for (int k = p->row_ptr[i]; k < p->row_ptr[i + 1]; k++) {
            if (c->linsol == LB_LINSOL_BAND) {
                SM_ELEMENT_B(J, i, p->col[k]) = vals[k];
            } else {
                SM_ELEMENT_D(J, i, p->col[k]) = vals[k];
            }
        }
    }
    return 0;
}

/* The pattern must describe the ODE: n rows, ascending columns in range, every diagonal. */
static int pattern_ok(const lb_jac_pattern *p, int n)
{
    if (p == NULL || p->n != n || p->row_ptr == NULL || p->col == NULL || p->row_ptr[0] != 0 ||
        p->row_ptr[n] != p->nnz) {
        return 0;
    }
    for (int i = 0; i < n; i++) {
        int diag = 0;
        for (int k = p->row_ptr[i]; k < p->row_ptr[i + 1]; k++) {
            if (p->col[k] < 0 || p->col[k] >= n ||
                (k > p->row_ptr[i] && p->col[k] <= p->col[k - 1])) {
                return 0;
            }
            diag |= p->col[k] == i;
        }
        if (!diag) {
            return 0;
        }
    }
    return 1;
}

/* Below this many states dense LU is as cheap as anything and has no setup of its own. */
#define DENSE_BELOW 16

lb_linear_solver lb__solver_pick_linear(const lb_jac_pattern *p, int *ml, int *mu)
{
    long lo = 0, up = 0, n = p->n;
    for (int i = 0; i < p->n; i++) {
        for (int k = p->row_ptr[i]; k < p->row_ptr[i + 1]; k++) {
            lo = i - p->col[k] > lo ? i - p->col[k] : lo;
            up = p->col[k] - i > up ? p->col[k] - i : up;
        }
    }
    *ml = (int)lo;
    *mu = (int)up;
    if (n < DENSE_BELOW) {
        return LB_LINSOL_DENSE;
    }
    /* Band LU with pivoting stores 2 ml + mu + 1 entries per column and costs about
     * n ml (ml + mu) flops: it wins clearly once that band is a quarter of the matrix. */
    if (4 * (2 * lo + up + 1) <= n) {
        return LB_LINSOL_BAND;
    }
    /* Otherwise KLU when at most a tenth of the entries can be non-zero (its fill-reducing
     * ordering finds structure a band cannot: blocks, arrows, permuted chains). */
    if (10L * p->nnz <= n * n) {
        return LB_LINSOL_SPARSE;
    }
    return LB_LINSOL_DENSE;
}

/* The nonlinear iteration and, for Newton, the matrix and linear solver. */
static int cv_set_iteration(cv_solver *c, const lb_solver_settings *set, cv_iter iter)
{
    lb__sun_base *b = &c->base;
    sunindextype n = b->n_sun;
    int use_jac = iter == CV_ITER_NEWTON && b->ode.jac != NULL && b->ode.n > 0;
    int ml = 0, mu = 0;
    if (iter == CV_ITER_FIXED) {
        c->NLS = SUNNonlinSol_FixedPoint(b->y, 0, b->ctx);
        return c->NLS != NULL ? CVodeSetNonlinearSolver(c->mem, c->NLS) : CV_MEM_FAIL;
    }
    c->linsol = LB_LINSOL_DENSE;
    if (use_jac) {
        if (!pattern_ok(b->ode.jac_pattern, b->ode.n)) {
            snprintf(b->sun_msg, sizeof b->sun_msg,
                     "the Jacobian's structure is malformed (each row needs ascending columns "
                     "in range and its diagonal)");
            return CV_ILL_INPUT;
        }
        c->linsol = lb__solver_pick_linear(b->ode.jac_pattern, &ml, &mu);
        if (set->linear_solver != LB_LINSOL_AUTO) {
            c->linsol = set->linear_solver;
        }
        c->vals =
            lb__solver_alloc(&b->alloc, ((size_t)b->ode.jac_pattern->nnz + 1) * sizeof *c->vals);
        if (c->vals == NULL) {
            return CV_MEM_FAIL;
        }
    }
    switch (c->linsol) {
    case LB_LINSOL_BAND:
        c->A = SUNBandMatrix(n, mu, ml, b->ctx);
        c->LS = c->A != NULL ? SUNLinSol_Band(b->y, c->A, b->ctx) : NULL;
        break;
    case LB_LINSOL_SPARSE:
        c->A = SUNSparseMatrix(n, n, b->ode.jac_pattern->nnz, CSR_MAT, b->ctx);
        c->LS = c->A != NULL ? SUNLinSol_KLU(b->y, c->A, b->ctx) : NULL;
        break;
    default:
        c->A = SUNDenseMatrix(n, n, b->ctx);
        c->LS = c->A != NULL ? SUNLinSol_Dense(b->y, c->A, b->ctx) : NULL;
        break;
    }
    if (c->LS == NULL) {
        return CV_MEM_FAIL;
    }
    {
        int rc = CVodeSetLinearSolver(c->mem, c->LS, c->A);
        if (rc == CV_SUCCESS && use_jac) {
            rc = CVodeSetJacFn(c->mem, cv_jac);
        }
        return rc;
    }
}

/* Options set once after CVodeInit; CVodeReInit keeps them. */
static int cv_configure(cv_solver *c, const lb_solver_settings *set, cv_iter iter)
{
    lb__sun_base *b = &c->base;
    void *m = c->mem;
    int rc = CVodeSetUserData(m, b);
    if (rc == CV_SUCCESS) {
        rc = CVodeSStolerances(m, b->rtol, b->atol);
    }
    if (rc == CV_SUCCESS) {
        rc = cv_set_iteration(c, set, iter);
    }
    if (rc == CV_SUCCESS) {
        rc = CVodeSetMaxNumSteps(m, set->max_steps > 0 ? set->max_steps : DEFAULT_MAX_STEPS);
    }
    if (rc == CV_SUCCESS && set->max_step > 0.0) {
        rc = CVodeSetMaxStep(m, set->max_step);
    }
    if (rc == CV_SUCCESS && set->h > 0.0) {
        rc = CVodeSetInitStep(m, set->h);
    }
    if (rc == CV_SUCCESS && b->ode.n_roots > 0) {
        rc = CVodeRootInit(m, b->ode.n_roots, lb__sun_roots);
        if (rc == CV_SUCCESS) {
            rc = CVodeSetNoInactiveRootWarn(m);
        }
    }
    return rc;
}

static void cv_destroy(lb_solver *s)
{
    cv_solver *c = cv_of(s);
    lb_allocator al;
    if (c == NULL) {
        return;
    }
    al = c->base.alloc;
    if (c->mem != NULL) {
        CVodeFree(&c->mem);
    }
    if (c->LS != NULL) {
        SUNLinSolFree(c->LS);
    }
    if (c->A != NULL) {
        SUNMatDestroy(c->A);
    }
    if (c->NLS != NULL) {
        SUNNonlinSolFree(c->NLS);
    }
    lb__solver_free(&al, c->vals);
    lb__sun_base_free(&c->base);
    lb__solver_free(&al, c);
}

static lb_solver *cv_create(int lmm, cv_iter iter, const char *name, const lb_ode *ode,
                            const lb_solver_settings *set, double t0, const double *x0, char *msg,
                            size_t msg_size)
{
    lb_allocator al = lb__solver_allocator(set ? set->alloc : NULL);
    cv_solver *c = lb__solver_alloc(&al, sizeof *c);
    int rc;
    if (c == NULL) {
        snprintf(msg, msg_size, "%s: out of memory", name);
        return NULL;
    }
    if (lb__sun_base_init(&c->base, name, "CVODE", ode, set, t0, x0, msg, msg_size) != 0) {
        lb__solver_free(&al, c);
        return NULL;
    }
    if (c->base.jump) {
        return (lb_solver *)c;
    }
    c->mem = CVodeCreate(lmm, c->base.ctx);
    if (c->mem == NULL) {
        snprintf(msg, msg_size, "%s: CVodeCreate failed (out of memory?)", name);
        goto fail;
    }
    /* The handler goes first so that no later setup error reaches stderr. */
    rc = CVodeSetErrHandlerFn(c->mem, lb__sun_error, &c->base);
    if (rc == CV_SUCCESS) {
        rc = CVodeInit(c->mem, lb__sun_rhs, t0, c->base.y);
    }
    if (rc == CV_SUCCESS) {
        rc = cv_configure(c, set, iter);
    }
    if (rc != CV_SUCCESS) {
        lb__sun_fail(&c->base, cv_flags, rc, t0);
        snprintf(msg, msg_size, "%s: setup: %s", name, c->base.msg);
        goto fail;
    }
    return (lb_solver *)c;

fail:
    cv_destroy((lb_solver *)c);
    return NULL;
}

static lb_solver *bdf_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                             const double *x0, char *msg, size_t msg_size)
{
    return cv_create(CV_BDF, CV_ITER_NEWTON, "bdf", ode, set, t0, x0, msg, msg_size);
}

static lb_solver *bdf_dq_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                                const double *x0, char *msg, size_t msg_size)
{
    return cv_create(CV_BDF, CV_ITER_NEWTON_DQ, "bdf-dq", ode, set, t0, x0, msg, msg_size);
}

static lb_solver *adams_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                               const double *x0, char *msg, size_t msg_size)
{
    return cv_create(CV_ADAMS, CV_ITER_NEWTON, "adams", ode, set, t0, x0, msg, msg_size);
}

static lb_solver *adams_fixed_create(const lb_ode *ode, const lb_solver_settings *set, double t0,
                                     const double *x0, char *msg, size_t msg_size)
{
    return cv_create(CV_ADAMS, CV_ITER_FIXED, "adams-fixed", ode, set, t0, x0, msg, msg_size);
}

static int cv_reset(lb_solver *s, double t, const double *x);

/* After a root SUNDIALS has already integrated past it. A t_limit behind that internal time
 * cannot become a stop time, so restart at the root, which is on the trajectory: only the work
 * of the rest of that step is lost. */
static int cv_catch_up(cv_solver *c, double t_limit)
{
    lb__sun_base *b = &c->base;
    double t_internal = b->t;
    if (!b->after_root) {
        return 0;
    }
    b->after_root = 0;
    CVodeGetCurrentTime(c->mem, &t_internal);
    if (t_limit >= t_internal) {
        return 0;
    }
    return cv_reset((lb_solver *)c, b->t, b->x);
}

static lb_step_result cv_step(lb_solver *s, double t_limit, double *t_out)
{
    cv_solver *c = cv_of(s);
    lb__sun_base *b = &c->base;
    double tret = b->t;
    int rc;

    if (lb__sun_check_limit(b, t_limit) != 0) {
        return LB_STEP_FAIL;
    }
    if (b->jump) {
        return lb__sun_jump(b, t_limit, t_out);
    }
    if (cv_catch_up(c, t_limit) != 0) {
        return LB_STEP_FAIL;
    }
    b->sun_msg[0] = '\0';
    rc = CVodeSetStopTime(c->mem, t_limit);
    if (rc == CV_SUCCESS) {
        rc = CVode(c->mem, t_limit, b->y, &tret, CV_ONE_STEP);
    }
    if (rc < 0) {
        lb__sun_fail(b, cv_flags, rc, tret);
        return LB_STEP_FAIL;
    }
    lb__sun_advanced(b, rc == CV_TSTOP_RETURN ? t_limit : tret);
    *t_out = b->t;
    if (rc == CV_ROOT_RETURN) {
        b->after_root = 1;
        CVodeGetRootInfo(c->mem, b->root_flags);
        return LB_STEP_ROOT;
    }
    return LB_STEP_OK;
}

static const double *cv_state(lb_solver *s)
{
    return cv_of(s)->base.x;
}

static int cv_dense(lb_solver *s, double t, double *x)
{
    cv_solver *c = cv_of(s);
    lb__sun_base *b = &c->base;
    int rc = lb__sun_dense_check(b, t, x);
    if (rc != 0) {
        return rc < 0 ? -1 : 0;
    }
    N_VSetArrayPointer(x, b->dky);
    rc = CVodeGetDky(c->mem, t, 0, b->dky);
    if (rc != CV_SUCCESS) {
        lb__sun_fail(b, cv_flags, rc, t);
        return -1;
    }
    return 0;
}

static int cv_reset(lb_solver *s, double t, const double *x)
{
    cv_solver *c = cv_of(s);
    lb__sun_base *b = &c->base;
    long steps = 0, fails = 0;
    int rc;
    lb__sun_set_state(b, t, x);
    if (b->jump) {
        return 0;
    }
    /* ReInit zeroes CVODE's counters; keep the totals. */
    CVodeGetNumSteps(c->mem, &steps);
    CVodeGetNumErrTestFails(c->mem, &fails);
    b->steps_before += steps;
    b->rejected_before += fails;
    b->sun_msg[0] = '\0';
    rc = CVodeReInit(c->mem, t, b->y);
    if (rc != CV_SUCCESS) {
        lb__sun_fail(b, cv_flags, rc, t);
        return -1;
    }
    return 0;
}

static void cv_roots_found(lb_solver *s, int *flags)
{
    lb__sun_roots_copy(&cv_of(s)->base, flags);
}

static void cv_stats(const lb_solver *s, lb_solver_stats *out)
{
    const cv_solver *c = cv_of_const(s);
    long steps = 0, fails = 0;
    if (c->mem != NULL) {
        CVodeGetNumSteps(c->mem, &steps);
        CVodeGetNumErrTestFails(c->mem, &fails);
    }
    out->steps = c->base.steps_before + steps;
    out->rejected = c->base.rejected_before + fails;
    out->rhs_evals = c->base.rhs_evals; /* includes difference-quotient Jacobian columns */
    out->root_evals = c->base.root_evals;
    out->jac_evals = c->jac_evals;
}

static const char *cv_message(const lb_solver *s)
{
    return cv_of_const(s)->base.msg;
}

/* ---- memory, predicted before create ------------------------------------------------------- */

/* The matrix A and CVLS's saved Jacobian (a clone of A) of the kind linsol, with the pivots of
 * the dense and band LU; KLU's factors are counted as one more copy of the pattern, the least
 * they take (their fill-in depends on the ordering KLU finds). */
static void cv_matrix_memory(size_t n, const lb_jac_pattern *jac, lb_linear_solver linsol,
                             lb_solver_memory *out)
{
    size_t before = out->bytes, nnz = jac ? (size_t)jac->nnz : n, nn = 0;
    int ml = 0, mu = 0;
    if (jac && linsol == LB_LINSOL_AUTO) {
        linsol = lb__solver_pick_linear(jac, &ml, &mu);
    } else if (jac) {
        (void)lb__solver_pick_linear(jac, &ml, &mu);
    }
    switch (linsol) {
    case LB_LINSOL_BAND: {
        /* SUNBandMatrix: a storage upper bandwidth of min(n - 1, mu + ml) for the LU's fill. */
        size_t smu = (size_t)mu + (size_t)ml < n - 1 ? (size_t)mu + (size_t)ml : n - 1;
        lb__solver_memory_add(out, 2 * n, (smu + (size_t)ml + 1) * sizeof(double));
        lb__solver_memory_add(out, 2 * n, sizeof(double *));
        lb__solver_memory_add(out, n, sizeof(sunindextype));
        out->matrix = "band";
        break;
    }
    case LB_LINSOL_SPARSE:
        lb__solver_memory_add(out, 3 * nnz, sizeof(double) + sizeof(sunindextype));
        lb__solver_memory_add(out, 2 * (n + 1), sizeof(sunindextype));
        out->matrix = "sparse (KLU)";
        break;
    default:
        lb__solver_memory_add(out, lb__size_mul(n, n, &nn) == 0 ? nn : SIZE_MAX, sizeof(double));
        lb__solver_memory_add(out, nn, sizeof(double));
        lb__solver_memory_add(out, 2 * n, sizeof(double *));
        lb__solver_memory_add(out, n, sizeof(sunindextype));
        out->matrix = "dense";
        break;
    }
    out->matrix_bytes = out->bytes == SIZE_MAX ? SIZE_MAX : out->bytes - before;
}

/* CVODE 6.4's vectors (cvAllocVectors: ewt, acor, tempv, ftemp, vtemp1-3 and the Nordsieck
 * array zn[0..qmax]), its root finding's three values and three flags per function, the
 * nonlinear solver's vectors (Newton: delta, with CVLS's ytemp and x; fixed point without
 * acceleration: yprev, gy, delta) and the matrices; and the adapter's own copies. */
static void cv_memory(int qmax, cv_iter iter, size_t n, size_t n_roots, const lb_jac_pattern *jac,
                      lb_linear_solver linsol, lb_solver_memory *out)
{
    size_t n_sun = n > 0 ? n : 1;
    memset(out, 0, sizeof *out);
    lb__solver_memory_add(out, sizeof(cv_solver), 1);
    lb__solver_memory_add(out, n_sun, sizeof(double));
    lb__solver_memory_add(out, n_roots > 0 ? n_roots : 1, sizeof(int));
    if (n == 0 && n_roots == 0) {
        return; /* nothing to integrate: no SUNDIALS objects (lb__sun_base.jump) */
    }
    lb__solver_memory_add(out, (size_t)(7 + qmax + 1), n_sun * sizeof(double));
    lb__solver_memory_add(out, 3 * n_roots, sizeof(double) + sizeof(int));
    if (iter == CV_ITER_FIXED) {
        lb__solver_memory_add(out, 3, n_sun * sizeof(double));
        return;
    }
    lb__solver_memory_add(out, 3, n_sun * sizeof(double));
    if (iter == CV_ITER_NEWTON && n > 0 && jac) {
        lb__solver_memory_add(out, (size_t)jac->nnz + 1, sizeof(double)); /* c->vals */
        cv_matrix_memory(n_sun, jac, linsol, out);
        return;
    }
    cv_matrix_memory(n_sun, NULL, LB_LINSOL_DENSE, out); /* CVODE's difference quotients */
}

static void bdf_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac, lb_linear_solver linsol,
                       lb_solver_memory *out)
{
    cv_memory(5, CV_ITER_NEWTON, n, n_roots, jac, linsol, out);
}

static void bdf_dq_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac,
                          lb_linear_solver linsol, lb_solver_memory *out)
{
    cv_memory(5, CV_ITER_NEWTON_DQ, n, n_roots, jac, linsol, out);
}

static void adams_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac,
                         lb_linear_solver linsol, lb_solver_memory *out)
{
    cv_memory(12, CV_ITER_NEWTON, n, n_roots, jac, linsol, out);
}

static void adams_fixed_memory(size_t n, size_t n_roots, const lb_jac_pattern *jac,
                               lb_linear_solver linsol, lb_solver_memory *out)
{
    cv_memory(12, CV_ITER_FIXED, n, n_roots, jac, linsol, out);
}

#define CV_OPS(create_fn, memory_fn, solver_name, jac)                                             \
    {                                                                                              \
        .name = solver_name, .variable_step = 1, .wants_jacobian = jac, .create = create_fn,       \
        .step = cv_step, .state = cv_state, .dense = cv_dense, .reset = cv_reset,                  \
        .roots_found = cv_roots_found, .stats = cv_stats, .message = cv_message,                   \
        .destroy = cv_destroy, .memory = memory_fn,                                                \
    }

const lb_solver_ops lb__solver_bdf = CV_OPS(bdf_create, bdf_memory, "bdf", 1);
const lb_solver_ops lb__solver_bdf_dq = CV_OPS(bdf_dq_create, bdf_dq_memory, "bdf-dq", 0);
const lb_solver_ops lb__solver_adams = CV_OPS(adams_create, adams_memory, "adams", 1);
const lb_solver_ops lb__solver_adams_fixed =
    CV_OPS(adams_fixed_create, adams_fixed_memory, "adams-fixed", 0);
