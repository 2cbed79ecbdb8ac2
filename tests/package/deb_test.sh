#!/usr/bin/env bash
# The Debian package on a clean Debian 12 (issue 18, acceptance 5): the .deb builds from the build
# tree (CPack); it holds what docs/rt-pc.md says, conffiles and no maintainer scripts; it installs
# with `apt-get install ./juggler_*.deb` into a fresh minbase bookworm root made here (debootstrap
# from the Debian archive this machine's apt uses); there, from the installed files alone and with
# no environment set, `--check-config` passes for every installed config, a 5 s simulated juggle
# with --log writes the CSV, the plot and the replay page; then, with systemd added to the root,
# `systemd-analyze verify` accepts the unit's instances and none is enabled; an edited conffile
# survives reinstalling and removing the package.
# Needs root and the network to the archive; skipped (77) without root. About 3-5 minutes.
# usage: deb_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
root="$work/root"

say() { echo "deb_test: $*"; }
fail() { echo "deb_test: FAIL: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || { say "SKIP: needs root (debootstrap, chroot)"; exit 77; }
for tool in debootstrap dpkg-deb chroot mount umount systemd-analyze apt-get; do
  command -v "$tool" >/dev/null || fail "$tool not found (scripts/install-deps.sh installs it)"
done

# Nothing is ever removed below $root while something is mounted there.
mounted_under() { awk -v r="$1" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts; }
unmount_all() {
  local m
  for m in $(mounted_under "$root" | sort -r); do umount -l "$m" || true; done
}
remove_root() {
  unmount_all
  [ -z "$(mounted_under "$root")" ] || fail "still mounted under $root: $(mounted_under "$root")"
  rm -rf "$root"
}
trap unmount_all EXIT
in_root() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 "$@"; }

# --- 1. the package
remove_root
rm -rf "$work"
mkdir -p "$work/control"
rm -f "$build"/juggler_*.deb
say "building the package"
cmake --build "$build" --target package > "$work/package.log" 2>&1 ||
  { tail -30 "$work/package.log" >&2; fail "cmake --build $build --target package"; }
debs=("$build"/juggler_*_amd64.deb)
[ ${#debs[@]} -eq 1 ] && [ -f "${debs[0]}" ] || fail "expected one $build/juggler_VERSION_amd64.deb, got ${debs[*]}"
deb=${debs[0]}
version=$(dpkg-deb -f "$deb" Version)
[ "$(basename "$deb")" = "juggler_${version}_amd64.deb" ] || fail "file name $(basename "$deb") for version $version"
say "built $(basename "$deb") ($(du -k "$deb" | cut -f1) KiB)"

dpkg-deb -e "$deb" "$work/control"
dpkg-deb -c "$deb" | awk '{ print $6 }' | sed 's,^\./,/,' > "$work/files.txt"
depends=$(dpkg-deb -f "$deb" Depends)
say "Depends: $depends"
# dpkg-shlibdeps' share (the C++ runtime, Simbody, yaml-cpp, Cyclone DDS, MuJoCo) and what it
# cannot see (the plot, the replay page's three.js).
for dep in libc6 libstdc++6 libsimbody3.7 libyaml-cpp0.7 libddsc0debian libmujoco2.2.2 \
           "gnuplot-nox | gnuplot" libjs-three; do
  case ", $depends," in *", $dep"[\ ,]*) ;; *) fail "Depends lacks $dep: $depends" ;; esac
done
for f in /usr/bin/juggler /usr/bin/juggler-emulator /usr/bin/juggler-dds-state /usr/bin/juggler-dds-ball \
         /usr/bin/juggler-can-ball /usr/share/juggler/sim.yaml /usr/share/juggler/robots/iiwa14.yaml \
         /usr/share/juggler/robots/iiwa7.yaml /usr/share/juggler/dds/network.xml \
         /usr/share/doc/juggler/README.md /usr/share/doc/juggler/docs/rt-pc.md \
         /lib/systemd/system/juggler@.service /etc/juggler/lab.yaml; do
  grep -qx "$f" "$work/files.txt" || fail "the package lacks $f"
