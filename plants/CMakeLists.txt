set(ROTERR_PLANTS_SIMBODY_SOURCES simbody_check.cc)
roterr_simbody_sources(${ROTERR_PLANTS_SIMBODY_SOURCES})
roterr_add_library(plants
  SOURCES ${ROTERR_PLANTS_SIMBODY_SOURCES}
  HEADERS simbody_check.h
  PUBLIC_DEPS roterr::blocks
  PRIVATE_DEPS SimTKsimbody)
