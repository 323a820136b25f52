# Deployment files: systemd units (verify, security), the Kubernetes manifest (schema of
# Debian's python3-kubernetes), the Slurm script on a real one-node slurmctld/slurmd.
# Debian's python: the modules come from python3-* packages (scripts/install-deps.sh), so a
# python3 earlier on PATH (pyenv, venv) would not have them.
find_program(BPMCAL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT BPMCAL_DEBIAN_PYTHON)
  set(BPMCAL_DEBIAN_PYTHON python3)
endif()

add_test(NAME deploy_systemd_units
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_systemd_units PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)

add_test(NAME deploy_k8s_manifest
         COMMAND ${BPMCAL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/k8s_test.py
                 ${CMAKE_SOURCE_DIR}/deploy/k8s/bpmcal.yaml)
set_tests_properties(deploy_k8s_manifest PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 60)

if(TARGET bpmcal-coordinator AND TARGET bpmcal-worker AND TARGET bpmcal)
  add_test(NAME deploy_slurm_workers
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh
                   $<TARGET_FILE:bpmcal-coordinator> $<TARGET_FILE:bpmcal-worker>
                   $<TARGET_FILE:bpmcal> ${CMAKE_SOURCE_DIR}/deploy/slurm/bpmcal-workers.sbatch
                   ${CMAKE_SOURCE_DIR}/examples/bonded-pair/spec.json)
  set_tests_properties(deploy_slurm_workers PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                       TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# Metrics, backup and retention against real processes (tests/deploy/service_ops.py).
if(TARGET bpmcal-coordinator AND TARGET bpmcal-worker AND TARGET bpmcal)
  foreach(t metrics backup_prune)
    add_test(NAME ops_${t}
             COMMAND ${BPMCAL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.py
                     $<TARGET_FILE:bpmcal-coordinator> $<TARGET_FILE:bpmcal-worker>
                     $<TARGET_FILE:bpmcal> ${CMAKE_CURRENT_SOURCE_DIR}/tiny_compaction.json)
    set_tests_properties(ops_${t} PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                         TIMEOUT 300)
  endforeach()
endif()

# A job's VTK snapshots as job artifacts, compared with bpmcal-sim run --vtk.
if(TARGET bpmcal-coordinator AND TARGET bpmcal-worker AND TARGET bpmcal AND TARGET bpmcal-sim)
  add_test(NAME ops_vtk_fetch
           COMMAND ${BPMCAL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vtk_fetch_test.py
                   $<TARGET_FILE:bpmcal-coordinator> $<TARGET_FILE:bpmcal-worker>
                   $<TARGET_FILE:bpmcal> $<TARGET_FILE:bpmcal-sim>
                   ${CMAKE_SOURCE_DIR}/examples/coarse-aerogel/spec.json)
  set_tests_properties(ops_vtk_fetch PROPERTIES LABELS integration TIMEOUT 300)
endif()

# The container image built from Debian packages only and its binaries run (docs/deploy.md).
# Long (a whole build inside the image) and opt-in: ctest -L container. Skips (77) with the
# reason when podman or mmdebstrap is missing (scripts/install-deps.sh --container) or no
# container can run on the host.
add_test(NAME deploy_container_image
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/build-container.sh --tag bpmcal:ctest --jobs 2)
set_tests_properties(deploy_container_image PROPERTIES LABELS "container;validate"
                     SKIP_RETURN_CODE 77 TIMEOUT 5400 RUN_SERIAL TRUE)

# docs/physics.md has every section the code cites as "physics.md §N".
add_test(NAME docs_physics_refs
         COMMAND ${BPMCAL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs_refs_test.py
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(docs_physics_refs PROPERTIES LABELS unit TIMEOUT 60)

if(TARGET bpmcal_metrics AND TARGET bpmcal_server_queue)
  add_executable(metrics_unit_test metrics_unit_test.cc)
  target_link_libraries(metrics_unit_test PRIVATE bpmcal_metrics bpmcal_server_queue
                        GTest::gtest_main)
  target_include_directories(metrics_unit_test PRIVATE ${CMAKE_SOURCE_DIR})
  gtest_discover_tests(metrics_unit_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endif()
