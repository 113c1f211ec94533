/*
 * `limber lti ... --block FILE`: a linear model written as a diagram file that another diagram
 * includes with <subsystem name="..." src="FILE"/>. See docs/lti.md "Design to diagram".
 *
 * The file holds one linear block (StateSpace, DiscreteStateSpace, or a matrix Gain when there
 * are no states) between named vector inports and one vector outport, plus the operating point:
 * a Constant subtracted from each inport and one added to the outport when they are not zero,
 * since lin.json models are in deviations from (x0, u0, y0). Numbers are written as the
 * shortest text that reads back to the same double (tools/numfmt.h), so the file is exact.
 */
#ifndef LIMBER_TOOLS_LTI_BLOCK_H
#define LIMBER_TOOLS_LTI_BLOCK_H

#define LTI_BLOCK_MAX_IN 2

typedef struct lti_block_port {
    const char *name; /* the subsystem port name ("y", "u", "x") */
    int width;
    const double *offset; /* width entries subtracted from an inport / added to the outport;
                           * NULL (or all zero): none */
} lti_block_port;

typedef struct lti_block {
    const char *name;            /* the diagram's name */
    int n, m, p;                 /* states, inputs (the inports' widths summed), outputs */
    const double *A, *B, *C, *D; /* row-major as in lb_lti; A, B, C unused when n = 0 */
    double ts;                   /* 0: continuous (StateSpace); > 0: DiscreteStateSpace */
    int n_in;                    /* 1 or 2 inports, concatenated (Mux) in this order */
    lti_block_port in[LTI_BLOCK_MAX_IN];
    lti_block_port out;
} lti_block;

/* Write the block to path, XML or JSON by its extension (.xml, .json; anything else is
 * refused). The text is built, read back by the library's loader and written by the library's
 * writer, so the file is one the loader accepts. Returns CLI_OK, or CLI_BAD_INPUT with a
 * message "limber lti: ..." on standard error. */
int lti_block_write(const char *path, const lti_block *b);

#endif
