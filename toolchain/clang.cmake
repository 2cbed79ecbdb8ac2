# Native build with the system clang (Debian 12: clang 14; `apt-get install clang`).
set(CMAKE_C_COMPILER clang)
set(CMAKE_CXX_COMPILER clang++)
