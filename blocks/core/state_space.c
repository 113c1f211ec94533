/* StateSpace: x' = A x + B u, y = C x + D u. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <string.h>

enum { P_A = 0, P_B, P_C, P_D, P_X0 };

/* Work memory: the dimensions (found once at init, not per call) and, when A is sparse enough
 * for it to pay, A in compressed rows: row_ptr[n + 1], then col[nnz], then val[nnz]. */
typedef struct ss_work {
    lb__core_ss_dims d;
    int sparse, nnz;
} ss_work;

/* A compressed row costs an index and a gathered x per nonzero, about twice a dense element
 * with several accumulators: sparse pays below about half full; a quarter leaves a margin. */
static int ss_nnz(const lb_param *A)
{
    int nnz = 0;
    for (int i = 0; i < lb__core_numel(A); i++) {
        nnz += A->v[i] != 0.0;
    }
    return nnz;
}

static int ss_use_sparse(int n, int nnz)
{
    return n >= 8 && 4 * (size_t)nnz <= (size_t)n * (size_t)n;
}

static size_t ss_work_size(int n, int nnz, int sparse)
{
    size_t bytes = sizeof(ss_work);
    if (sparse) {
        bytes += (size_t)(n + 1 + nnz) * sizeof(int);
        bytes = (bytes + sizeof(double) - 1) / sizeof(double) * sizeof(double);
        bytes += (size_t)nnz * sizeof(double);
    }
    return bytes;
}

static int *ss_row_ptr(ss_work *w)
{
    return (int *)(w + 1);
}

static double *ss_val(ss_work *w)
{
    size_t off = sizeof(ss_work) + (size_t)(w->d.n + 1 + w->nnz) * sizeof(int);
    off = (off + sizeof(double) - 1) / sizeof(double) * sizeof(double);
    return (double *)((unsigned char *)w + off);
}

static lb_status state_space_setup(lb_setup *s)
{
    lb__core_ss_dims d;
    int nnz;
    if (lb__core_ss_setup(s, 0) != LB_OK) {
        return LB_ERROR;
    }
    d = lb__core_ss_dims_of(s->params);
    nnz = ss_nnz(&s->params[P_A]);
    s->work_size = ss_work_size(d.n, nnz, ss_use_sparse(d.n, nnz));
    return LB_OK;
}

static lb_status state_space_init(lb_block *b)
{
    ss_work *w = b->work;
    const lb_param *A = &b->params[P_A];
    if (!b->restoring) {
        for (int i = 0; i < b->n_x; i++) {
            b->x[i] = lb__core_bcast(&b->params[P_X0], i);
        }
    }
    w->d = lb__core_ss_dims_of(b->params);
    w->nnz = ss_nnz(A);
    w->sparse = ss_use_sparse(w->d.n, w->nnz);
    if (w->sparse) {
        int *row = ss_row_ptr(w), *col = row + w->d.n + 1, k = 0;
        double *val = ss_val(w);
        for (int i = 0; i < w->d.n; i++) {
            row[i] = k;
            for (int j = 0; j < w->d.n; j++) {
                double a = A->v[(size_t)i * (size_t)w->d.n + (size_t)j];
                if (a != 0.0) {
                    col[k] = j;
                    val[k++] = a;
                }
            }
        }
        row[w->d.n] = k;
    }
    return LB_OK;
}

static lb_status state_space_outputs(lb_block *b)
{
    const ss_work *w = b->work;
    /* Skip D (and u, which may not be computed yet) when D is zero. */
    lb__core_matvec2_acc(b->y[0], w->d.p, b->params[P_C].v, b->x, w->d.n,
                         w->d.d_zero ? NULL : b->params[P_D].v, b->u[0], w->d.m);
    return LB_OK;
}

static lb_status state_space_derivatives(lb_block *b)
{
    ss_work *w = b->work;
    const int n = w->d.n, m = w->d.m;
    const double *x = b->x, *u = b->u[0], *B = b->params[P_B].v;
    if (!w->sparse) {
        lb__core_matvec2_acc(b->dx, n, b->params[P_A].v, x, n, B, u, m);
        return LB_OK;
    }
    {
        /* Only the nonzeros, in column order: the dense single-accumulator sum without its
         * exact zero terms. */
        const int *row = ss_row_ptr(w), *col = row + n + 1;
        const double *val = ss_val(w);
        for (int i = 0; i < n; i++) {
            const double *br = B + (size_t)i * (size_t)m;
            double acc = 0.0;
            for (int k = row[i]; k < row[i + 1]; k++) {
                acc += val[k] * x[col[k]];
            }
            for (int k = 0; k < m; k++) {
                acc += br[k] * u[k];
            }
            b->dx[i] = acc;
        }
    }
    return LB_OK;
}

/* The exact Jacobian is the model itself (D expanded when given as a scalar 0). */
static lb_status state_space_jacobian(lb_block *b, double *dfdx, double *dfdu, double *dydx,
                                      double *dydu)
{
    lb__core_ss_dims d = lb__core_ss_dims_of(b->params);
    if (dfdx) {
        memcpy(dfdx, b->params[P_A].v, (size_t)(d.n * d.n) * sizeof *dfdx);
    }
    if (dfdu) {
        memcpy(dfdu, b->params[P_B].v, (size_t)(d.n * d.m) * sizeof *dfdu);
    }
    if (dydx) {
        memcpy(dydx, b->params[P_C].v, (size_t)(d.p * d.n) * sizeof *dydx);
    }
    for (int i = 0; dydu && i < d.p * d.m; i++) {
        dydu[i] = d.d_zero ? 0.0 : b->params[P_D].v[i];
    }
    return LB_OK;
}

static const lb_ext_jacobian state_space_jac = {sizeof state_space_jac, state_space_jacobian};

static const void *state_space_extension(const char *name)
{
    return strcmp(name, LB_EXT_JACOBIAN) == 0 ? &state_space_jac : NULL;
}

static const lb_port_decl state_space_in[] = {{"u", "Input vector (width m, the columns of B)."}};
static const lb_port_decl state_space_out[] = {{"y", "Output vector (width p, the rows of C)."}};

static const lb_param_decl state_space_params[] = {
    {"A", LB_PARAM_REAL, NULL, "State matrix, n x n (empty for a pure gain D)."},
    {"B", LB_PARAM_REAL, NULL, "Input matrix, n x m."},
    {"C", LB_PARAM_REAL, NULL, "Output matrix, p x n."},
    {"D", LB_PARAM_REAL, NULL, "Feedthrough matrix, p x m; a scalar 0 stands for zeros."},
    {"x0", LB_PARAM_REAL, "0", "Initial state: a scalar (broadcast) or n values."},
};

const lb_block_type lb_block_StateSpace = {
    LB_BLOCK_TYPE_HEADER,
    .name = "StateSpace",
    .version = 1,
    .doc = "A continuous linear system in state-space form: x' = A x + B u, y = C x + D u, "
           "x(0) = x0, with A n x n, B n x m, C p x n and D p x m (shapes are checked). The "
           "input has width m and the output width p; the output depends directly on the input "
           "only when D is nonzero.",
    .inputs = state_space_in,
    .n_inputs = 1,
    .outputs = state_space_out,
    .n_outputs = 1,
    .params = state_space_params,
    .n_params = 5,
    .setup = state_space_setup,
    .init = state_space_init,
    .output = state_space_outputs,
    .derivatives = state_space_derivatives,
    .extension = state_space_extension,
};
