# The DEM-BPM solver library. Knows nothing of gRPC or SQLite.
#   model/      BPMCAL_HD laws (header-only; also compiled by nvcc)
#   structure/  packing, bond generation, structure statistics
#   backend/cpu neighbour search, integration, walls (OpenMP, deterministic)
#   scenario/   validation, compaction and dynamic protocols, stop rules, outputs
#   io/         spec files (protobuf JSON), CSV, summary JSON, VTK
#   cli/        bpmcal-sim
# Sources are globbed per folder so that each folder's owner adds files without editing here.
file(GLOB BPMCAL_SOLVER_SRCS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/version.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/structure/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/backend/cpu/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cc)
list(FILTER BPMCAL_SOLVER_SRCS EXCLUDE REGEX "_test\\.cc$")
# Resource limits and result checks are proto-only (no backend): the worker library and the
# coordinator link them without the solver.
set(BPMCAL_SPEC_LIMITS_SRCS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/limits.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/scenario/result_checks.cc)
list(REMOVE_ITEM BPMCAL_SOLVER_SRCS ${BPMCAL_SPEC_LIMITS_SRCS})
add_library(bpmcal_spec_limits STATIC ${BPMCAL_SPEC_LIMITS_SRCS})
target_include_directories(bpmcal_spec_limits PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_spec_limits PUBLIC bpmcal_proto absl::status absl::strings)

add_library(bpmcal_model INTERFACE)
target_include_directories(bpmcal_model INTERFACE ${CMAKE_SOURCE_DIR})

add_library(bpmcal_solver STATIC ${BPMCAL_SOLVER_SRCS})
target_include_directories(bpmcal_solver PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_solver PUBLIC bpmcal_model bpmcal_proto bpmcal_spec_limits absl::status absl::statusor
                      absl::strings OpenMP::OpenMP_CXX)
target_compile_definitions(bpmcal_solver PRIVATE BPMCAL_CODE_VERSION="${BPMCAL_CODE_VERSION}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/bpmcal_sim.cc)
  add_executable(bpmcal-sim ${CMAKE_CURRENT_SOURCE_DIR}/cli/bpmcal_sim.cc)
  target_link_libraries(bpmcal-sim PRIVATE bpmcal_solver)
endif()

# The model laws must compile unchanged under nvcc (the CUDA backend's contract).
if(BPMCAL_HAVE_CUDA AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/backend/cuda/CMakeLists.txt)
  add_subdirectory(backend/cuda)
endif()
