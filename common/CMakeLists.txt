# Code shared by the client, the coordinator and the workers that is not the solver.
add_subdirectory(experiment)
# Prometheus text format and the HTTP responder of --metrics-listen (coordinator, worker).
add_subdirectory(metrics)