done
etc_files=$(grep '^/etc/juggler/.*\.yaml$' "$work/files.txt" | sort)
[ "$(sort "$work/control/conffiles")" = "$etc_files" ] ||
  fail "conffiles ($(tr '\n' ' ' < "$work/control/conffiles")) are not the /etc/juggler configs ($(echo $etc_files))"
for script in preinst postinst prerm postrm config triggers; do
  [ ! -e "$work/control/$script" ] || fail "the package has a $script (it must not enable or start anything)"
done
say "contents, conffiles and no maintainer scripts: ok"

# --- 2. a clean Debian 12 root, from the archive this machine's apt uses
sources=$(apt-get indextargets --format '$(SITE) $(RELEASE) $(COMPONENT)' 'Created-By: Packages' \
            'Architecture: amd64' | awk '$2 ~ /^bookworm(-updates|-security)?$/' | sort -u)
mirror=$(awk '$2 == "bookworm" { print $1; exit }' <<< "$sources")
[ -n "$mirror" ] || fail "no bookworm archive in this machine's apt sources"
eval "$(apt-config shell proxy Acquire::http::Proxy)"  # the host's apt proxy, if it has one
if [ -n "${proxy:-}" ]; then export http_proxy=$proxy; fi
say "debootstrap --variant=minbase bookworm from $mirror"
start=$SECONDS
if ! debootstrap --variant=minbase bookworm "$root" "$mirror" > "$work/debootstrap.log" 2>&1; then
  say "debootstrap failed once; again ($(tail -1 "$work/debootstrap.log"))"
  remove_root
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$work/debootstrap.log" 2>&1 ||
    { tail -20 "$work/debootstrap.log" >&2; fail "debootstrap"; }
fi
say "root made in $((SECONDS - start)) s"
awk '{ print "deb", $1, $2, $3 }' <<< "$sources" > "$root/etc/apt/sources.list"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
if [ -n "${proxy:-}" ]; then echo "Acquire::http::Proxy \"$proxy\";" > "$root/etc/apt/apt.conf.d/90proxy"; fi
echo force-unsafe-io > "$root/etc/dpkg/dpkg.cfg.d/unsafe-io"  # a throw-away root: no fsync
mount -t proc proc "$root/proc"

# --- 3. apt-get install ./juggler_*.deb: Depends alone must bring what the programs need
cp "$deb" "$root/tmp/"
start=$SECONDS
in_root apt-get update -qq > "$work/apt.log" 2>&1 || { cat "$work/apt.log" >&2; fail "apt-get update in the root"; }
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
  "./tmp/$(basename "$deb")" >> "$work/apt.log" 2>&1 </dev/null ||
  { tail -30 "$work/apt.log" >&2; fail "apt-get install ./$(basename "$deb")"; }
say "installed with its dependencies in $((SECONDS - start)) s ($(grep -c '^Setting up' "$work/apt.log") packages set up)"
rm -f "$root/tmp/$(basename "$deb")"

