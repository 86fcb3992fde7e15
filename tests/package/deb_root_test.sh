#!/usr/bin/env bash
# Issue 14, must-show 2: the dgkit-payload .deb in a fresh Debian 12 root (docs/packaging.md).
#   deb_root_test.sh BUILD_DIR
# BUILD_DIR is a configured and built amd64 tree (dglogd, dgsim, dgkit, the man pages). The test
#  1. packs dgkit-payload twice with CPack (Debian revisions 1 and 2) and makes a revision 3 whose
#     default configuration differs (as a maintainer's change of the default would);
#  2. unpacks a minimal bookworm root (debootstrap --variant=minbase, cached as a tarball in
#     $DGKIT_DEB_ROOT_CACHE, default ~/.cache/dgkit; made on the first run) into a fresh directory;
#  3. installs revision 1 with apt from the local file (its dependencies from the mirror of the
#     root), checks the user, the directories and their owners, the conffile, and runs
#     `dglogd --check-config /etc/dglogd/dglogd.toml`;
#  4. runs the installed dglogd as the dglogd user: on the installed default configuration (no
#     device: it writes its run and exits 0), on the replay HAL paced at the real rate for 4 s then
#     SIGTERM (exit 0, an undamaged log), and at full speed over the same dgsim flight: the same
#     record streams as the build tree's dglogd;
#  5. edits the configuration, upgrades to revision 2 (edit kept, no prompt), then to revision 3
#     (edit kept, the new default beside it as .dpkg-dist);
#  6. purges: no file of the package, no /etc/dglogd, no /var/lib/dglogd, no dglogd user or group.
# Exit 77 (CTest: skipped) with the reason when it cannot run here (not root, no debootstrap, no
# chroot/mount permission, no mirror for the first debootstrap).
set -euo pipefail

build=$(cd "${1:?usage: deb_root_test.sh BUILD_DIR}" && pwd)
# The log reader that checks the logs (default: the build's dgkit).
dgkit=${DGKIT_DGKIT:-$build/ground/dgkit}
skip() {
  echo "SKIP: $*"
  exit 77
}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

[ "$(id -u)" -eq 0 ] || skip "needs root (debootstrap, chroot)"
for tool in debootstrap chroot unshare dpkg-deb cpack jq; do
  command -v "$tool" >/dev/null || skip "$tool is not installed (tools/install-deps.sh)"
done

# A private mount namespace: the /proc and /dev mounts of the root vanish with this process.
if [ -z "${DGKIT_DEB_ROOT_NS:-}" ]; then
  export DGKIT_DEB_ROOT_NS=1
  if ! unshare --mount --propagation private true 2>/dev/null; then
    skip "no mount namespace here (unshare --mount failed)"
  fi
  exec unshare --mount --propagation private "$0" "$@"
fi

t0=$(date +%s%N)
step() {
  local ds=$((($(date +%s%N) - t0) / 100000000))
  echo "[$((ds / 10)).$((ds % 10)) s] $*"
}

