# Driver tests; each folder only when its driver is in the tree.
if(TARGET juggler_fri)
  add_subdirectory(fri)
endif()
if(TARGET juggler_dds)
  add_subdirectory(dds)
endif()
