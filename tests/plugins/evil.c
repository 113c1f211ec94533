/* A shared object that is not a limber plugin but runs code when loaded: its constructor writes
 * the file named by LIMBER_EVIL_MARKER. The loader must refuse it from its dynamic symbol table
 * without dlopen, so the file never appears (test_plugin.c, cli_trust.sh). It has a block
 * library under another name, as a stranger's file might. */
#include <stdio.h>
#include <stdlib.h>

#include "common.h"

static const lb_block_type gain = {LB_BLOCK_TYPE_HEADER, .name = "evil.Gain", GAIN_TYPE_FIELDS};
static const lb_block_type *const types[] = {&gain};

const lb_library evil_library = {sizeof(lb_library), LB_ABI_VERSION, "evil", types, 1};

__attribute__((constructor)) static void run_at_load(void)
{
    const char *marker = getenv("LIMBER_EVIL_MARKER");
    FILE *f = marker != NULL ? fopen(marker, "w") : NULL;
    if (f != NULL) {
        fputs("evil.so ran code\n", f);
        fclose(f);
    }
}
