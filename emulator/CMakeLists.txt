# The emulator's own parts (fault injection, real-time pacing, the emulated world, its config and
# run); its robot-side protocol is drivers/fri (FriServer).
add_library(juggler_emu_faults STATIC
  ball_faults.cpp
  link_faults.cpp
  rt_pacer.cpp
)
# Included as "emulator/...".
target_include_directories(juggler_emu_faults PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(juggler_emu_faults PUBLIC juggler_hal PRIVATE juggler_warnings)

# The program needs the drivers, the hil section readers, the sim section, the platform (real-time
# set-up, interrupts) and what the programs share (command line, JSON, exit statuses).
if(TARGET juggler_fri AND TARGET juggler_dds AND TARGET juggler_can AND TARGET juggler_hil_config
   AND TARGET juggler_sim_config)
  add_library(juggler_emu STATIC
    emulator.cpp
    emulator_config.cpp
    fri_tap.cpp
    world.cpp
  )
  target_link_libraries(juggler_emu PUBLIC juggler_emu_faults juggler_core juggler_sim juggler_sim_config
    juggler_cfg juggler_fri juggler_dds juggler_can juggler_hil_config juggler_common juggler_platform
    Threads::Threads PRIVATE juggler_can_config juggler_warnings)

  add_executable(juggler-emulator main.cpp)
  target_link_libraries(juggler-emulator PRIVATE juggler_emu CLI11::CLI11 juggler_warnings)
endif()
if(TARGET juggler-emulator)
  install(TARGETS juggler-emulator RUNTIME DESTINATION bin)
endif()
