# Physics validation of the kernel through its public API (solver/scenario/run.h):
# impacts vs Hertz, restitution, friction, rolling resistance, momentum, bonded-pair
# oscillations, determinism, end-to-end compaction. Label "physics"; each binary runs in
# seconds. docs/validation.md tabulates theory, tolerance and measured error.
add_library(bpmcal_physics_testing STATIC physics_testing.cc)
target_link_libraries(bpmcal_physics_testing PUBLIC bpmcal_solver GTest::gtest)

set(BPMCAL_PHYSICS_TESTS impact friction momentum bond_oscillation determinism compaction
    oblique_impact history_start walls law_rules rigid_rotation building_blocks beam bed kernel_isa)
foreach(name ${BPMCAL_PHYSICS_TESTS})
  add_executable(physics_${name}_test ${name}_test.cc test_backend.cc)
  target_link_libraries(physics_${name}_test PRIVATE bpmcal_physics_testing GTest::gtest_main)
  gtest_discover_tests(physics_${name}_test
                       TEST_PREFIX "physics."
                       PROPERTIES LABELS physics TIMEOUT 120
                                  # libgomp's spinning barriers stall when ctest -j2 runs two
                                  # multi-threaded tests on 2 cores; passive waits do not.
                                  ENVIRONMENT "OMP_WAIT_POLICY=passive"
                       DISCOVERY_MODE PRE_TEST)
endforeach()
# Packed beds read their fixtures from the source tree.
target_compile_definitions(physics_bed_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The same suite on the CUDA backend (issue 11: "the physics suite runs on both backends where a
# GPU is present"): every source built again, into one binary, with BPMCAL_PHYSICS_ON_CUDA, so
# OnTestBackend (test_backend.cc) hands every run to CreateCudaBackend. Labelled cuda: without a
# GPU the binary skips at set-up. kernel_isa is about the CPU's SIMD kernels and has no twin.
if(BPMCAL_HAVE_CUDA)
  set(cuda_physics_sources test_backend.cc)
  foreach(name ${BPMCAL_PHYSICS_TESTS})
    if(NOT name STREQUAL "kernel_isa")
      list(APPEND cuda_physics_sources ${name}_test.cc)
    endif()
  endforeach()
  add_executable(cuda_physics_test ${cuda_physics_sources})
  target_compile_definitions(cuda_physics_test PRIVATE BPMCAL_PHYSICS_ON_CUDA
                             BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(cuda_physics_test PRIVATE bpmcal_physics_testing bpmcal_cuda
                        GTest::gtest_main)
  gtest_discover_tests(cuda_physics_test
                       TEST_PREFIX "cuda_physics."
                       PROPERTIES LABELS cuda TIMEOUT 300
                                  # test_backend.cc's environment skips the binary at set-up,
                                  # which gtest does not report per test: ctest reads it here.
                                  SKIP_REGULAR_EXPRESSION "no CUDA device: the physics suite"
                       DISCOVERY_MODE PRE_TEST)
endif()
