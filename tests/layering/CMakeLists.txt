# The dependency rules of docs/architecture.md, checked over the whole source tree, and the
# checker's own tests on fake trees. python3 (standard library only).
find_program(BPMCAL_PYTHON3 python3 REQUIRED)
add_test(NAME layering.check
         COMMAND ${BPMCAL_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/check-layering.py
                 --root ${CMAKE_SOURCE_DIR})
add_test(NAME layering.checker_test
         COMMAND ${BPMCAL_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering_test.py)
set_tests_properties(layering.check layering.checker_test PROPERTIES LABELS unit TIMEOUT 60)

# Every tracked C++/CUDA file follows .clang-format (issue 9: checked in CI, not by hand).
find_program(BPMCAL_GIT git)
find_program(BPMCAL_CLANG_FORMAT clang-format)
if(BPMCAL_GIT AND BPMCAL_CLANG_FORMAT AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  add_test(NAME format.check COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-format.sh)
  # 600 s: one clang-format process per file; on the loaded 2-core VM 120 s was not enough.
  set_tests_properties(format.check PROPERTIES LABELS unit TIMEOUT 600)
endif()
