# Driver tests; each folder only when its driver is in the tree.
# The label `driver` marks the driver tests (FRI, DDS, the emulator's parts): the TSan step runs them.
if(TARGET juggler_fri)
  add_subdirectory(fri)
endif()
if(TARGET juggler_dds)
  add_subdirectory(dds)
endif()
if(TARGET juggler_can)
  add_subdirectory(can)
endif()
if(TARGET juggler_hil_config)
  add_subdirectory(hil)
endif()
