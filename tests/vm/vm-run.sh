#!/usr/bin/env bash
# Runs a shell script inside a small Linux VM that has SocketCAN: Debian's generic kernel under
# qemu-system-x86_64 (TCG, or KVM where /dev/kvm exists), a busybox initramfs with can-utils, the
# build's programs and their shared libraries, the shipped configs, and vcan0 and vcan1 up.
#
#   tests/vm/vm-run.sh [--timeout SECONDS] SCRIPT [FILE...]
#
# Copies SCRIPT and the FILEs into the guest's working directory, runs `sh SCRIPT` there (the
# build's programs on PATH), prints its output (stdout and stderr) on standard output and exits
# with SCRIPT's exit status. What SCRIPT writes to ./out/ comes back to ./vm-out/ (emptied first).
# A kernel panic, a hang past the timeout (default 300 s), a guest that stops without reporting or
# a VM that cannot start is a failure with a line on stderr saying which: exit 125 (124 for the
# timeout), never 0. Programs come from BUILD_DIR (default build/release under the repository):
# BUILD_DIR/bin/juggler and BUILD_DIR/bin/juggler-* (not the test executables), the data from
# BUILD_DIR/share/juggler. The kernel (resolved through the package linux-image-amd64 with
# `apt-get download`) and its modules are cached in BUILD_DIR/vm/, downloaded once.
# Environment: VM_CPUS (2), VM_MEMORY_MB (1536), VM_KEEP=1 keeps the work directory.
# docs/can.md says how this is used and what the guest contains.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
timeout_s=300
usage() { echo "usage: tests/vm/vm-run.sh [--timeout SECONDS] SCRIPT [FILE...]" >&2; exit 64; }
fail() { echo "vm-run: $*" >&2; exit 125; }

while [ $# -gt 0 ]; do
  case $1 in
    --timeout) [ $# -ge 2 ] || usage; timeout_s=$2; shift 2 ;;
    --timeout=*) timeout_s=${1#--timeout=}; shift ;;
    -h|--help) sed -n '2,19p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    -*) usage ;;
    *) break ;;
  esac
