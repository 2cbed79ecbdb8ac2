# Drivers: each folder is optional so branches can land one at a time.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fri/CMakeLists.txt)
  add_subdirectory(fri)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
