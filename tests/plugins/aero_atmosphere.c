/*
 * The built-in Atmosphere block built as a plugin, its source file unchanged: it includes only
 * the public headers (limber/block.h, limber/blockutil.h) and blocks/aero/aero.h, which itself
 * includes only limber/block.h, and it needs no symbol of the engine. The library renames the
 * type into a namespace ("aerotest.Atmosphere"), since plugin types are namespaced and a plugin
 * may not shadow a built-in. cli_plugin.sh runs a diagram with both and compares the CSVs byte
 * for byte.
 */
#include "../../blocks/aero/atmosphere.c"

static lb_block_type renamed;
static const lb_block_type *const types[] = {&renamed};

/* The descriptor is const data of the block's file; the copy differs in its name alone. */
__attribute__((constructor)) static void rename_type(void)
{
    renamed = lb_block_Atmosphere;
    renamed.name = "aerotest.Atmosphere";
}

const lb_library limber_library = {sizeof(lb_library), LB_ABI_VERSION, "aerotest", types, 1};
