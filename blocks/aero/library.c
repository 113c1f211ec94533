/*
 * The flexible-vehicle plant library: rigid body, elastic line, slosh, gimballed engine,
 * actuators, sensors, aerodynamics and atmosphere. Registered like the core library.
 */
#include "blocks/aero/aero.h"
#include "limber/block.h"

/* Flight program (docs/physics/flight-program.md) */
extern const lb_block_type lb_block_FlightProgram;

static const lb_block_type *const aero_types[] = {
    &lb_block_RigidBody6DOF,
    &lb_block_RigidBody6DOFVariableMass,
    &lb_block_RigidBodyPitch,
    &lb_block_MassProperties,
    &lb_block_MassPropertiesTable,
    &lb_block_FlexBeam,
    &lb_block_RateGyro,
    &lb_block_IntegratingGyro,
    &lb_block_Accelerometer,
    &lb_block_Slosh,
    &lb_block_Slosh2Axis,
    &lb_block_GimbaledEngine,
    &lb_block_GimbaledEngine2Axis,
    &lb_block_Actuator,
    &lb_block_DistributedAero,
    &lb_block_Atmosphere,
    &lb_block_DynamicPressure,
    &lb_block_FlightProgram,
    &lb_block_DistributedAero3D,
    &lb_block_RateGyro3,
    &lb_block_IntegratingGyro3,
    &lb_block_Accelerometer3,
};

const lb_library lb_aero_library = {
    .struct_size = sizeof(lb_library),
    .abi_version = LB_ABI_VERSION,
    .name = "aero",
    .types = aero_types,
    .n_types = (int)(sizeof aero_types / sizeof aero_types[0]),
};
