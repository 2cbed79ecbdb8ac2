add_library(juggler_hal INTERFACE)
target_include_directories(juggler_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_hal INTERFACE Eigen3::Eigen)
