# drivers/fri: the FRI 1.x-compatible protocol (codec over nanopb, framing), the client (the HAL
# arm for hil/lab) and the robot-side endpoint the emulator serves.
find_package(nanopb CONFIG REQUIRED)
# Run the generator directly: its shebang is the system python3, which has the protobuf module
# (a python3 earlier on the PATH may not).
find_program(JUGGLER_NANOPB_GENERATOR NAMES nanopb_generator.py nanopb_generator
             HINTS /usr/bin NO_CACHE REQUIRED)

set(_fri_proto_dir ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(_fri_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${_fri_gen_dir}/fri.pb.c ${_fri_gen_dir}/fri.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fri_gen_dir}
  COMMAND ${JUGGLER_NANOPB_GENERATOR} -q -I ${_fri_proto_dir} -D ${_fri_gen_dir}
          -f ${_fri_proto_dir}/fri.options ${_fri_proto_dir}/fri.proto
  DEPENDS ${_fri_proto_dir}/fri.proto ${_fri_proto_dir}/fri.options
  COMMENT "nanopb: generating fri.pb.c/h"
  VERBATIM)

# Generated C code in its own target, without the project's fatal warnings.
add_library(juggler_fri_proto STATIC ${_fri_gen_dir}/fri.pb.c)
target_include_directories(juggler_fri_proto SYSTEM PUBLIC ${_fri_gen_dir})
target_link_libraries(juggler_fri_proto PUBLIC nanopb::protobuf-nanopb-static)
set_target_properties(juggler_fri_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(juggler_fri STATIC
  src/codec.cpp
  src/framing.cpp
  src/fri_client.cpp
  src/fri_server.cpp
  src/time_sync.cpp
  src/udp.cpp)
target_include_directories(juggler_fri PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_fri
  PUBLIC juggler_hal juggler_clock
  PRIVATE juggler_fri_proto juggler_warnings)