done
[ $# -ge 1 ] || usage
[[ $timeout_s =~ ^[0-9]+$ ]] && [ "$timeout_s" -gt 0 ] || { echo "vm-run: --timeout: expected a whole number of seconds > 0, got $timeout_s" >&2; exit 64; }
script=$1; shift
[ -f "$script" ] || { echo "vm-run: SCRIPT: no file $script" >&2; exit 64; }
for f in "$@"; do [ -e "$f" ] || { echo "vm-run: FILE: no file $f" >&2; exit 64; }; done

build_dir=${BUILD_DIR:-$repo/build/release}
[[ $build_dir = /* ]] || build_dir=$PWD/$build_dir
[ -d "$build_dir/bin" ] || fail "BUILD_DIR $build_dir has no bin/ (build first: cmake --build --preset release)"
for tool in qemu-system-x86_64 apt-get dpkg-deb depmod ldd flock timeout truncate tar xz; do
  command -v "$tool" >/dev/null || fail "$tool not found (scripts/install-deps.sh installs qemu-system-x86, busybox-static, can-utils, kmod)"
done
busybox=/bin/busybox
[ -x "$busybox" ] && { ldd "$busybox" 2>&1 || true; } | grep -q "not a dynamic" ||
  fail "$busybox is missing or not statically linked (install busybox-static)"
for tool in cansend candump cangen canplayer; do
  command -v "$tool" >/dev/null || fail "$tool not found (install can-utils)"
done

# ---- the kernel and its CAN modules, cached in the build tree ----
cache=$build_dir/vm
mkdir -p "$cache"
modules_wanted="can can_raw can_dev vcan virtio_pci virtio_blk"
exec 9>"$cache/.lock"
flock 9
if [ ! -f "$cache/kernel/ready" ]; then
  echo "vm-run: fetching the kernel (linux-image-amd64) into $cache (once)" >&2
  dl=$(mktemp -d "$cache/fetch.XXXXXX")
  trap 'rm -rf "$dl"' EXIT
  if ! (cd "$dl" && apt-get -q -o APT::Sandbox::User=root download linux-image-amd64 >&2); then
    # A machine whose package lists were never fetched knows no linux-image-amd64 yet.
    if [ "$(id -u)" -eq 0 ]; then apt-get update -qq >&2 || true; fi
    (cd "$dl" && apt-get -q -o APT::Sandbox::User=root download linux-image-amd64 >&2) ||
      fail "apt-get download linux-image-amd64 failed (package lists? network?)"
  fi
  meta=$(ls "$dl"/linux-image-amd64_*.deb)
  real=$(dpkg-deb -f "$meta" Depends | tr ',|' '\n\n' | sed 's/[ (].*//' | grep -m1 -E '^linux-image-[0-9].*-amd64$' || true)
  [ -n "$real" ] || fail "linux-image-amd64 depends on no linux-image-*-amd64 package ($(dpkg-deb -f "$meta" Depends))"
  (cd "$dl" && apt-get -q -o APT::Sandbox::User=root download "$real" >&2) || fail "apt-get download $real failed"
  kver=${real#linux-image-}
  dpkg-deb -x "$dl/${real}"_*.deb "$dl/root"
  # The package ships no modules.dep (depmod makes it on installation): make it here.
  depmod -b "$dl/root" "$kver" || fail "depmod failed for $kver"
  moddir=$dl/root/lib/modules/$kver
  rm -rf "$cache/kernel.new" && mkdir -p "$cache/kernel.new/modules"
  cp "$dl/root/boot/vmlinuz-$kver" "$cache/kernel.new/vmlinuz"
  # The uncompressed ELF kernel boots through qemu's PVH entry and skips the xz decompression,
  # which costs seconds under TCG; the bzImage stays as the fallback.
  xz_at=$(grep -abo $'\xfd7zXZ\x00' "$cache/kernel.new/vmlinuz" | head -1 | cut -d: -f1 || true)
  if [ -n "$xz_at" ]; then
    tail -c +$((xz_at + 1)) "$cache/kernel.new/vmlinuz" | xz -dcq > "$cache/kernel.new/vmlinux" 2>/dev/null || true
    head -c 4 "$cache/kernel.new/vmlinux" 2>/dev/null | grep -q ELF || rm -f "$cache/kernel.new/vmlinux"
  fi
  # Each wanted module after what it needs (modules.dep lists a module's dependencies, deepest last).
  : > "$cache/kernel.new/modules.load"
  for m in $modules_wanted; do
    line=$(awk -v m="$m" '{ k = $1; sub(/:$/, "", k); n = k; sub(/.*\//, "", n); sub(/\.ko.*$/, "", n);
                             gsub(/-/, "_", n); if (n == m) { print; exit } }' "$moddir/modules.dep")
    [ -n "$line" ] || fail "module $m is not in $real"
    key=${line%%:*}
    deps=${line#*:}
    for f in $(echo $deps | tr ' ' '\n' | tac) "$key"; do
      grep -qxF "$f" "$cache/kernel.new/modules.load" && continue
      mkdir -p "$cache/kernel.new/modules/$(dirname "$f")"
      cp "$moddir/$f" "$cache/kernel.new/modules/$f"
      echo "$f" >> "$cache/kernel.new/modules.load"
    done
  done
  echo "$real" > "$cache/kernel.new/package"
  rm -rf "$cache/kernel" && mv "$cache/kernel.new" "$cache/kernel"
  touch "$cache/kernel/ready"
  rm -rf "$dl"
  trap - EXIT
fi
flock -u 9

# ---- the initramfs: busybox, can-utils, the build's programs and their libraries, the job ----
work=$(mktemp -d "${TMPDIR:-/tmp}/vm-run.XXXXXX")
cleanup() { [ "${VM_KEEP:-0}" = 1 ] && echo "vm-run: kept $work" >&2 || rm -rf "$work"; }
trap cleanup EXIT
root=$work/root
mkdir -p "$root"/{bin,sbin,etc,proc,sys,dev,tmp,work,opt/juggler/bin,opt/juggler/share,lib/modules,usr/bin}
cp "$busybox" "$root/bin/busybox"
copy_with_libs() {  # FILE DEST: the file and every shared library ldd resolves for it
  cp -L "$1" "$2"
  { ldd "$1" 2>/dev/null || true; } | awk '/=> \//{print $3} /^\t\/[^ ]+ \(/{print $1}' | while read -r lib; do
    [ -e "$root$lib" ] && continue
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
}
for tool in cansend candump cangen canplayer; do copy_with_libs "$(command -v "$tool")" "$root/usr/bin/"; done
programs=()
for p in "$build_dir"/bin/juggler "$build_dir"/bin/juggler-*; do
  [ -x "$p" ] && [ -f "$p" ] || continue
  copy_with_libs "$p" "$root/opt/juggler/bin/"
  programs+=("$(basename "$p")")
done
[ ${#programs[@]} -gt 0 ] || fail "no programs in $build_dir/bin (juggler, juggler-*)"
[ -d "$build_dir/share/juggler" ] && cp -r "$build_dir/share/juggler" "$root/opt/juggler/share/"
cp -r "$cache/kernel/modules" "$root/lib/modules/kernel-modules"
cp "$cache/kernel/modules.load" "$root/etc/modules.load"
cp "$script" "$root/work/"
for f in "$@"; do cp -r "$f" "$root/work/"; done
script_name=$(basename "$script")
cat > "$root/init" <<EOF
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/opt/juggler/bin:/usr/bin:/bin:/sbin HOME=/work TMPDIR=/tmp
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
mkdir -p /dev/shm /dev/pts; mount -t tmpfs shm /dev/shm; mount -t tmpfs tmp /tmp; mount -t devpts pts /dev/pts
stty -F /dev/ttyS1 raw -echo 2>/dev/null
# Reports through the output disk's .vm-status, then to qemu's isa-debug-exit port (0xf4): qemu
# exits with 2*V+1, so a kernel panic or a power-off (exit 0) never reads as a pass.
report() {
  mkdir -p /report && echo "\$1" > /report/.vm-status
  cd /work; [ -d out ] && cp -r out /report/out
  (cd /report && tar -cf /dev/vda .vm-status \$( [ -d out ] && echo out ))
  sync
  v=\$2; [ "\$v" -gt 127 ] && v=127
  printf "\\\\\$(printf %03o "\$v")" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
  sleep 2; echo "vm-init: the exit port did not stop qemu" > /dev/console; poweroff -f
}
setup_failed() { echo "vm-init: set-up failed: \$*" > /dev/console; report "setup-failed \$*" 126; }
for m in \$(cat /etc/modules.load); do
  insmod /lib/modules/kernel-modules/\$m 2>/dev/console || setup_failed "insmod \$m"
done
ip link set lo up
# 4 MiB socket buffers: a TCG guest on a loaded host can stall for most of a second (seen: 0.7 s at
# load 7.5), and the default 208 KiB holds about 280 CAN frames.
sysctl -qw net.core.rmem_max=16777216 net.core.rmem_default=4194304 || setup_failed "sysctl rmem"
for i in 0 1; do
  ip link add dev vcan\$i type vcan && ip link set up vcan\$i || setup_failed "vcan\$i"
done
[ -b /dev/vda ] || setup_failed "no output disk /dev/vda"
echo "vm-init: ready after \$(cut -d' ' -f1 /proc/uptime) s" > /dev/console
cd /work
sh ./$script_name > /dev/ttyS1 2>&1 < /dev/null
status=\$?
echo "vm-init: script exited \$status after \$(cut -d' ' -f1 /proc/uptime) s" > /dev/console
report "status \$status" \$status
EOF
chmod +x "$root/init"
(cd "$root" && find . -mindepth 1 | sed 's|^\./||' | "$busybox" cpio -o -H newc 2>/dev/null) > "$work/initrd.cpio"

# ---- boot ----
truncate -s 512M "$work/out.img"
accel=(-accel tcg -cpu max)
[ -r /dev/kvm ] && [ -w /dev/kvm ] && accel=(-accel kvm -cpu host)
kernel=$cache/kernel/vmlinuz
[ -f "$cache/kernel/vmlinux" ] && kernel=$cache/kernel/vmlinux
start_ms=$(( $(date +%s%N) / 1000000 ))
set +e
timeout -k 5 "$timeout_s" qemu-system-x86_64 "${accel[@]}" -machine pc -smp "${VM_CPUS:-2}" -m "${VM_MEMORY_MB:-1536}" \
  -nodefaults -no-reboot -display none -monitor none \
  -kernel "$kernel" -initrd "$work/initrd.cpio" \
  -append "console=ttyS0 panic=-1 quiet loglevel=4 rdinit=/init" \
  -serial "file:$work/console.log" -chardev stdio,id=script,signal=on -serial chardev:script \
  -drive "file=$work/out.img,format=raw,if=virtio" \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 < /dev/null
rc=$?
set -e
elapsed_ms=$(( $(date +%s%N) / 1000000 - start_ms ))
elapsed=$((elapsed_ms / 1000)).$(printf %03d $((elapsed_ms % 1000)))
console_tail() { echo "--- guest console (last 30 lines) ---" >&2; tail -n 30 "$work/console.log" >&2 || true; }
if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
  console_tail; echo "vm-run: timeout: the guest ran past ${timeout_s} s (hang?) and was killed" >&2; exit 124
fi
if grep -q "Kernel panic" "$work/console.log" 2>/dev/null; then
  console_tail; fail "the guest kernel panicked"
fi
if [ $rc -eq 0 ]; then
  console_tail; fail "the guest stopped without reporting a status (qemu exit 0: a panic, reboot or power-off)"
fi
if [ ! -s "$work/console.log" ]; then
  fail "the VM could not start: qemu exit $rc before the kernel printed anything (qemu's message above)"
fi
if [ $((rc % 2)) -eq 0 ]; then
  console_tail; fail "qemu failed (exit $rc): the VM could not start or crashed"
fi
rm -rf ./vm-out
mkdir -p "$work/report"
tar -xf "$work/out.img" -C "$work/report" 2>/dev/null || { console_tail; fail "the guest's output disk holds no report"; }
status_line=$(cat "$work/report/.vm-status" 2>/dev/null || true)
[ -d "$work/report/out" ] && cp -r "$work/report/out" ./vm-out
ready=$(grep -o 'ready after [0-9.]* s' "$work/console.log" | head -1 || true)
echo "vm-run: ${ready:+guest $ready, }qemu ran ${elapsed} s ($( [ "${accel[1]}" = kvm ] && echo KVM || echo TCG ))" >&2
case $status_line in
  "status "*)
    status=${status_line#status }
    [ $(( (status > 127 ? 127 : status) * 2 + 1 )) -eq $rc ] ||
      fail "the guest's report (status $status) disagrees with its exit port (qemu exit $rc)"
    exit "$status" ;;
  "setup-failed "*) console_tail; fail "guest ${status_line}" ;;
  *) console_tail; fail "the guest reported no status (qemu exit $rc)" ;;
esac
