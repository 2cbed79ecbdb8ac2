# Drivers for the hil and lab deployments. Each folder is optional while branches land.
add_subdirectory(fri)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds)
  add_subdirectory(dds)
endif()
