/*
 * The CLI's number printer: the shortest decimal text that reads back (strtod) as exactly the
 * same double. Why and how: docs/numbers.md.
 */
#ifndef LIMBER_TOOLS_NUMFMT_H
#define LIMBER_TOOLS_NUMFMT_H

#include <stddef.h>

/* The longest text cli_num_format writes, its terminating NUL included
 * ("-2.2250738585072014e-308" is 24 characters). */
#define CLI_NUM_MAX 32

/* Write v to buf (CLI_NUM_MAX bytes at least; bytes past the text's NUL may be overwritten, none
 * past buf[CLI_NUM_MAX - 1]) and return the text's length (without the NUL).
 * Plain notation when the leading digit's exponent X satisfies -4 <= X < 16 ("0.001", "12.5",
 * "1024"), otherwise d.ddde+XX ("1e-05", "6.02214076e+23"), as Python's repr; "-0", "inf",
 * "-inf" and "nan". Of the texts with the fewest significant digits that read back as v, the
 * one nearest to v. */
size_t cli_num_format(char *buf, double v);

#endif
