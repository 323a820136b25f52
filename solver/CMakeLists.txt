# The DEM-BPM solver library. Knows nothing of gRPC or SQLite.
#   model/      BPMCAL_HD laws (header-only; also compiled by nvcc)
#   structure/  packing, bond generation, structure statistics
#   backend/cpu neighbour search, integration, walls (OpenMP, deterministic)
#   scenario/   compaction and dynamic protocols, stop rules, outputs
#               (spec validation and the stability limit live in common/formats)
#   io/         VTK snapshots, progress lines (spec files and CSV/JSON writers: common/formats)
#   cli/        bpmcal-sim
# Sources are globbed per folder so that each folder's owner adds files without editing here.
file(GLOB BPMCAL_SOLVER_SRCS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/structure/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/backend/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/backend/cpu/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cc)
list(FILTER BPMCAL_SOLVER_SRCS EXCLUDE REGEX "_test\\.cc$")

# The CPU backend's SIMD packs (backend/cpu/simd.h) need -fno-math-errno for their square roots
# to become vector instructions (std::sqrt must otherwise be able to set errno); the results
# are the same correctly rounded values. -Wno-psabi: the 8-wide packs are passed by value only
# inside the flattened AVX-512 kernels (GCC notes an ABI change for such arguments).
file(GLOB BPMCAL_CPU_BACKEND_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/backend/cpu/*.cc)
set_source_files_properties(${BPMCAL_CPU_BACKEND_SRCS} PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-Wno-psabi")

add_subdirectory(model)  # bpmcal_model (header-only laws; also used by common/formats)

add_library(bpmcal_solver STATIC ${BPMCAL_SOLVER_SRCS})
target_include_directories(bpmcal_solver PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_solver PUBLIC bpmcal_model bpmcal_proto bpmcal_formats bpmcal_base
                      absl::status absl::statusor absl::strings OpenMP::OpenMP_CXX)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/bpmcal_sim.cc)
  add_executable(bpmcal-sim ${CMAKE_CURRENT_SOURCE_DIR}/cli/bpmcal_sim.cc
                            ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_command.cc
                            ${CMAKE_CURRENT_SOURCE_DIR}/cli/bed_command.cc)
  target_link_libraries(bpmcal-sim PRIVATE bpmcal_solver)
  # `bpmcal-sim plot` falls back to the source tree's tools/bpmcal-plot (plot_command.h).
  target_compile_definitions(bpmcal-sim PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  install(PROGRAMS ${CMAKE_SOURCE_DIR}/tools/bpmcal-plot TYPE BIN)
endif()

# The model laws must compile unchanged under nvcc (the CUDA backend's contract).
if(BPMCAL_HAVE_CUDA AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/backend/cuda/CMakeLists.txt)
  add_subdirectory(backend/cuda)
endif()
if(BPMCAL_HAVE_CUDA AND TARGET bpmcal-sim AND TARGET bpmcal_cuda)
  target_link_libraries(bpmcal-sim PRIVATE bpmcal_cuda)  # bpmcal-sim run --backend cuda
  target_compile_definitions(bpmcal-sim PRIVATE BPMCAL_WITH_CUDA=1)
endif()
