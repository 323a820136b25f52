# Cross-folder tests. Each subfolder has its own CMakeLists.txt and owner:
#   model/ (law-level unit tests), physics/ (validation through RunSimulation),
#   structure/, io/ (files, bpmcal-sim), server/ (store, queue, migrations),
#   integration/ (real processes over loopback).
# Labels: "unit" (fast), "physics", "integration"; "validate" = long, opt-in (ctest -L validate):
# only deploy_container_image (also labelled "container") carries it; each physics test runs in
# < 10 s, so all are in the default suite. testing/temp_dir.h is THE temporary-folder helper of every test.
include(GoogleTest)
file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child ${children})
  if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
    get_filename_component(name ${child} NAME)
    if(NOT BPMCAL_SERVICE AND (name STREQUAL "server" OR name STREQUAL "integration" OR name STREQUAL "campaign"))
      continue()
    endif()
    add_subdirectory(${child})
  endif()
endforeach()
