roterr_add_library(framework
  SOURCES
    context.cc csv_writer.cc diagram.cc diagram_builder.cc dot_export.cc
    leaf_system.cc parallel_for.cc parameters.cc port.cc simulator.cc simulator_errors.cc
    system.cc type_name.cc
    primitives/adder.cc primitives/constant.cc primitives/gain.cc
    primitives/integrator.cc primitives/logger.cc
    primitives/zero_order_hold.cc primitives/saturation.cc primitives/first_order_lag.cc
    primitives/discrete_delay.cc primitives/mux.cc primitives/random_source.cc
    block_registry.cc linearize.cc
  HEADERS
    abstract_value.h context.h csv_writer.h diagram.h diagram_builder.h
    dot_export.h errors.h flat_system.h leaf_system.h output_calc.h parallel_for.h parameters.h
    plugin_api.h
    port.h type_name.h
    simulator.h system.h
    primitives/adder.h primitives/constant.h primitives/gain.h
    primitives/integrator.h primitives/logger.h primitives/zero_order_hold.h
    primitives/saturation.h primitives/first_order_lag.h primitives/discrete_delay.h
    primitives/mux.h primitives/random_source.h
    block_registry.h linearize.h
  PUBLIC_DEPS Eigen3::Eigen)
# ParallelFor's threads.
find_package(Threads REQUIRED)
target_link_libraries(roterr_framework PUBLIC Threads::Threads)
