/*
 * Fuzz target: the lin.json reader (engine/io/lin_json.c). The input is a lin.json text; a set
 * the reader accepts is written, the text read back and written again.
 *
 * Oracles: no crash, leak or undefined behaviour; an accepted set is written (or refused with
 * an error, for non-finite entries, which the writer refuses by contract); the written text
 * reads back; and the second writing equals the first byte for byte (lti.h: a save/load round
 * trip is exact).
 */
#include <string.h>

#include "fuzz/fuzz.h"
#include "limber/lti.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lb_lti_set *set = NULL, *back = NULL;
    char *first = NULL, *second = NULL;
    lb_diag d;

    if (lb_lti_load_string(NULL, (const char *)data, size, "fuzz.lin.json", &set, &d) != LB_OK) {
        return 0;
    }
    if (lb_lti_write_string(set, &first, &d) != LB_OK) {
        if (d.status != LB_ERR_MODEL) {
            fuzz_fail("an accepted set cannot be written", d.message, NULL);
        }
        lb_lti_set_destroy(set);
        return 0;
    }
    if (lb_lti_load_string(NULL, first, strlen(first), "fuzz.lin.json", &back, &d) != LB_OK) {
        fuzz_fail("the written text does not read back", d.message, first);
    }
    if (lb_lti_write_string(back, &second, &d) != LB_OK) {
        fuzz_fail("a reloaded set cannot be written", d.message, first);
    }
    if (strcmp(first, second) != 0) {
        fuzz_fail("write(load(write(x))) differs from write(x)", first, second);
    }
    lb_free(NULL, first);
    lb_free(NULL, second);
    lb_lti_set_destroy(back);
    lb_lti_set_destroy(set);
    return 0;
}
