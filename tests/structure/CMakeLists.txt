# Structure generators: packing, bonds by gap, statistics, determinism. Fast (< 2 s).
add_executable(structure_test random_test.cc packing_test.cc bonds_test.cc agglomerate_test.cc
               spatial_order_test.cc)
target_link_libraries(structure_test PRIVATE bpmcal_solver GTest::gmock GTest::gtest_main)
gtest_discover_tests(structure_test PROPERTIES LABELS unit)
