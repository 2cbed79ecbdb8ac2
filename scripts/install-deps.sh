#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds, runs and tests with. Idempotent; works as
# root or through sudo. Nothing is downloaded from anywhere but Debian's archive.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsimbody-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox
  slurm-wlm munge              # the campaign's Slurm array-job test (tests/integration/slurm_campaign_test.sh)
  python3 python3-yaml protobuf-compiler chromium libjs-three   # the hostile suite: PyYAML, protoc (tests/hil)
  nanopb libnanopb-dev python3-protobuf clang libclang-rt-14-dev  # drivers/fri; fuzz preset
  cyclonedds-dev cyclonedds-tools
  qemu-system-x86 busybox-static can-utils kmod xz-utils  # the VM runner (tests/vm/vm-run.sh): SocketCAN inside qemu
  libmujoco-dev                # sim_backend: the second physics engine (sim.engine: mujoco)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
