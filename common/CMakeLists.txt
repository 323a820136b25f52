# Code shared by the client, the coordinator and the workers that is not the solver.
add_subdirectory(experiment)
