/*
 * Name lookup over the built-in integrators. The table is constant data, so lookups are
 * re-entrant and two simulations never share anything through it.
 */
#include "solver/solver.h"
#include "solver/solver_ops.h"

#include <string.h>

static const lb_solver_ops *const solver_table[] = {
    &lb__solver_euler, &lb__solver_heun,   &lb__solver_rk4,   &lb__solver_dopri5,
    &lb__solver_bdf,   &lb__solver_bdf_dq, &lb__solver_adams, &lb__solver_adams_fixed,
};

const lb_solver_ops *lb__solver_find(const char *name)
{
    size_t i;
    if (name == NULL) {
        return NULL;
    }
    for (i = 0; i < sizeof solver_table / sizeof solver_table[0]; i++) {
        if (strcmp(solver_table[i]->name, name) == 0) {
            return solver_table[i];
        }
    }
    return NULL;
}

const char *lb__solver_names(void)
{
    /* Kept in the order of solver_table; test_solver checks that the two agree. */
    return "euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed";
}
