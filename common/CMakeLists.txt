# Edge code several binaries share (docs/architecture.md): one folder per library.
add_subdirectory(base)
add_subdirectory(experiment)
add_subdirectory(formats)
# Prometheus text format and the HTTP responder of --metrics-listen (coordinator, worker).
add_subdirectory(metrics)
add_subdirectory(net)
