# bpmcal_base: what every binary shares and that depends on nothing of ours: the code
# version and the one log format (logging.h, header-only over spdlog).
add_library(bpmcal_base STATIC version.cc progress_bar.cc)
target_include_directories(bpmcal_base PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(bpmcal_base PRIVATE BPMCAL_CODE_VERSION="${BPMCAL_CODE_VERSION}")
