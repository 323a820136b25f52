# Spec files, writers, staged output folders, the doc's example and bpmcal-sim end to end.
# All fast (< 10 s together on 2 cores).
add_executable(io_test spec_file_test.cc writers_test.cc staged_dir_test.cc docs_example_test.cc
                       progress_test.cc json_syntax_test.cc bed_file_test.cc)
target_link_libraries(io_test PRIVATE bpmcal_solver bpmcal_formats GTest::gmock GTest::gtest_main)
target_compile_definitions(io_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(io_test PROPERTIES LABELS unit)

if(TARGET bpmcal-sim)
  add_executable(cli_test cli_test.cc)
  target_link_libraries(cli_test PRIVATE bpmcal_solver GTest::gmock GTest::gtest_main)
  target_compile_definitions(cli_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              BPMCAL_SIM="$<TARGET_FILE:bpmcal-sim>")
  add_dependencies(cli_test bpmcal-sim)
  gtest_discover_tests(cli_test PROPERTIES LABELS unit)
endif()

# MUSEN import against MUSEN's own fixture (tests/fixtures/musen) and through bpmcal-sim.
if(TARGET bpmcal-sim)
  add_executable(musen_import_test musen_import_test.cc)
  target_link_libraries(musen_import_test PRIVATE bpmcal_solver GTest::gmock GTest::gtest_main)
  target_compile_definitions(musen_import_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                       BPMCAL_SIM="$<TARGET_FILE:bpmcal-sim>")
  add_dependencies(musen_import_test bpmcal-sim)
  gtest_discover_tests(musen_import_test PROPERTIES LABELS unit)
endif()
