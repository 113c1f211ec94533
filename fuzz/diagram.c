/*
 * Fuzz target: a diagram in one format (FUZZ_FORMAT, set by fuzz/CMakeLists.txt: fuzz_xml and
 * fuzz_json) is loaded, written, the text read back and written again, then compiled.
 *
 * Oracles: no crash, leak or undefined behaviour (the sanitizers); a model the reader accepts
 * is written without error; its written text reads back; and the second writing is byte for
 * byte the first (the writer is a fixed point after one round: anything the reader keeps, the
 * writer keeps). Compiling may fail (most mutants are wrong diagrams) but must fail cleanly.
 *
 * The input is named as a file in an empty private folder, so a src= include resolves there
 * (and an absolute or ../ one is refused by the confinement of engine/io/load.c).
 */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz/fuzz.h"

static lb_context *ctx;
static char name[64];

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    char dir[] = "/tmp/limber-fuzz-XXXXXX";
    (void)argc;
    (void)argv;
    if (mkdtemp(dir) == NULL) {
        perror("mkdtemp");
        abort();
    }
    snprintf(name, sizeof name, "%s/in.%s", dir, FUZZ_FORMAT == LB_FORMAT_XML ? "xml" : "json");
    ctx = lb_context_create(NULL);
    if (ctx == NULL) {
        abort();
    }
    lb_context_set_logger(ctx, fuzz_quiet, NULL);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lb_model *m = NULL, *back = NULL;
    lb_system *sys = NULL;
    char *first = NULL, *second = NULL;
    lb_diag d;

    if (lb_model_load_string(ctx, (const char *)data, size, FUZZ_FORMAT, name, &m, &d) != LB_OK) {
        return 0;
    }
    if (lb_model_write_string(m, FUZZ_FORMAT, &first, &d) != LB_OK) {
        fuzz_fail(d.message, "a loaded model cannot be written", NULL);
    }
    if (lb_model_load_string(ctx, first, strlen(first), FUZZ_FORMAT, name, &back, &d) != LB_OK) {
        char msg[2048];
        lb_diag_format(&d, msg, sizeof msg);
        fuzz_fail("the written text does not read back", msg, first);
    }
    if (lb_model_write_string(back, FUZZ_FORMAT, &second, &d) != LB_OK) {
        fuzz_fail(d.message, "a reloaded model cannot be written", NULL);
    }
    if (strcmp(first, second) != 0) {
        fuzz_fail("write(load(write(x))) differs from write(x)", first, second);
    }
    if (lb_system_compile(ctx, back, &sys, &d) == LB_OK) {
        lb_system_destroy(sys);
    }
    lb_free(ctx, first);
    lb_free(ctx, second);
    lb_model_destroy(back);
    lb_model_destroy(m);
    return 0;
}
