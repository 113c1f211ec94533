/*
 * Shared helpers of the libFuzzer targets (the .c files of fuzz/): a finding is an abort with
 * the reason on stderr, so libFuzzer saves the input; a quiet logger, so the messages of a
 * million bad inputs do not flood the terminal.
 */
#ifndef LIMBER_FUZZ_H
#define LIMBER_FUZZ_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "limber/limber.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The oracle failed: say why and abort (libFuzzer then writes the crash-* file). */
static inline void fuzz_fail(const char *what, const char *a, const char *b)
{
    fprintf(stderr, "fuzz oracle: %s\n", what);
    if (a != NULL) {
        fprintf(stderr, "---- first ----\n%s\n", a);
    }
    if (b != NULL) {
        fprintf(stderr, "---- second ----\n%s\n", b);
    }
    abort();
}

static inline void fuzz_quiet(void *user, lb_log_level level, const char *message)
{
    (void)user;
    (void)level;
    (void)message;
}

#endif /* LIMBER_FUZZ_H */
