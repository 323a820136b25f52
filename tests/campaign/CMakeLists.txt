# Unit tests of server/campaign (objective, simplex, parameter paths, validation, designs).
add_executable(campaign_unit_test campaign_unit_test.cc)
target_link_libraries(campaign_unit_test PRIVATE bpmcal_server_campaign GTest::gtest_main)
target_include_directories(campaign_unit_test PRIVATE ${CMAKE_SOURCE_DIR})
gtest_discover_tests(campaign_unit_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# Bed experiments of campaigns (server/campaign/bed_configs.h); reads tests/fixtures/beds.
add_executable(campaign_beds_test bed_configs_test.cc)
target_link_libraries(campaign_beds_test PRIVATE bpmcal_server_campaign GTest::gtest_main)
target_include_directories(campaign_beds_test PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(campaign_beds_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(campaign_beds_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
