# The web dashboard (server/http, docs/dashboard.md): its JSON endpoints, streams and access
# rules in-process (dashboard_test, label unit), and the pages in Debian's headless chromium
# against a real coordinator and worker (dashboard.browser, label integration; SKIPs when
# chromium or python3-websocket is missing).
if(NOT TARGET bpmcal_server_http)
  return()
endif()

add_executable(dashboard_test dashboard_test.cc fake_pool.cc)
target_link_libraries(dashboard_test PRIVATE bpmcal_server_http GTest::gtest_main)
target_include_directories(dashboard_test PRIVATE ${CMAKE_SOURCE_DIR})
gtest_discover_tests(dashboard_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30 TIMEOUT 120)

if(TARGET bpmcal-coordinator AND TARGET bpmcal-worker AND TARGET bpmcal)
  # Debian's python3 (python3-websocket is a Debian package), as tests/deploy does.
  find_program(BPMCAL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT BPMCAL_DEBIAN_PYTHON)
    set(BPMCAL_DEBIAN_PYTHON python3)
  endif()
  add_test(NAME dashboard.browser
           COMMAND ${BPMCAL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py
                   --coordinator $<TARGET_FILE:bpmcal-coordinator>
                   --worker $<TARGET_FILE:bpmcal-worker> --cli $<TARGET_FILE:bpmcal>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(dashboard.browser PROPERTIES LABELS integration TIMEOUT 180
                       SKIP_RETURN_CODE 77 ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
