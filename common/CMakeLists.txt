# Edge code several binaries share (docs/architecture.md): one folder per library.
add_subdirectory(experiment)
add_subdirectory(formats)
add_subdirectory(net)
