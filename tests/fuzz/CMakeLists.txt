# Fuzz targets. (On the dds branch only the DDS one; merging with the fri branch's file: keep
# theirs and add the include below.)
include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)
