# Cross build for aarch64 (arm64) Linux with Debian's cross compilers (crossbuild-essential-arm64).
# Libraries come as Debian's multiarch -dev:arm64 packages (Multi-Arch: same, under
# /usr/lib/aarch64-linux-gnu); libyaml-cpp-dev is not Multi-Arch: same, so scripts/install-deps.sh
# unpacks its arm64 package into a sysroot of its own (JUGGLER_AARCH64_SYSROOT). Eigen is header-only
# (the native package serves), and the code generators (nanopb, Cyclone's idlc) run natively.
# Tests run under qemu-aarch64 (qemu-user-static) through CMAKE_CROSSCOMPILING_EMULATOR, so
# `ctest --preset aarch64` works on the x86-64 build machine.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(JUGGLER_AARCH64_SYSROOT /opt/juggler-aarch64-sysroot CACHE PATH
    "arm64 libraries unpacked by scripts/install-deps.sh aarch64 (yaml-cpp)")
# Packages: the arm64 ones under /usr/lib/aarch64-linux-gnu, the sysroot's, and the
# architecture-independent configs (Eigen, CLI11) under /usr/share.
list(APPEND CMAKE_PREFIX_PATH ${JUGGLER_AARCH64_SYSROOT}/usr)
set(CMAKE_FIND_ROOT_PATH ${JUGGLER_AARCH64_SYSROOT} /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)   # generators are native
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# -L: the guest's loader and libc; the multiarch libraries under /usr/lib/aarch64-linux-gnu and
# the sysroot's are found through the binaries' RPATH.
find_program(JUGGLER_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${JUGGLER_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
