# libFuzzer targets (issue 7): built only with -DBPMCAL_FUZZ=ON and clang; scripts/fuzz.sh
# configures, builds and runs them for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BPMCAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
foreach(name spec result)
  add_executable(bpmcal_fuzz_${name} ${name}_fuzz.cc)
  target_link_libraries(bpmcal_fuzz_${name} PRIVATE bpmcal_solver)
  target_link_options(bpmcal_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
