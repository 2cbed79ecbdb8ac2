#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds, runs and tests with. Idempotent; works as
# root or through sudo. Nothing is downloaded from anywhere but Debian's archive.
#   scripts/install-deps.sh            the native presets' packages
#   scripts/install-deps.sh aarch64    and the aarch64 cross build's (preset aarch64): the arm64
#                                      architecture, Debian's cross compilers, qemu-user-static,
#                                      the -dev:arm64 packages, yaml-cpp unpacked into a sysroot
set -euo pipefail
want_aarch64=false
case "${1:-}" in
  "") ;;
  aarch64) want_aarch64=true ;;
  *) echo "usage: scripts/install-deps.sh [aarch64]" >&2; exit 64 ;;
esac

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsimbody-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox
  slurm-wlm munge              # the campaign's Slurm array-job test (tests/integration/slurm_campaign_test.sh)
  python3 python3-yaml protobuf-compiler chromium libjs-three   # the hostile suite: PyYAML, protoc (tests/hil)
  nanopb libnanopb-dev python3-protobuf clang libclang-rt-14-dev  # drivers/fri; fuzz preset
  clang-format                 # tests/format_check.sh (ctest Format.ClangFormat)
  cyclonedds-dev cyclonedds-tools
  qemu-system-x86 busybox-static can-utils kmod xz-utils  # the VM runner (tests/vm/vm-run.sh): SocketCAN inside qemu
  libmujoco-dev                # sim_backend: the second physics engine (sim.engine: mujoco)
  dpkg-dev debootstrap systemd  # the Debian package: dpkg-shlibdeps; its test's clean root; systemd-analyze
  rt-tests                     # cyclictest: the timer wake-up floor juggler-latency is compared with (bench/latency_vs_cyclictest.sh)
)

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  as_root=(false)  # reported below if anything is missing
fi

# install_missing PACKAGE...: installs those not installed yet (one apt-get update first).
install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: all $# packages present"
    return 0
  fi
  if [ "${as_root[*]}" = false ]; then
    echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}"
  "${as_root[@]}" apt-get update -qq
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_missing "${packages[@]}"
$want_aarch64 || exit 0

# The aarch64 cross build (toolchain/aarch64.cmake). Multi-Arch: same -dev packages install beside
# the native ones; libyaml-cpp-dev is not, so its arm64 files are unpacked into a sysroot.
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  [ "${as_root[*]}" = false ] && { echo "install-deps: need root or sudo to add the arm64 architecture" >&2; exit 1; }
  "${as_root[@]}" dpkg --add-architecture arm64
fi
install_missing crossbuild-essential-arm64 qemu-user-static file libgtest-dev:arm64 libgmock-dev:arm64 \
  libnanopb-dev:arm64 cyclonedds-dev:arm64
sysroot=/opt/juggler-aarch64-sysroot
if [ ! -e "$sysroot/usr/lib/aarch64-linux-gnu/cmake/yaml-cpp/yaml-cpp-config.cmake" ]; then
  echo "install-deps: unpacking libyaml-cpp-dev:arm64 into $sysroot"
  tmp=$(mktemp -d)
  chmod 0777 "$tmp"  # apt downloads as its _apt user
  (cd "$tmp" && apt-get download -qq libyaml-cpp-dev:arm64 libyaml-cpp0.7:arm64)
  for deb in "$tmp"/*.deb; do "${as_root[@]}" dpkg -x "$deb" "$sysroot"; done
  rm -rf "$tmp"
fi
