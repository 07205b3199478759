roterr_add_library(blocks
  SOURCES rotation_metrics.cc
  HEADERS rotation_metrics.h
  PUBLIC_DEPS roterr::framework)
