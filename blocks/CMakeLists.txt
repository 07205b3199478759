roterr_add_library(blocks
  SOURCES rotation_metrics.cc quadrotor_params.cc mixer_math.cc
    attitude_command_math.cc
  HEADERS rotation_metrics.h quadrotor_params.h mixer_math.h
    attitude_command_math.h
  PUBLIC_DEPS roterr::framework)
