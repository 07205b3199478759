set(ROTERR_PLANTS_SIMBODY_SOURCES simbody_check.cc simbody_quadrotor.cc)
roterr_simbody_sources(${ROTERR_PLANTS_SIMBODY_SOURCES})
roterr_add_library(plants
  SOURCES ${ROTERR_PLANTS_SIMBODY_SOURCES} rigid_body_dynamics.cc quadrotor_plant.cc ground.cc
  HEADERS simbody_check.h simbody_quadrotor.h rigid_body_dynamics.h
    quadrotor_plant.h ground.h
  PUBLIC_DEPS roterr::blocks
  PRIVATE_DEPS SimTKsimbody)