work=$build/deb-root-test
rm -rf "$work"
mkdir -p "$work/pkg"
cleanup() {
  if [ -n "${root:-}" ]; then
    umount -l "$root/dev" "$root/proc" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# 1. The packages.
step "cpack: dgkit-payload revisions 1 and 2"
for rev in 1 2; do
  (cd "$work/pkg" && cpack --config "$build/CPackConfig.cmake" -B "$work/pkg/r$rev" \
    -D CPACK_DEBIAN_PACKAGE_RELEASE=$rev -D CPACK_COMPONENTS_ALL="dglogd;dglogd-config" \
    >"$work/pkg/cpack-r$rev.log" 2>&1) || { cat "$work/pkg/cpack-r$rev.log"; fail "cpack failed"; }
done
deb1=$(ls "$work"/pkg/r1/dgkit-payload_*-1_*.deb)
deb2=$(ls "$work"/pkg/r2/dgkit-payload_*-2_*.deb)
version=$(dpkg-deb -f "$deb1" Version)
upstream=${version%-*}
# Revision 3: revision 2 with one more note in the default configuration.
mkdir -p "$work/pkg/r3"
dpkg-deb -R "$deb2" "$work/pkg/r3/tree"
echo "# (revision 3 of the default)" >>"$work/pkg/r3/tree/etc/dglogd/dglogd.toml"
sed -i "s/^Version: .*/Version: $upstream-3/" "$work/pkg/r3/tree/DEBIAN/control"
(cd "$work/pkg/r3/tree" && find . -path ./DEBIAN -prune -o -type f -printf '%P\n' | sort |
  xargs md5sum >DEBIAN/md5sums)
deb3=$work/pkg/r3/dgkit-payload_$upstream-3.deb
dpkg-deb --root-owner-group -b "$work/pkg/r3/tree" "$deb3" >/dev/null
for d in "$deb1" "$deb2" "$deb3"; do step "  $(basename "$d"): $(dpkg-deb -f "$d" Version)"; done

# 2. The fresh root.
cache=${DGKIT_DEB_ROOT_CACHE:-$HOME/.cache/dgkit}
tarball=$cache/debian-bookworm-minbase.tar.gz
mirror=$(sed -n 's/^URIs: *\(http[^ ]*debian\)\/*$/\1/p' /etc/apt/sources.list.d/*.sources \
  2>/dev/null | head -n1)
mirror=${mirror:-http://deb.debian.org/debian}
mkdir -p "$cache"
(
  flock 9
  if [ ! -f "$tarball" ]; then
    step "debootstrap --variant=minbase bookworm from $mirror (cached as $tarball)"
    rm -rf "$cache/bootstrap.tmp"
    debootstrap --variant=minbase bookworm "$cache/bootstrap.tmp" "$mirror" \
      >"$cache/debootstrap.log" 2>&1 || {
      tail -5 "$cache/debootstrap.log"
      rm -rf "$cache/bootstrap.tmp"
      exit 77
    }
    chroot "$cache/bootstrap.tmp" apt-get clean
    tar -C "$cache/bootstrap.tmp" -czf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
    rm -rf "$cache/bootstrap.tmp"
  fi
) 9>"$cache/.lock" || skip "debootstrap failed (no mirror?), see $cache/debootstrap.log"
root=$work/root
mkdir -p "$root"
step "unpack the cached root"
tar -C "$root" -xzf "$tarball"
mount -t proc proc "$root/proc" || skip "cannot mount /proc in the root"
mount --bind /dev "$root/dev" || skip "cannot bind /dev into the root"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# No service starts in the root (there is no systemd running in it).
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod 0755 "$root/usr/sbin/policy-rc.d"
mkdir -p "$root/tmp/debs"
cp "$deb1" "$deb2" "$deb3" "$root/tmp/debs/"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
  DEBIAN_FRONTEND=noninteractive LC_ALL=C.UTF-8 "$@"; }
apt_opts=(-y -q -o Dpkg::Use-Pty=0 -o APT::Install-Recommends=false)
[ ! -e "$root/usr/bin/dglogd" ] || fail "the fresh root already has dglogd"
# Everything in the fresh root before the package: purge must come back to it.
files_before=$(cd "$root" && find etc usr var/lib -xdev \( -path var/lib/apt -o -path \
  var/lib/dpkg -o -path var/cache \) -prune -o -print | sort)

# 3. Install with its dependencies.
step "apt-get update; apt-get install ./$(basename "$deb1")"
in_root apt-get -q update >"$work/apt-update.log" 2>&1 || { cat "$work/apt-update.log"; fail "apt-get update"; }
in_root apt-get "${apt_opts[@]}" install "/tmp/debs/$(basename "$deb1")" >"$work/install1.log" 2>&1 ||
  { tail -30 "$work/install1.log"; fail "apt-get install of revision 1"; }
in_root dpkg-query -W -f='${Status} ${Version}\n' dgkit-payload | grep -qx "install ok installed $version" ||
  fail "dgkit-payload $version is not installed"
in_root getent passwd dglogd | grep -q '^dglogd:x:[0-9]*:[0-9]*:[^:]*:/var/lib/dglogd:/usr/sbin/nologin$' ||
  fail "no system user dglogd with home /var/lib/dglogd and nologin: $(in_root getent passwd dglogd)"
for g in dialout plugdev spi gpio; do in_root getent group "$g" >/dev/null || fail "no group $g"; done
check_owner() {  # path owner:group mode
  local got
  got=$(in_root stat -c '%U:%G %a' "$1") || fail "$1 is missing"
  [ "$got" = "$2 $3" ] || fail "$1 is $got, expected $2 $3"
}
check_owner /var/lib/dglogd dglogd:dglogd 750
check_owner /var/lib/dglogd/runs dglogd:dglogd 750
check_owner /etc/dglogd root:dglogd 750
check_owner /etc/dglogd/dglogd.toml root:dglogd 640
in_root dpkg-query -W -f='${Conffiles}\n' dgkit-payload | grep -q '^ /etc/dglogd/dglogd.toml [0-9a-f]\{32\}$' ||
  fail "/etc/dglogd/dglogd.toml is not a conffile of dgkit-payload"
for f in /usr/bin/dglogd /usr/lib/systemd/system/dglogd.service /usr/lib/sysusers.d/dglogd.conf \
  /usr/lib/tmpfiles.d/dglogd.conf /usr/lib/udev/rules.d/99-dglogd.rules \
  /usr/share/dglogd/layouts/mmq-g.assumed.json /usr/share/doc/dgkit/dglogd.md; do
  [ -f "$root$f" ] || fail "$f is not installed"
done
out=$(in_root dglogd --check-config /etc/dglogd/dglogd.toml 2>&1) || fail "check-config: $out"
[ "$out" = "/etc/dglogd/dglogd.toml: ok" ] || fail "check-config said: $out"
step "installed: $(in_root dpkg-query -W -f='${Package} ${Version} ${Architecture}, depends: ${Depends}' dgkit-payload)"
step "check-config: $out"
# A bad config is still refused by the installed binary, naming the file, line and key.
printf '[logger]\noutput_dir = "/var/lib/dglogd/runs"\nsync_interval_ms = 0\n' >"$root/tmp/bad.toml"
if out=$(in_root dglogd --check-config /tmp/bad.toml 2>&1); then fail "a bad config passed"; fi
echo "$out" | grep -q "^dglogd: /tmp/bad.toml:3:.*'logger.sync_interval_ms'" || fail "bad config said: $out"

# 4. The daemon, as the unit runs it: user dglogd with the device groups, /run/dglogd made for it.
# On the default configuration (no device) dglogd writes its run and stops at once, exit 0.
step "dglogd --config /etc/dglogd/dglogd.toml as dglogd (no device configured)"
mkdir -p "$root/run/dglogd"
in_root chown dglogd:dglogd /run/dglogd
# A simple command (not a function), so that `... &` gives dglogd's own pid (chroot and env exec).
as_dglogd=(chroot --userspec=dglogd:dglogd --groups=dialout,plugdev,spi,gpio "$root"
  /usr/bin/env -i PATH=/usr/bin:/bin)
"${as_dglogd[@]}" /usr/bin/dglogd --config /etc/dglogd/dglogd.toml >"$work/dglogd.out" 2>"$work/dglogd.err" ||
  { cat "$work/dglogd.err"; fail "dglogd --config on the default exited $?"; }
segment=$(in_root find /var/lib/dglogd/runs -name '*.dglog' | head -n1)
[ -n "$segment" ] || fail "no .dglog segment in /var/lib/dglogd/runs"
[ "$(in_root stat -c %U "$segment")" = dglogd ] || fail "$segment is not owned by dglogd"
"$dgkit" info "$root$segment" --json - >"$work/config-run.json" ||
  fail "dgkit info on $segment failed"
[ "$(jq .records "$work/config-run.json")" -ge 1 ] || fail "no record in $segment"
step "  exit 0, $segment: $(jq .records "$work/config-run.json") record(s); $(tr '\n' ' ' <"$work/dglogd.err")"

# The replay HAL in the root, paced at the real rate: a few seconds, then SIGTERM as systemd stops
# it: exit 0 and a log without damage.
"$build/tools/dgsim" --preset smoke --seed 11 --out "$work/sim" >/dev/null 2>&1 || fail "dgsim failed"
cp -r "$work/sim" "$root/tmp/sim"
in_root chown -R dglogd:dglogd /tmp/sim
step "dglogd --replay /tmp/sim --speed 1 as dglogd for 4 s, then SIGTERM"
"${as_dglogd[@]}" /usr/bin/dglogd --replay /tmp/sim --out /var/lib/dglogd/runs/paced --speed 1 \
  >"$work/paced.out" 2>&1 &
pid=$!
sleep 4
kill -0 "$pid" 2>/dev/null || { cat "$work/paced.out"; fail "the paced replay ended before 4 s"; }
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
[ "$rc" -eq 0 ] || { cat "$work/paced.out"; fail "dglogd exited $rc after SIGTERM"; }
"$dgkit" info "$root/var/lib/dglogd/runs/paced" --json - >"$work/paced.json" ||
  fail "dgkit info: the paced log has damage or cannot be read"
paced_imu=$(jq '[.streams[] | select(.type == "imu_raw") | .records] | add // 0' "$work/paced.json")
[ "$paced_imu" -gt 0 ] || fail "no IMU record in the paced replay's log"
step "  exit 0 after SIGTERM; $(jq .records "$work/paced.json") records ($paced_imu IMU) in $(jq .duration_s "$work/paced.json") s; $(tail -n1 "$work/paced.out")"

step "dglogd --replay of the same flight at full speed, against the build tree's dglogd"
"${as_dglogd[@]}" /usr/bin/dglogd --replay /tmp/sim --out /var/lib/dglogd/runs/replay >"$work/replay.out" 2>&1 ||
  { cat "$work/replay.out"; fail "dglogd --replay in the root failed"; }
"$build/firmware/dglogd" --replay "$work/sim" --out "$work/replay-host" >/dev/null 2>&1 ||
  fail "the build tree's dglogd --replay failed"
streams() {
  "$dgkit" info "$1" --json - |
    jq -c '[.streams[] | select(.type != "status") | {type, source, records, bytes}]'
}
in_root_streams=$(streams "$root/var/lib/dglogd/runs/replay")
host_streams=$(streams "$work/replay-host")
[ "$in_root_streams" = "$host_streams" ] ||
  fail "replay streams differ: root $in_root_streams, build tree $host_streams"
[ "$(echo "$in_root_streams" | jq '[.[].records] | add')" -gt 1000 ] || fail "replay logged too little"
step "  same streams: $in_root_streams"

# 5. Upgrades keep the edited configuration.
step "edit the configuration, upgrade to revision 2, then 3 (changed default)"
sed -i 's/^sync_interval_ms = 200 /sync_interval_ms = 100 /' "$root/etc/dglogd/dglogd.toml"
echo "# edited on this payload" >>"$root/etc/dglogd/dglogd.toml"
edited=$(md5sum <"$root/etc/dglogd/dglogd.toml")
grep -q '^sync_interval_ms = 100 ' "$root/etc/dglogd/dglogd.toml" || fail "the edit did not apply"
in_root apt-get "${apt_opts[@]}" install "/tmp/debs/$(basename "$deb2")" >"$work/install2.log" 2>&1 ||
  { tail -30 "$work/install2.log"; fail "upgrade to revision 2"; }
in_root dpkg-query -W -f='${Version}' dgkit-payload | grep -qx "$upstream-2" || fail "not upgraded to -2"
[ "$(md5sum <"$root/etc/dglogd/dglogd.toml")" = "$edited" ] || fail "revision 2 replaced the edit"
[ ! -e "$root/etc/dglogd/dglogd.toml.dpkg-dist" ] || fail "unexpected .dpkg-dist (default unchanged)"
check_owner /etc/dglogd/dglogd.toml root:dglogd 640
in_root apt-get "${apt_opts[@]}" -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold \
  install "/tmp/debs/$(basename "$deb3")" >"$work/install3.log" 2>&1 ||
  { tail -30 "$work/install3.log"; fail "upgrade to revision 3"; }
in_root dpkg-query -W -f='${Version}' dgkit-payload | grep -qx "$upstream-3" || fail "not upgraded to -3"
[ "$(md5sum <"$root/etc/dglogd/dglogd.toml")" = "$edited" ] || fail "revision 3 replaced the edit"
tail -n1 "$root/etc/dglogd/dglogd.toml.dpkg-dist" | grep -qx '# (revision 3 of the default)' ||
  fail "no new default beside the edit (.dpkg-dist)"
out=$(in_root dglogd --check-config /etc/dglogd/dglogd.toml 2>&1) || fail "check-config after upgrade: $out"
step "  edit kept through both upgrades; revision 3's default is dglogd.toml.dpkg-dist"

# 6. Purge.
step "apt-get purge dgkit-payload"
package_files=$(in_root dpkg-query -L dgkit-payload)
in_root apt-get "${apt_opts[@]}" purge dgkit-payload >"$work/purge.log" 2>&1 ||
  { tail -30 "$work/purge.log"; fail "apt-get purge"; }
if in_root dpkg-query -W -f='${Status}' dgkit-payload 2>/dev/null | grep -q installed; then
  fail "dgkit-payload still known to dpkg: $(in_root dpkg-query -W -f='${Status}' dgkit-payload)"
fi
while read -r f; do
  [ -z "$f" ] || [ -d "$root$f" ] || [ ! -e "$root$f" ] || fail "$f is left after purge"
done <<<"$package_files"
for d in /etc/dglogd /var/lib/dglogd /usr/share/dglogd /usr/bin/dglogd; do
  [ ! -e "$root$d" ] || fail "$d is left after purge"
done
! in_root getent passwd dglogd >/dev/null || fail "user dglogd is left after purge"
! in_root getent group dglogd >/dev/null || fail "group dglogd is left after purge"
# Nothing else of ours: what is new against the fresh root belongs to the dependencies apt pulled
# in (still installed: apt does not remove them) or is named here (the device groups, see postrm).
new=$(comm -13 <(echo "$files_before") <(cd "$root" && find etc usr var/lib -xdev \( -path \
  var/lib/apt -o -path var/lib/dpkg -o -path var/cache \) -prune -o -print | sort) |
  grep -i 'dglogd\|dgkit' || true)
[ -z "$new" ] || fail "left after purge: $new"
step "purged: no file, directory, user or group of dglogd left (the groups spi and gpio stay)"
step "PASS"
