# tools/bpmcal-plot and `bpmcal-sim plot` on small generated folders: the PNG and SVG files are
# checked (PNG signature and size, SVG parsed as XML, its curves, points and axis labels); and
# `bpmcal-sim run --vtk`: the .pvd collections and .vtp files parsed, counts checked.
# Needs Debian's /usr/bin/python3 with python3-matplotlib (scripts/install-deps.sh).
add_executable(plot_sample_run sample_run.cc)
target_link_libraries(plot_sample_run PRIVATE bpmcal_solver)
if(TARGET bpmcal-sim)
  add_test(NAME bpmcal_plot_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py
                   --sample $<TARGET_FILE:plot_sample_run>
                   --tool ${CMAKE_SOURCE_DIR}/tools/bpmcal-plot
                   --sim $<TARGET_FILE:bpmcal-sim>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/work
                   --source ${CMAKE_SOURCE_DIR})
  set_tests_properties(bpmcal_plot_test PROPERTIES LABELS integration TIMEOUT 600)
endif()
