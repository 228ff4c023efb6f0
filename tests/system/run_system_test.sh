#!/usr/bin/env bash
# The system test: the .deb installed on a booted Debian 12 and checked from outside.
#
#   tests/system/run_system_test.sh DEB WORK_DIR
#
# Builds (once per package dependency list and kernel) a Debian 12 amd64 root file system
# from Debian's packages with mmdebstrap: systemd, udev, the Debian kernel and exactly the
# packages the .deb depends on, so dpkg -i in the guest needs no network. Boots it under
# qemu (TCG; the image is opened with -snapshot, so every run starts from the same
# system) with a folder shared over 9p that carries the .deb, the out-of-tree GPIO chip
# tests/vm/gpio_recorder.ko, the site configuration for the VM's devices and the driver
# tests/system/guest_test.sh, which a unit of the image starts once systemd is up. The
# guest loads vivid (two cameras), snd-aloop (a sound card) and the GPIO chip, and writes
# one line per check to results.txt in the shared folder; this script prints them and fails
# unless every check passed and the driver finished. Needs root (mmdebstrap's root mode,
# mke2fs -d of a root-owned tree).
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
deb=$(realpath "$1")
work=$2
mkdir -p "$work"
work=$(realpath "$work")
start=$SECONDS

# The tools, and the headers of the archive's current kernel: the metapackage upgraded,
# because Debian drops a point release's kernel from the archive at the next one, and the
# guest's kernel must be the one the GPIO chip is built against.
# (`scripts/deps all` upgrades it before CI's steps start; here apt runs only for what is
# missing, so that nothing installs beside the steps this one runs beside.)
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in mmdebstrap qemu-system-x86 e2fsprogs linux-headers-amd64 build-essential; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# linux-headers-amd64 depends on exactly one linux-headers-VERSION-amd64.
version=$(dpkg-query -W -f='${Depends}' linux-headers-amd64 | tr ',' '\n' |
  sed -n 's/^ *linux-headers-\([^ ]*-amd64\).*/\1/p' | head -1)
headers=/usr/src/linux-headers-$version
[ -d "$headers" ] || { echo "run_system_test: no $headers" >&2; exit 1; }

# What the package depends on, first alternatives, without versions: preinstalled in the
# image so that the guest's dpkg -i has everything (it has no network).
depends=$(dpkg-deb -f "$deb" Pre-Depends Depends | sed 's/^[A-Za-z-]*: //' | tr ',' '\n' |
  sed -e 's/|.*//' -e 's/(.*)//' -e 's/ //g' | grep -v '^$' | sort -u | paste -sd, -)
# The driver uses procps (ps), kmod, udev and alsa-utils (arecord, to hear the cues on the
# loopback card's other side); systemd-sysv boots systemd.
include="systemd-sysv,udev,kmod,procps,alsa-utils,linux-image-$version,$depends"
# Versions too: a package needing newer libraries than an image holds needs a new image.
key=$(echo "$include $(dpkg-deb -f "$deb" Depends) $(sha256sum "$0" | cut -c1-16)" |
  sha256sum | cut -c1-16)
image=$work/debian12-$key.img
if [ ! -f "$image" ]; then
  rm -rf "$work"/debian12-*.img "$work/rootfs"
  echo "run_system_test: building the Debian 12 image ($include)"
  # The guest's driver unit: runs /share/guest_test.sh once the system is up, then powers
  # the machine off whatever happened.
  mmdebstrap --quiet --variant=minbase --include="$include" \
    --customize-hook='echo stepguard-system-test > "$1/etc/hostname"' \
    --customize-hook='cat > "$1/etc/systemd/system/system-test.service" <<UNIT
[Unit]
Description=stepguard system test driver (tests/system/guest_test.sh)
After=systemd-udev-settle.service systemd-journald.service
[Service]
Type=simple
ExecStart=/bin/sh -c "modprobe 9pnet_virtio && mkdir -p /share && mount -t 9p -o trans=virtio,version=9p2000.L share /share && exec /bin/bash /share/guest_test.sh"
ExecStopPost=/bin/systemctl --no-block poweroff
StandardOutput=journal+console
StandardError=journal+console
[Install]
WantedBy=multi-user.target
UNIT
mkdir -p "$1/etc/systemd/system/multi-user.target.wants"
ln -s ../system-test.service "$1/etc/systemd/system/multi-user.target.wants/system-test.service"
echo "/dev/vda / ext4 rw,errors=remount-ro 0 1" > "$1/etc/fstab"' \
    bookworm "$work/rootfs" "deb http://deb.debian.org/debian bookworm main" \
    "deb http://deb.debian.org/debian bookworm-updates main" \
    "deb http://deb.debian.org/debian-security bookworm-security main"
  cp "$work/rootfs/boot/vmlinuz-$version" "$work/rootfs/boot/initrd.img-$version" "$work/"
  mke2fs -q -t ext4 -d "$work/rootfs" "$image.partial" 3G
  rm -rf "$work/rootfs"
  mv "$image.partial" "$image"
fi
echo "run_system_test: image ready after $((SECONDS - start)) s"

# The shared folder: the package, the GPIO chip, the driver and the site's files.
share=$work/share
rm -rf "$share" && mkdir -p "$share"
cp "$deb" "$share/stepguard.deb"
mkdir -p "$work/module"
cp "$source_dir/tests/vm/gpio_recorder.c" "$source_dir/tests/vm/Kbuild" "$work/module/"
make -s -C "$headers" M="$work/module" modules > "$work/module.log" 2>&1 ||
  { cat "$work/module.log" >&2; exit 1; }
# The thread freezer, static: the image has no compiler and needs no C library of its own.
gcc -O2 -Wall -Wextra -Werror -static -o "$share/freeze_thread" "$source_dir/tests/system/freeze_thread.c"
cp "$work/module/gpio_recorder.ko" "$source_dir/tests/system/guest_test.sh" \
  "$source_dir/tests/system/site.yaml" "$source_dir/tests/system/vivid-calibration.yaml" "$share/"

boot=$SECONDS
timeout 3000 qemu-system-x86_64 -accel tcg -cpu max -m 1536 -smp 2 -nographic -no-reboot \
  -kernel "$work/vmlinuz-$version" -initrd "$work/initrd.img-$version" \
  -append "console=ttyS0 root=/dev/vda rw panic=-1 loglevel=4 systemd.show_status=0" \
  -drive "file=$image,format=raw,if=virtio" -snapshot \
  -virtfs "local,path=$share,mount_tag=share,security_model=none" \
  > "$work/console.log" 2>&1 || true
tr -d '\r' < "$work/console.log" > "$work/console.txt"
echo "run_system_test: guest ran $((SECONDS - boot)) s, $((SECONDS - start)) s in all"

if [ ! -f "$share/results.txt" ]; then
  echo "run_system_test: FAILED: the guest wrote no results; its console:" >&2
  tail -60 "$work/console.txt" >&2
  exit 1
fi
cat "$share/results.txt"
status=0
if grep -q '^not ok' "$share/results.txt"; then
  echo "run_system_test: FAILED: $(grep -c '^not ok' "$share/results.txt") checks failed" >&2
  status=1
fi
if ! grep -qx done "$share/results.txt"; then
  echo "run_system_test: FAILED: the driver did not finish; the console's end:" >&2
  tail -40 "$work/console.txt" >&2
  status=1
fi
[ $status -ne 0 ] && [ -f "$share/journal.txt" ] && tail -40 "$share/journal.txt" >&2
echo "run_system_test: $(grep -c '^ok' "$share/results.txt") checks passed"
exit $status
