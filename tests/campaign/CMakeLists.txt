# Unit tests of server/campaign (objective, simplex, parameter paths, validation, designs).
add_executable(campaign_unit_test campaign_unit_test.cc)
target_link_libraries(campaign_unit_test PRIVATE bpmcal_server_campaign GTest::gtest_main)
target_include_directories(campaign_unit_test PRIVATE ${CMAKE_SOURCE_DIR})
gtest_discover_tests(campaign_unit_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