# --- 4. every installed config checks, with no environment and no --data-dir
configs=$(cd "$root" && ls etc/juggler/*.yaml usr/share/juggler/*.yaml usr/share/juggler/scenarios/*.yaml)
n=0
for c in $configs; do
  case "$(basename "$c")" in emulator*) prog=juggler-emulator ;; *) prog=juggler ;; esac
  if ! in_root "$prog" --check-config "/$c" > "$work/check.out" 2> "$work/check.err"; then
    fail "$prog --check-config /$c in the root: $(cat "$work/check.err")"
  fi
  if [ -s "$work/check.err" ]; then
    grep -v "warning:" "$work/check.err" >&2 && fail "$prog --check-config /$c: unexpected stderr"
    say "  /$c: ok, $(head -1 "$work/check.err")"
  fi
  n=$((n + 1))
done
[ $n -ge 10 ] || fail "only $n installed configs checked"
grep -q "^base: /usr/share/juggler/sim.yaml" "$root/etc/juggler/lab.yaml" ||
  fail "/etc/juggler/lab.yaml does not base on the installed sim.yaml"
say "--check-config of $n installed configs: ok"

# --- 5. a 5 s simulated juggle from the installed files alone
set +e
in_root juggler --config /usr/share/juggler/sim.yaml --duration 5 --log /tmp/run \
  --summary /tmp/run/summary.json > "$work/juggle.out" 2> "$work/juggle.err"
status=$?
set -e
[ $status -eq 0 ] || fail "the 5 s juggle in the root exited $status: $(tail -5 "$work/juggle.err")"
for f in telemetry.csv juggle.png replay.html summary.json; do
  [ -s "$root/tmp/run/$f" ] || fail "the juggle in the root wrote no (or an empty) /tmp/run/$f"
done
[ ! -s "$root/tmp/run/juggle.png.gnuplot.log" ] || say "gnuplot said: $(head -1 "$root/tmp/run/juggle.png.gnuplot.log")"
grep -q '"real_time_factor"' "$root/tmp/run/summary.json" || fail "summary.json has no real_time_factor"
rows=$(($(wc -l < "$root/tmp/run/telemetry.csv") - 1))
say "5 s juggle: $(head -1 "$work/juggle.out"); $rows telemetry rows, plot $(du -k "$root/tmp/run/juggle.png" | cut -f1) KiB, replay page $(du -k "$root/tmp/run/replay.html" | cut -f1) KiB"

# --- 6. the unit: systemd added to the root; verify the instances; none enabled by the package
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends systemd \
  >> "$work/apt.log" 2>&1 </dev/null || { tail -20 "$work/apt.log" >&2; fail "apt-get install systemd"; }
for instance in $(cd "$root/etc/juggler" && ls *.yaml | sed 's/\.yaml$//'); do
  in_root systemd-analyze verify "juggler@$instance.service" > "$work/verify.out" 2>&1 ||
    { cat "$work/verify.out" >&2; fail "systemd-analyze verify juggler@$instance.service"; }
  [ ! -s "$work/verify.out" ] || { cat "$work/verify.out" >&2; fail "systemd-analyze verify juggler@$instance.service warns"; }
  state=$(in_root systemctl is-enabled "juggler@$instance.service" 2>&1 || true)
  [ "$state" = disabled ] || fail "juggler@$instance.service is $state after installing, expected disabled"
done
if find "$root/etc/systemd" -name 'juggler@*' | grep -q .; then
  fail "installing enabled a unit: $(find "$root/etc/systemd" -name 'juggler@*')"
fi
grep -q "^ExecStart=/usr/bin/juggler --config /etc/juggler/%i.yaml --log /var/log/juggler/%i" \
  "$root/lib/systemd/system/juggler@.service" || fail "ExecStart does not run /etc/juggler/%i.yaml with --log"
say "systemd-analyze verify of juggler@{$(cd "$root/etc/juggler" && ls *.yaml | sed 's/\.yaml$//' | paste -sd,)}.service: ok; none enabled"

# --- 7. conffiles: an edit survives reinstalling the package, and removing it (until a purge)
cp "$deb" "$root/tmp/"
echo "# edited on this PC" >> "$root/etc/juggler/lab.yaml"
in_root dpkg -i "/tmp/$(basename "$deb")" > "$work/dpkg.log" 2>&1 </dev/null || { cat "$work/dpkg.log" >&2; fail "dpkg -i again"; }
tail -1 "$root/etc/juggler/lab.yaml" | grep -qx "# edited on this PC" || fail "reinstalling replaced the edited /etc/juggler/lab.yaml"
in_root dpkg --remove juggler >> "$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log" >&2; fail "dpkg --remove juggler"; }
[ ! -e "$root/usr/bin/juggler" ] || fail "dpkg --remove left /usr/bin/juggler"
tail -1 "$root/etc/juggler/lab.yaml" | grep -qx "# edited on this PC" || fail "dpkg --remove took the edited /etc/juggler/lab.yaml"
say "conffiles: an edited /etc/juggler/lab.yaml survives reinstalling and removing the package"

unmount_all
remove_root
say "all checks passed"
