# Config loading and strict validation (yaml-cpp). Start-up only. Knows no backend: each backend
# reads its own section with the public tree reader (include/juggler/cfg/tree.hpp).
file(GLOB JUGGLER_CFG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(juggler_cfg STATIC ${JUGGLER_CFG_SOURCES})
target_include_directories(juggler_cfg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_cfg PUBLIC juggler_core juggler_hal Eigen3::Eigen
  PRIVATE juggler_posture yaml-cpp juggler_warnings)

# The data files (configs, robot models, scenarios, DDS XML, ...) are found at run time beside
# the binary: <bindir>/../share/juggler (README "Data files"). Copy them there in the build tree
# (build/<preset>/share/juggler next to build/<preset>/bin) and install them there.
file(GLOB_RECURSE JUGGLER_DATA_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.yaml ${CMAKE_CURRENT_SOURCE_DIR}/*.xml ${CMAKE_CURRENT_SOURCE_DIR}/*.dbc)
list(FILTER JUGGLER_DATA_FILES EXCLUDE REGEX "^(src|include)/")
foreach(data_file IN LISTS JUGGLER_DATA_FILES)
  configure_file(${data_file} ${CMAKE_BINARY_DIR}/share/juggler/${data_file} COPYONLY)
endforeach()
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION share/juggler
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.xml" PATTERN "*.dbc"
  PATTERN "src" EXCLUDE PATTERN "include" EXCLUDE)
