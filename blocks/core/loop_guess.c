/* LoopGuess: y = u, and the initial guess of the algebraic loop it sits on. */
#include "blocks/core/core.h"

#include <string.h>

enum { P_GUESS = 0 };

static lb_status loop_guess_setup(lb_setup *s)
{
    const lb_param *guess = &s->params[P_GUESS];
    int n = lb__core_numel(guess);
    if (n == 0) {
        return lb__core_fail(s->host, "parameter 'guess' must not be empty");
    }
    if (s->final && n != 1 && n != s->in_width[0]) {
        return lb__core_fail(s->host,
                             "parameter 'guess' has %d values but the input has width %d (give "
                             "one value for every element, or a scalar for all)",
                             n, s->in_width[0]);
    }
    s->out_width[0] = s->in_width[0];
    s->sample_time.kind = LB_SAMPLE_INHERITED;
    return LB_OK;
}

static lb_status loop_guess_outputs(lb_block *b)
{
    memcpy(b->y[0], b->u[0], (size_t)b->in_width[0] * sizeof(double));
    return LB_OK;
}

static const lb_port_decl loop_guess_in[] = {{"u", "Input of any width."}};
static const lb_port_decl loop_guess_out[] = {{"y", "The input, unchanged."}};

static const lb_param_decl loop_guess_params[] = {
    {"guess", LB_PARAM_REAL, "0",
     "Where the loop solver starts at the first solve of a run: a scalar for every element or "
     "one value per element."},
};

/* The engine recognises this type by its name (engine/core/sort.c, engine/core/loops.c). */
const lb_block_type lb_block_LoopGuess = {
    LB_BLOCK_TYPE_HEADER,
    .name = "LoopGuess",
    .version = 1,
    .doc = "The initial guess of an algebraic loop, like the initial guess of Simulink's "
           "Algebraic Constraint: y = u, and when the block is on an algebraic loop its output "
           "is one of the loop's tear signals, so the loop's solver starts from 'guess' at the "
           "first solve of a run (later solves start from the last solution; a resumed run "
           "from the snapshot's). Off a loop it just passes its input through. See "
           "docs/algebraic-loops.md.",
    .inputs = loop_guess_in,
    .n_inputs = 1,
    .outputs = loop_guess_out,
    .n_outputs = 1,
    .params = loop_guess_params,
    .n_params = 1,
    .setup = loop_guess_setup,
    .output = loop_guess_outputs,
};
