#!/usr/bin/env bash
# The motors on a real GPIO chip, and the sounds on a real sound card (snd-aloop). Debian
# 12's kernel has no gpio-sim, so this boots that
# kernel under qemu (TCG: no KVM needed) with the host's root file system shared read-only
# over 9p, loads tests/vm/gpio_recorder.ko (built here against the kernel's headers: a
# GPIO chip that logs every line change with its time) and runs the GpioChip tests of the
# unit-test binary on it, through the character device and libgpiod as on the board, and
# the AlsaLoopback test on the loopback card.
#   run_gpio_vm.sh SOURCE_DIR UNIT_TEST_BINARY INTEGRATION_TEST_BINARY WORK_DIR
set -euo pipefail
source_dir=$1 unit_tests=$(realpath "$2") integration_tests=$(realpath "$3") work=$4
mkdir -p "$work"
work=$(realpath "$work")

headers=$(ls -d /usr/src/linux-headers-*-amd64 2>/dev/null | sort -V | tail -1)
if [ -z "$headers" ]; then
  echo "run_gpio_vm: no linux-headers-*-amd64 (scripts/deps installs linux-headers-amd64)" >&2
  exit 1
fi
version=${headers#/usr/src/linux-headers-}

# The kernel those headers are for, unpacked from its package (not installed).
kernel=$work/kernel-$version
if [ ! -f "$kernel/boot/vmlinuz-$version" ]; then
  (cd "$work" && apt-get download "linux-image-$version" > /dev/null 2>&1)
  rm -rf "$kernel.partial"
  dpkg-deb -x "$work"/linux-image-"$version"_*.deb "$kernel.partial"
  mv "$kernel.partial" "$kernel"
fi

# The recording GPIO chip, built out of tree.
rm -rf "$work/module" && mkdir -p "$work/module"
cp "$source_dir/tests/vm/gpio_recorder.c" "$source_dir/tests/vm/Kbuild" "$work/module/"
make -s -C "$headers" M="$work/module" modules > "$work/module.log" 2>&1 ||
  { cat "$work/module.log" >&2; exit 1; }

# An initramfs: busybox, the virtio and 9p modules in load order, the chip, and an init
# that mounts the host's tree, runs the tests in it and powers off.
initramfs=$work/initramfs
rm -rf "$initramfs" && mkdir -p "$initramfs"/{bin,dev,proc,sys,host,modules}
cp /bin/busybox "$initramfs/bin/busybox"
modules=(  # each after what it depends on (its modinfo "depends=")
  drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_legacy_dev
  drivers/virtio/virtio_pci_modern_dev drivers/virtio/virtio_pci fs/netfs/netfs
  fs/fscache/fscache net/9p/9pnet net/9p/9pnet_virtio fs/9p/9p
  sound/soundcore sound/core/snd sound/core/snd-timer sound/core/snd-pcm sound/drivers/snd-aloop
)
for m in "${modules[@]}"; do
  cp "$kernel/lib/modules/$version/kernel/$m.ko" "$initramfs/modules/"
done
cp "$work/module/gpio_recorder.ko" "$initramfs/modules/"
cat > "$initramfs/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc && mount -t sysfs sys /sys && mount -t devtmpfs dev /dev
for m in ${modules[*]##*/}; do insmod /modules/\$m.ko || echo "init: cannot load \$m"; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro host /host
mount -t proc proc /host/proc && mount -t sysfs sys /host/sys && mount -t devtmpfs dev /host/dev
# Scratch space in the guest: not over /tmp, where the build being tested may live.
mkdir -p /host/dev/shm && mount -t tmpfs shm /host/dev/shm
insmod /modules/gpio_recorder.ko
echo "init: GPIO chips: \$(ls /dev/gpiochip*)"
echo "init: sound cards: \$(cat /proc/asound/cards | tr -s ' ' | head -1)"
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ \\
  STEPGUARD_GPIO_CHIP=gpio-recorder STEPGUARD_ALSA_LOOPBACK=Loopback \\
  "$unit_tests" --gtest_color=no --gtest_filter='GpioChip*:AlsaLoopback*'
echo "init: tests exited \$?"
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ STEPGUARD_GPIO_CHIP=gpio-recorder \\
  "$integration_tests" --gtest_color=no --gtest_filter='HapticWalk*'
echo "init: walk exited \$?"
echo o > /proc/sysrq-trigger
sleep 10
INIT
chmod +x "$initramfs/init"
(cd "$initramfs" && find . | busybox cpio -o -H newc 2> /dev/null) | gzip -1 > "$work/initramfs.gz"

timeout 900 qemu-system-x86_64 -accel tcg -cpu max -m 1024 -smp 2 -nographic -no-reboot \
  -kernel "$kernel/boot/vmlinuz-$version" -initrd "$work/initramfs.gz" \
  -append "console=ttyS0 panic=-1 loglevel=4" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on \
  > "$work/console.log" 2>&1 || true
tr -d '\r' < "$work/console.log" | grep -E "^(\[|cue to|player|init:|centre motor)" | grep -v "^\[ *[0-9]*\.[0-9]*\]" || true
grep -q "init: tests exited 0" "$work/console.log" && grep -q "\[  PASSED  \] 4 tests" "$work/console.log" &&
  grep -q "init: walk exited 0" "$work/console.log" && grep -q "\[  PASSED  \] 1 test" "$work/console.log"
