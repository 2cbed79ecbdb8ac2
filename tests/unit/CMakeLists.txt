add_subdirectory(rt_core)
add_subdirectory(cfg)
add_subdirectory(sim_backend)
add_subdirectory(drivers)
