# bpmcal_experiment: CSV reading, start detection, grid averaging, hash, import (all fast).
add_executable(experiment_test csv_test.cc start_detection_test.cc grid_test.cc import_test.cc)
target_link_libraries(experiment_test PRIVATE bpmcal_experiment GTest::gmock GTest::gtest_main)
gtest_discover_tests(experiment_test PROPERTIES LABELS unit)
