# The platform both programs' loops stand on: the monotonic clock of the hil and lab deployments
# (juggler_clock, header-only, all the drivers need), the loop thread's real-time set-up
# (SCHED_FIFO, pinning, mlockall) and the SIGINT/SIGTERM scope. Start-up, shutdown and a clock
# read: nothing here runs in the control core.
add_library(juggler_clock INTERFACE)
target_include_directories(juggler_clock INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_clock INTERFACE juggler_hal)

add_library(juggler_platform STATIC src/realtime.cpp src/interrupts.cpp)
target_include_directories(juggler_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_platform PUBLIC juggler_clock juggler_cfg Threads::Threads
  PRIVATE juggler_warnings)
