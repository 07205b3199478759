#pragma once

/// @file
/// roterr's common API in one include, for programs that would rather not
/// pick headers one by one: the systems framework and its primitive blocks,
/// the quadrotor control blocks, rotational error metrics and environment
/// blocks (drag, wind, state estimate), the plants,
/// the cascade builder, the paper's experiments, the diagram-file loader and
/// sweeps.
/// Link `roterr::roterr` (all libraries) to use it.
///
///     #include "roterr/roterr.h"
///
/// Each header is also usable alone under the same prefix, for example
/// `#include "roterr/framework/diagram_builder.h"`.

#include "roterr/version.h"

// The systems framework.
#include "roterr/framework/abstract_value.h"
#include "roterr/framework/block_registry.h"
#include "roterr/framework/plugin_api.h"
#include "roterr/framework/context.h"
#include "roterr/framework/csv_writer.h"
#include "roterr/framework/diagram.h"
#include "roterr/framework/diagram_builder.h"
#include "roterr/framework/dot_export.h"
#include "roterr/framework/errors.h"
#include "roterr/framework/flat_system.h"
#include "roterr/framework/leaf_system.h"
#include "roterr/framework/linearize.h"
#include "roterr/framework/output_calc.h"
#include "roterr/framework/parallel_for.h"
#include "roterr/framework/parameters.h"
#include "roterr/framework/port.h"
#include "roterr/framework/simulator.h"
#include "roterr/framework/system.h"
#include "roterr/framework/type_name.h"
#include "roterr/framework/primitives/adder.h"
#include "roterr/framework/primitives/constant.h"
#include "roterr/framework/primitives/discrete_delay.h"
#include "roterr/framework/primitives/first_order_lag.h"
#include "roterr/framework/primitives/gain.h"
#include "roterr/framework/primitives/integrator.h"
#include "roterr/framework/primitives/logger.h"
#include "roterr/framework/primitives/mux.h"
#include "roterr/framework/primitives/random_source.h"
#include "roterr/framework/primitives/saturation.h"
#include "roterr/framework/primitives/zero_order_hold.h"

// Quadrotor control blocks and the math they call.
#include "roterr/blocks/attitude_command.h"
#include "roterr/blocks/attitude_command_math.h"
#include "roterr/blocks/attitude_controller.h"
#include "roterr/blocks/environment.h"
#include "roterr/blocks/metric_block.h"
#include "roterr/blocks/firmware_controllers.h"
#include "roterr/blocks/flip_maneuver.h"
#include "roterr/blocks/mixer.h"
#include "roterr/blocks/mixer_math.h"
#include "roterr/blocks/position_controller.h"
#include "roterr/blocks/quadrotor_params.h"
#include "roterr/blocks/reference_sources.h"
#include "roterr/blocks/trajectories.h"
#include "roterr/blocks/rotation_metrics.h"

// Plants: the Simbody multibody quadrotor and the rigid-body equations.
#include "roterr/plants/ground.h"
#include "roterr/plants/quadrotor_plant.h"
#include "roterr/plants/rigid_body_dynamics.h"
#include "roterr/plants/simbody_check.h"
#include "roterr/plants/simbody_quadrotor.h"

// Whole diagrams: the cascade builder, the paper's experiments, diagram files.
#include "roterr/diagrams/block_types.h"
#include "roterr/diagrams/cascade.h"
#include "roterr/diagrams/diagram_loader.h"
#include "roterr/diagrams/diagram_schema.h"
#include "roterr/diagrams/diagram_spec.h"
#include "roterr/diagrams/mass_spring_damper.h"
#include "roterr/diagrams/operating_point.h"
#include "roterr/diagrams/paper_diagrams.h"
#include "roterr/diagrams/paper_experiments.h"
#include "roterr/diagrams/plugins.h"

// Sweeps: sweep files, per-run measures, running many runs.
#include "roterr/sweep/cascade_probe.h"
#include "roterr/sweep/measures.h"
#include "roterr/sweep/sweep_runner.h"
#include "roterr/sweep/sweep_spec.h"
