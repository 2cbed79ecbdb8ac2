# The emulator's own parts (fault injection, real-time pacing, the emulated world); its
# robot-side protocol is drivers/fri (FriServer).
add_library(juggler_emu STATIC
  ball_faults.cpp
  link_faults.cpp
  rt_pacer.cpp
  world.cpp
)
target_include_directories(juggler_emu PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(juggler_emu PUBLIC juggler_hal juggler_core juggler_sim PRIVATE juggler_warnings)
