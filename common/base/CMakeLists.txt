# bpmcal_base: what every binary shares and that depends on nothing of ours: the code
# version and the one log format (logging.h, header-only over spdlog).
add_library(bpmcal_base STATIC version.cc progress_bar.cc)
target_include_directories(bpmcal_base PUBLIC ${CMAKE_SOURCE_DIR})
# version.cc includes the header stamped at build time (top-level CMakeLists.txt).
add_dependencies(bpmcal_base bpmcal_version_stamp)
target_include_directories(bpmcal_base PRIVATE ${CMAKE_BINARY_DIR}/generated)
