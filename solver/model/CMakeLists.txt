# bpmcal_model: the header-only BPMCAL_HD laws. A target of its own (and a folder of its own in
# docs/architecture.md) because common/formats may use the laws but not the solver.
add_library(bpmcal_model INTERFACE)
target_include_directories(bpmcal_model INTERFACE ${CMAKE_SOURCE_DIR})
