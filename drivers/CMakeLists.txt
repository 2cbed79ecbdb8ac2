# Drivers: each folder is optional so branches can land one at a time.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fri/CMakeLists.txt)
  add_subdirectory(fri)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)
endif()
# The hil and lab deployments' factory needs the FRI client and both ball sources.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt AND TARGET juggler_fri AND TARGET juggler_dds
   AND TARGET juggler_can AND EXISTS ${PROJECT_SOURCE_DIR}/cfg/include/juggler/cfg/tree.hpp)
  add_subdirectory(hil)
endif()
