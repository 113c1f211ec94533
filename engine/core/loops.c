/*
 * Algebraic loops at run time: the tear wiring and the first guesses, one evaluation pass of a
 * loop's blocks with the tear signals holding the guess, the solve around it
 * (solver/newton.c) and the message when it fails. The loops' structure (tear signals, pass
 * order) comes from the compiler (sort.c). See docs/algebraic-loops.md.
 */
#include <stdio.h>
#include <string.h>

#include "engine/core/run.h"

/* Inside a loop, inputs driven by a tear signal read the loop's guess instead. And a tear that
 * is a LoopGuess output starts from the block's guess: the run's arenas are zeroed when this
 * runs, before a snapshot may restore the warm starts of a resumed run. */
void lb__run_redirect_tears(run *r)
{
    const lb_system *sys = r->sys;
    for (int k = 0; k < sys->n_loops; k++) {
        const lb_loop *L = &sys->loops[k];
        for (int j = 0; j < L->n_blocks; j++) {
            int b = L->blocks[j];
            const lb_inst *in = &sys->insts[b];
            for (int i = 0; i < in->n_in; i++) {
                for (int q = 0; q < L->n_tear; q++) {
                    if (in->in_src[i].blk == L->tear[q].blk &&
                        in->in_src[i].port == L->tear[q].port) {
                        r->uptr[(r->views[b].u - r->uptr) + i] =
                            r->loop_guess + r->loop_zoff[k] + L->tear_pos[q];
                    }
                }
            }
        }
        for (int q = 0; q < L->n_tear; q++) {
            const lb_inst *in = &sys->insts[L->tear[q].blk];
            if (strcmp(in->type->name, "LoopGuess") == 0) {
                const lb_param *g = &in->params[0];
                int w = in->out_width[L->tear[q].port], n = g->rows * g->cols;
                for (int i = 0; i < w; i++) {
                    r->loop_z[r->loop_zoff[k] + L->tear_pos[q] + i] = g->v[n == 1 ? 0 : i];
                }
            }
        }
    }
}

typedef struct loop_ctx {
    run *r;
    int k;
    double t;
} loop_ctx;

/* One evaluation pass with the guess z: F = computed - z. */
static int loop_resid(void *user, const double *z, double *F)
{
    loop_ctx *lc = user;
    run *r = lc->r;
    const lb_system *sys = r->sys;
    const lb_loop *L = &sys->loops[lc->k];
    double *guess = r->loop_guess + r->loop_zoff[lc->k];
    if (guess != z) {
        memcpy(guess, z, (size_t)L->width * sizeof *z);
    }
    for (int s = 0; s < L->n_steps; s++) {
        int b = L->step_blk[s];
        lb_block *v = &r->views[b];
        v->t = lc->t;
        if (sys->insts[b].type->output(v) != LB_OK) {
            return -1;
        }
        if (b == r->inject_blk) {
            lb__run_add_injection(r);
        }
    }
    for (int j = 0; j < L->n_tear; j++) {
        const lb_inst *in = &sys->insts[L->tear[j].blk];
        const double *y = r->sig + in->y_off[L->tear[j].port];
        int w = in->out_width[L->tear[j].port], at = L->tear_pos[j];
        for (int i = 0; i < w; i++) {
            F[at + i] = y[i] - z[at + i];
        }
    }
    return 0;
}

/* "f.y = 0.5, m.y = [1, 2]" for the tear values in z; at most 6 numbers, then "...". The
 * message must fit the diagnostic's 1024 characters with its advice at the end, so the points
 * and the loop's description are kept short. */
static size_t put_point(const lb_system *sys, const lb_loop *L, const double *z, char *buf,
                        size_t size)
{
    size_t len = 0;
    int shown = 0;
    for (int j = 0; j < L->n_tear && len < size; j++) {
        const lb_inst *in = &sys->insts[L->tear[j].blk];
        int w = in->out_width[L->tear[j].port];
        char pn[64];
        len += (size_t)snprintf(buf + len, size - len, "%s%s.%s = %s", j ? ", " : "", in->path,
                                lb__port_name(in, 0, L->tear[j].port, pn, sizeof pn),
                                w > 1 ? "[" : "");
        for (int i = 0; i < w && len < size; i++) {
            if (shown == 6) {
                len += (size_t)snprintf(buf + len, size - len, "%s...", i ? ", " : "");
                break;
            }
            len += (size_t)snprintf(buf + len, size - len, "%s%.9g", i ? ", " : "",
                                    z[L->tear_pos[j] + i]);
            shown++;
        }
        if (w > 1 && len < size) {
            len += (size_t)snprintf(buf + len, size - len, "]");
        }
    }
    if (len >= size) { /* cut: say so */
        memcpy(buf + size - 4, "...", 4);
        len = size - 1;
    }
    return len;
}

/* Solve loop k at t. 0 on success; 1 (retry a smaller step) or -1 with r->loop_msg set. */
int lb__run_solve_loop(run *r, int k, double t)
{
    const lb_system *sys = r->sys;
    const lb_loop *L = &sys->loops[k];
    loop_ctx lc = {r, k, t};
    lb_newton_result res;
    int rc = lb__newton_solve(r->newton[k], loop_resid, &lc, r->loop_z + r->loop_zoff[k],
                              sys->settings.loop_rtol, sys->settings.loop_atol,
                              sys->settings.loop_max_iter, &res);
    r->stats->loop_solves++;
    r->stats->loop_iters += res.iters;
    if (res.iters > r->stats->loop_iters_max) {
        r->stats->loop_iters_max = res.iters;
    }
    if (rc != 0) {
        char best[120], last[120];
        size_t dl = strlen(L->desc);
        int len;
        if (rc < 0 || !res.fallback) { /* a block of the loop failed */
            len = snprintf(r->loop_msg, sizeof r->loop_msg,
                           "algebraic loop failed at t = %.17g: %s (%d iterations, %d "
                           "evaluations); the loop: %.200s%s",
                           t, res.why, res.iters, res.evals, L->desc, dl > 200 ? "..." : "");
        } else {
            put_point(sys, L, res.best, best, sizeof best);
            put_point(sys, L, res.last, last, sizeof last);
            len = snprintf(r->loop_msg, sizeof r->loop_msg,
                           "algebraic loop failed at t = %.17g: no solution found (Newton: %s; "
                           "then %s: %s; %d iterations, %d evaluations); best scaled residual "
                           "%.3g at %s; last iterate %s; the loop: %.200s%s; try a LoopGuess "
                           "block on the loop with a guess near the solution, or a larger "
                           "loop_max_iter; if the equations have no solution there, change the "
                           "model",
                           t, res.newton_why, L->width == 1 ? "bracketing" : "Levenberg-Marquardt",
                           res.why, res.iters, res.evals, res.residual, best, last, L->desc,
                           dl > 200 ? "..." : "");
        }
        if (len < 0) {
            r->loop_msg[0] = 0; /* an encoding error cannot happen with these formats */
        }
        r->t_fail = t;
        r->loop_fail_blk = L->blocks[0];
        return rc < 0 ? -1 : 1;
    }
    return 0;
}
