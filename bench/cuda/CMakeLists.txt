# CUDA batch benchmark (issue 11 §4). Needs the CUDA backend and the tests' scene helpers.
if(NOT BPMCAL_HAVE_CUDA OR NOT TARGET bpmcal_physics_testing)
  return()
endif()
add_executable(bpmcal_bench_cuda bench_cuda.cc)
target_link_libraries(bpmcal_bench_cuda PRIVATE bpmcal_cuda bpmcal_solver bpmcal_physics_testing)

# Large-scene benchmark: 100 paper beads in one scene over the whole device.
add_executable(bpmcal_bench_cuda_large bench_large.cc)
target_link_libraries(bpmcal_bench_cuda_large PRIVATE bpmcal_cuda bpmcal_solver
                      bpmcal_physics_testing)
