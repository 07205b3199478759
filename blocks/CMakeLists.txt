roterr_add_library(blocks
  SOURCES rotation_metrics.cc quadrotor_params.cc mixer_math.cc
    attitude_command_math.cc position_controller.cc attitude_command.cc
    attitude_controller.cc firmware_controllers.cc reference_sources.cc trajectories.cc
    flip_maneuver.cc mixer.cc
    metric_block.cc environment.cc
  HEADERS rotation_metrics.h quadrotor_params.h mixer_math.h
    attitude_command_math.h position_controller.h attitude_command.h
    attitude_controller.h firmware_controllers.h reference_sources.h trajectories.h
    flip_maneuver.h mixer.h
    metric_block.h environment.h
  PUBLIC_DEPS roterr::framework)
