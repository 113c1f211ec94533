/* MinMax: the minimum or maximum over the elements of one input, or across several inputs. The
 * mode of each output element is the index of the candidate that wins; its surfaces measure how
 * far each other candidate is from taking over. */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <math.h>
#include <string.h>

enum { P_FUNCTION = 0, P_INPUTS };

typedef struct minmax_work {
    int is_max;
} minmax_work;

static lb_status minmax_setup(lb_setup *s)
{
    const char *fn = s->params[P_FUNCTION].str;
    int n;
    if (strcmp(fn, "min") != 0 && strcmp(fn, "max") != 0) {
        return lb__core_fail(s->host, "parameter 'function' must be \"min\" or \"max\", got \"%s\"",
                             fn);
    }
    if (lb__core_int_param(s, P_INPUTS, 1, &n) != LB_OK) {
        return LB_ERROR;
    }
    s->n_in = n;
    if (n > s->in_cap) {
        return LB_OK; /* the engine grows the port arrays and calls again */
    }
    s->out_width[0] = n == 1 ? 1 : lb__core_broadcast_width(s);
    /* One mode per output element and one surface per (output element, candidate). */
    s->n_modes = n == 1 ? (s->in_width[0] > 0 ? 1 : 0) : s->out_width[0];
    s->n_zc = n == 1 ? s->in_width[0] : n * s->out_width[0];
    s->work_size = sizeof(minmax_work);
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status minmax_init(lb_block *b)
{
    minmax_work *w = b->work;
    w->is_max = strcmp(b->params[P_FUNCTION].str, "max") == 0;
    return LB_OK;
}

/* Candidates of output element j: the elements of the one input, or element j of each input
 * (a scalar input broadcast). */
static int n_candidates(const lb_block *b)
{
    return b->n_in == 1 ? b->in_width[0] : b->n_in;
}

static double candidate(const lb_block *b, int j, int k)
{
    if (b->n_in == 1) {
        return b->u[0][k];
    }
    return b->u[k][b->in_width[k] == 1 ? 0 : j];
}

/* 1 when b is strictly preferred to a; a NaN never wins over a number. */
static int better(int is_max, double a, double b)
{
    return (is_max ? b > a : b < a) || (isnan(a) && !isnan(b));
}

/* The winner of output element j: among the candidates whose surface was located crossing
 * (the candidate catching up with the old winner) when there are any, since at that instant
 * they tie with it to rounding; otherwise the best value, the old winner keeping ties. */
static int winner(const lb_block *b, int is_max, int j)
{
    int n = n_candidates(b), best = -1;
    for (int k = 0; k < n; k++) {
        if (lb__core_zc_dir(b, j * n + k) < 0 &&
            (best < 0 || better(is_max, candidate(b, j, best), candidate(b, j, k)))) {
            best = k;
        }
    }
    if (best >= 0) {
        return best;
    }
    best = b->mode[j] >= 0 && b->mode[j] < n ? b->mode[j] : 0;
    for (int k = 0; k < n; k++) {
        if (better(is_max, candidate(b, j, best), candidate(b, j, k))) {
            best = k;
        }
    }
    return best;
}

static lb_status minmax_event(lb_block *b)
{
    const minmax_work *w = b->work;
    for (int j = 0; j < b->n_mode; j++) {
        b->mode[j] = winner(b, w->is_max, j);
    }
    return LB_OK;
}

/* Surface k of output element j is how much the winner is ahead of candidate k (positive while
 * the winner keeps its place, falling through 0 where k takes over); the winner's own surface is
 * a constant 1. */
static lb_status minmax_zero_crossings(lb_block *b)
{
    const minmax_work *w = b->work;
    int n = n_candidates(b);
    for (int j = 0; j < b->n_mode; j++) {
        int m = b->mode[j];
        double lead = candidate(b, j, m);
        for (int k = 0; k < n; k++) {
            double gap = w->is_max ? lead - candidate(b, j, k) : candidate(b, j, k) - lead;
            b->zc[j * n + k] = k == m ? 1.0 : gap;
        }
    }
    return LB_OK;
}

static lb_status minmax_outputs(lb_block *b)
{
    for (int j = 0; j < b->n_mode; j++) {
        b->y[0][j] = candidate(b, j, b->mode[j]);
    }
    return LB_OK;
}

/* The modes are a function of the inputs: when crossings are not
 * located the engine applies minmax_event() at every trial point, so the output is the block's
 * true function there (docs/zero-crossings.md). */
static const lb_ext_mode_function minmax_modes = {sizeof minmax_modes, minmax_event, 1};

static const void *minmax_extension(const char *name)
{
    return strcmp(name, LB_EXT_MODE_FUNCTION) == 0 ? &minmax_modes : NULL;
}

static const lb_port_decl minmax_in[] = {
    {"u", "Input u (one input) or u1..un; scalars broadcast to the width of the others."},
};

static const lb_port_decl minmax_out[] = {
    {"y", "With one input, its smallest (largest) element; else the elementwise min (max)."},
};

static const lb_param_decl minmax_params[] = {
    {"function", LB_PARAM_STRING, "min", "\"min\" or \"max\"."},
    {"inputs", LB_PARAM_REAL, "1", "Number of inputs."},
};

const lb_block_type lb_block_MinMax = {
    LB_BLOCK_TYPE_HEADER,
    .name = "MinMax",
    .version = 2,
    .doc = "Minimum or maximum. With one input, reduces over its elements to a scalar; with "
           "several, takes the elementwise minimum (maximum) across the inputs, scalars "
           "broadcasting to the width of the vector inputs. A NaN loses to any number. Zero "
           "crossings: each output element has a mode, the index of the winning candidate "
           "(element or input), chosen at every major step (the current winner keeps ties) and "
           "frozen in between, and one surface per candidate: how far the winner is ahead of it "
           "(1 for the winner itself), which falls through 0 where that candidate takes over. "
           "See docs/zero-crossings.md.",
    .inputs = minmax_in,
    .n_inputs = LB_PORTS_VARIADIC,
    .outputs = minmax_out,
    .n_outputs = 1,
    .params = minmax_params,
    .n_params = 2,
    .setup = minmax_setup,
    .output = minmax_outputs,
    .init = minmax_init,
    .zero_crossings = minmax_zero_crossings,
    .event = minmax_event,
    .extension = minmax_extension,
};
