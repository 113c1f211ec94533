/* The control block library, registered by the engine like the core library. */
#include "blocks/control/control.h"

static const lb_block_type *const control_types[] = {
    &lb_block_PID,        &lb_block_ScheduledPID,  &lb_block_DiscreteIntegrator,
    &lb_block_Derivative, &lb_block_Notch,         &lb_block_Chirp,
    &lb_block_Quantizer,  &lb_block_ScheduledGain, &lb_block_ScheduledTransferFcn,
    &lb_block_Lookup2D,
};

const lb_library lb_control_library = {
    .struct_size = sizeof(lb_library),
    .abi_version = LB_ABI_VERSION,
    .name = "control",
    .types = control_types,
    .n_types = (int)(sizeof control_types / sizeof control_types[0]),
};
