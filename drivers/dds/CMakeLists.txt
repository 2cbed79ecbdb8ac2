# The ball tracker and the juggler's state over Cyclone DDS (Debian cyclonedds-dev 0.10).
enable_language(C)
find_package(CycloneDDS 0.10 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED)
find_program(JUGGLER_IDLC idlc REQUIRED)

# IDL -> C with Cyclone's idlc at build time, into build/.../gen/juggler/dds/wire/.
set(dds_gen_root ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(dds_gen_dir ${dds_gen_root}/juggler/dds/wire)
file(MAKE_DIRECTORY ${dds_gen_dir})
set(dds_gen_sources)
foreach(idl ball juggler_state)
  add_custom_command(
    OUTPUT ${dds_gen_dir}/${idl}.c ${dds_gen_dir}/${idl}.h
    COMMAND ${JUGGLER_IDLC} -l c -o ${dds_gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/idl/${idl}.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idl/${idl}.idl
    COMMENT "idlc ${idl}.idl"
    VERBATIM)
  list(APPEND dds_gen_sources ${dds_gen_dir}/${idl}.c)
endforeach()

# The generated type support: C, Cyclone's own code style, outside our warning flags.
add_library(juggler_dds_types STATIC ${dds_gen_sources})
target_include_directories(juggler_dds_types PUBLIC ${dds_gen_root})
target_link_libraries(juggler_dds_types PUBLIC CycloneDDS::ddsc)
set_target_properties(juggler_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(juggler_dds STATIC
  src/ball_publisher.cpp
  src/ball_source.cpp
  src/domain.cpp
  src/params.cpp
  src/sample_check.cpp
  src/state_publisher.cpp
  src/state_reader.cpp
)
target_include_directories(juggler_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_dds PUBLIC juggler_hal juggler_clock juggler_dds_types PRIVATE yaml-cpp juggler_warnings)

# The pure sample check alone (no DDS), for the fuzzer.
add_library(juggler_dds_check STATIC src/sample_check.cpp)
target_include_directories(juggler_dds_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_dds_check PUBLIC juggler_hal PRIVATE juggler_warnings)

# The ball topic from the command line: interoperability tests between processes, the latency bench.
add_executable(juggler-dds-ball tools/dds_ball_tool.cpp)
target_link_libraries(juggler-dds-ball PRIVATE juggler_dds CLI11::CLI11 juggler_warnings)

# The juggler's live state from the command line: `juggler-dds-state watch`.
add_executable(juggler-dds-state tools/dds_state_tool.cpp)
target_link_libraries(juggler-dds-state PRIVATE juggler_dds juggler_cfg juggler_core CLI11::CLI11
  juggler_warnings)
install(TARGETS juggler-dds-ball juggler-dds-state RUNTIME DESTINATION bin)
