# bench/musen's converter (our bead as MUSEN input, docs/musen.md "MUSEN's GPU simulator for
# timing"), checked through bpmcal's own MUSEN importer. MUSEN itself is never built here.
if(TARGET bpmcal-sim)
  find_program(BPMCAL_MUSEN_PYTHON python3 REQUIRED)
  add_test(NAME musen_bench_roundtrip
           COMMAND ${BPMCAL_MUSEN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/roundtrip_test.py
                   $<TARGET_FILE:bpmcal-sim> ${CMAKE_SOURCE_DIR})
  set_tests_properties(musen_bench_roundtrip PROPERTIES LABELS unit TIMEOUT 120)
endif()
