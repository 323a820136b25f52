# `cmake --install build [--prefix P]` lays out an installation the deploy files expect:
#   P/bin/                      bpmcal-coordinator, bpmcal-worker, bpmcal, bpmcal-sim
#   P/lib/systemd/system/       the systemd units (paths rewritten to P at install time)
#   P/share/doc/bpmcal/         README.md and docs/*.md (the units' Documentation=)
#   P/share/bpmcal/deploy/      Slurm script, Kubernetes manifest, Containerfile, TLS drop-in,
#                               example environment files
#   P/share/bpmcal/examples/    the example specs
# The default prefix /usr/local matches the units as written in the source tree; systemd
# searches /usr/local/lib/systemd/system. Set BPMCAL_SYSTEMD_UNITDIR to install units elsewhere.
include(GNUInstallDirs)
set(BPMCAL_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "Where units go, relative to the install prefix (or absolute)")

set(_bpmcal_programs bpmcal-coordinator bpmcal-worker bpmcal bpmcal-sim)
foreach(t ${_bpmcal_programs})
  if(TARGET ${t})
    install(TARGETS ${t} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

# Units (and the TLS drop-in, which goes to share/bpmcal/deploy: installing it into the unit
# directory would switch TLS on for everyone): /usr/local/{bin,share/doc} in the source are rewritten to the prefix given at install
# time (so `cmake --install build --prefix /opt/bpmcal` gives units that run /opt/bpmcal/bin/...).
set(_bpmcal_units
    ${CMAKE_CURRENT_SOURCE_DIR}/systemd/bpmcal-coordinator.service
    ${CMAKE_CURRENT_SOURCE_DIR}/systemd/bpmcal-worker@.service
    ${CMAKE_CURRENT_SOURCE_DIR}/systemd/bpmcal-worker-cpu.service)
install(CODE "set(BPMCAL_UNITS \"${_bpmcal_units}\")
set(BPMCAL_DEPLOY_REWRITE \"${CMAKE_CURRENT_SOURCE_DIR}/systemd/bpmcal-coordinator-tls.conf\")
set(BPMCAL_DEPLOYDIR \"${CMAKE_INSTALL_DATAROOTDIR}/bpmcal/deploy\")
set(BPMCAL_UNITDIR \"${BPMCAL_SYSTEMD_UNITDIR}\")
set(BPMCAL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
set(BPMCAL_DOCDIR \"${CMAKE_INSTALL_DATAROOTDIR}/doc/bpmcal\")"
        COMPONENT service)
install(SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/install_units.cmake COMPONENT service)

install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/bpmcal)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/bpmcal
        FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "*.svg")
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/README.md
              ${CMAKE_CURRENT_SOURCE_DIR}/systemd/coordinator.env.example
              ${CMAKE_CURRENT_SOURCE_DIR}/systemd/worker.env.example
              ${CMAKE_CURRENT_SOURCE_DIR}/k8s/bpmcal.yaml
              ${CMAKE_CURRENT_SOURCE_DIR}/container/Containerfile
        DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bpmcal/deploy)
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/slurm/bpmcal-workers.sbatch
        DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bpmcal/deploy)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bpmcal/examples)
