#!/usr/bin/env bash
# The devices the container does not have, real, in a VM: the motors on a real GPIO chip,
# the sounds on a real sound card (snd-aloop) and two real V4L2 cameras (vivid). Debian
# 12's kernel has no gpio-sim, so this boots that kernel under qemu (TCG: no KVM needed)
# with the host's root file system shared read-only over 9p, loads
# tests/vm/gpio_recorder.ko (built here against the kernel's headers: a GPIO chip that logs
# every line change with its time) and runs, in the guest:
#   - the GpioChip tests of the unit-test binary, through the character device and libgpiod
#     as on the board, and the AlsaLoopback test on the loopback card;
#   - the V4l2Vivid tests on two vivid capture devices: format negotiation and refusal,
#     a held pattern read as a frozen camera,
#     driver timestamps, pairing, and both devices unbound mid-stream and bound again;
#   - the haptic walk (integration binary) on the GPIO chip;
#   - `stepguard run` on the vivid cameras from a config file alone, with the cameras
#     unbound for 1.5 s mid-run: the log must show the loss (FAULT=camera), the fault cue,
#     the return, and pairs flowing after it.
#   run_device_vm.sh SOURCE_DIR UNIT_TEST_BINARY INTEGRATION_TEST_BINARY STEPGUARD WORK_DIR
set -euo pipefail
source_dir=$1 unit_tests=$(realpath "$2") integration_tests=$(realpath "$3")
stepguard=$(realpath "$4") work=$5
mkdir -p "$work"
work=$(realpath "$work")

headers=$(ls -d /usr/src/linux-headers-*-amd64 2>/dev/null | sort -V | tail -1)
if [ -z "$headers" ]; then
  echo "run_device_vm: no linux-headers-*-amd64 (scripts/deps installs linux-headers-amd64)" >&2
  exit 1
fi
version=${headers#/usr/src/linux-headers-}

# The kernel those headers are for, unpacked from its package (not installed), and vimc
# built for it: kept in the cache outside the clone (scripts/cache-dir), so a new clone and
# CI's next run neither download nor build them again.
cache=$(bash "$source_dir/scripts/cache-dir")/vm
mkdir -p "$cache"
kernel=$cache/kernel-$version
if [ ! -f "$kernel/boot/vmlinuz-$version" ]; then
  (cd "$cache" && apt-get download "linux-image-$version" > /dev/null 2>&1)
  rm -rf "$kernel.partial"
  dpkg-deb -x "$cache"/linux-image-"$version"_*.deb "$kernel.partial"
  rm -f "$cache"/linux-image-"$version"_*.deb
  mv "$kernel.partial" "$kernel"
fi

# vimc (the kernel's virtual media-controller camera, which libcamera's vimc pipeline
# drives) is not in Debian's kernel build; its source is, in linux-source: built out of
# tree against the same headers, as the GPIO chip is.
# Per kernel version: a cached module of another kernel does not load (an upgraded
# linux-headers-amd64 brings a new kernel).
vimc=$cache/vimc-$version
if [ ! -f "$vimc/vimc.ko" ]; then
  source_version=$(dpkg-query -W -f='${Version}' "linux-headers-$version")
  rm -rf "$work/linux-source" && mkdir -p "$work/linux-source"
  series=$(echo "$version" | cut -d. -f1,2)  # 6.1.0-58-amd64: linux-source-6.1
  (cd "$work/linux-source" && apt-get download "linux-source-$series=$source_version" > /dev/null 2>&1)
  dpkg-deb --fsys-tarfile "$work"/linux-source/linux-source-*.deb |
    tar -x -C "$work/linux-source" --wildcards './usr/src/linux-source-*.tar.xz'
  tar -xJf "$work"/linux-source/usr/src/linux-source-*.tar.xz -C "$work/linux-source" \
    --wildcards 'linux-source-*/drivers/media/test-drivers/vimc'
  rm -rf "$vimc" && cp -r "$work"/linux-source/linux-source-*/drivers/media/test-drivers/vimc "$vimc"
  rm -rf "$work/linux-source"
  sed 's/obj-$(CONFIG_VIDEO_VIMC)/obj-m/' "$vimc/Makefile" > "$vimc/Kbuild"
  make -s -C "$headers" M="$vimc" modules > "$work/vimc.log" 2>&1 || { cat "$work/vimc.log" >&2; exit 1; }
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
  drivers/media/mc/mc drivers/media/v4l2-core/videodev drivers/media/rc/rc-core
  drivers/media/cec/core/cec drivers/media/v4l2-core/v4l2-dv-timings
  drivers/media/common/v4l2-tpg/v4l2-tpg drivers/media/common/videobuf2/videobuf2-common
  drivers/media/common/videobuf2/videobuf2-v4l2 drivers/media/common/videobuf2/videobuf2-memops
  drivers/media/common/videobuf2/videobuf2-vmalloc
  drivers/media/common/videobuf2/videobuf2-dma-contig
)
for m in "${modules[@]}"; do
  cp "$kernel/lib/modules/$version/kernel/$m.ko" "$initramfs/modules/"
done
cp "$work/module/gpio_recorder.ko" "$initramfs/modules/"
cp "$kernel/lib/modules/$version/kernel/drivers/media/test-drivers/vivid/vivid.ko" "$initramfs/modules/"
cp "$vimc/vimc.ko" "$initramfs/modules/"

# `stepguard run` on the vivid cameras, configured by files alone (the guest's scratch
# space is /dev/shm; these go there through the initramfs).
cat > "$initramfs/vivid.yaml" <<'YAML'
source: {type: v4l2, calibration_file: /dev/shm/vivid-calibration.yaml}
camera: {left_device: /dev/video0, right_device: /dev/video1, pixel_format: grey,
         width_px: 320, height_px: 180, fps: 30, pair_tolerance_ms: 17}
rectifier: {width_px: 320, height_px: 180}
# Two test patterns, not a stereo rig: no rows to check (the check would rightly call
# them out of line beyond its reach, a calibration fault, and no danger cue would come).
calibration_check: {enabled: false}
audio: {enabled: false}
haptics: {enabled: false}
YAML
cat > "$initramfs/vivid-calibration.yaml" <<'YAML'
%YAML:1.0
---
image_width: 320
image_height: 180
K1: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [300., 0., 160., 0., 300., 90., 0., 0., 1.]}
D1: !!opencv-matrix {rows: 1, cols: 5, dt: d, data: [0., 0., 0., 0., 0.]}
K2: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [300., 0., 160., 0., 300., 90., 0., 0., 1.]}
D2: !!opencv-matrix {rows: 1, cols: 5, dt: d, data: [0., 0., 0., 0., 0.]}
R: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [1., 0., 0., 0., 1., 0., 0., 0., 1.]}
T: !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [-0.12, 0., 0.]}
YAML
# `stepguard run` on vimc through libcamera, configured by files alone: one sensor, its
# 624x240 frames read as two 312x240 views side by side.
cat > "$initramfs/vimc.yaml" <<'YAML'
source: {type: libcamera, calibration_file: /dev/shm/vimc-calibration.yaml}
camera: {left_device: "0", layout: side-by-side, pixel_format: bgr24, width_px: 312,
         height_px: 240, fps: 30}
rectifier: {width_px: 312, height_px: 240}
audio: {enabled: false}
haptics: {enabled: false}
YAML
sed -e 's/image_width: 320/image_width: 312/' -e 's/image_height: 180/image_height: 240/' \
  -e 's/160\., 0\., 300\., 90\./155.5, 0., 300., 119.5/g' \
  "$initramfs/vivid-calibration.yaml" > "$initramfs/vimc-calibration.yaml"
# `stepguard run` on OpenNI2's dummy depth camera: it sees a 2 m strip and a small disc on
# no readings, so the service must tell its user it cannot see.
cat > "$initramfs/openni2.yaml" <<'YAML'
source: {type: openni2}
depth: {device: Dummy, width_px: 320, height_px: 240, fps: 30, focal_px: 262.5,
        cx_px: 159.5, cy_px: 119.5}
rectifier: {width_px: 160, height_px: 120}
audio: {enabled: false}
haptics: {enabled: false}
YAML
cat > "$initramfs/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
# wait_for PATTERN FILE: up to 10 min for a line of FILE to match (a loaded CI machine runs
# this guest many times slower than a fixed sleep assumes; the deadline only catches a hang).
wait_for() { for i in \$(seq 3000); do grep -q "\$1" "\$2" && return 0; sleep 0.2; done; return 1; }
mount -t proc proc /proc && mount -t sysfs sys /sys && mount -t devtmpfs dev /dev
for m in ${modules[*]##*/}; do insmod /modules/\$m.ko || echo "init: cannot load \$m"; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro host /host
mount -t proc proc /host/proc && mount -t sysfs sys /host/sys && mount -t devtmpfs dev /host/dev
# Scratch space in the guest: not over /tmp, where the build being tested may live.
mkdir -p /host/dev/shm && mount -t tmpfs shm /host/dev/shm
insmod /modules/gpio_recorder.ko
insmod /modules/vivid.ko n_devs=2 node_types=0x1,0x1
insmod /modules/vimc.ko || echo "init: cannot load vimc"
echo "init: GPIO chips: \$(ls /dev/gpiochip*)"
echo "init: sound cards: \$(cat /proc/asound/cards | tr -s ' ' | head -1)"
echo "init: cameras:" /host/dev/video*
echo "init: media devices:" /host/dev/media*
cp /vivid.yaml /vivid-calibration.yaml /vimc.yaml /vimc-calibration.yaml /openni2.yaml \\
  /host/dev/shm/
# OpenNI2 reads /etc/openni2/OpenNI.ini alone; over it, one naming a repository that holds
# only its DummyDevice driver (with all of Debian's drivers it crashes without USB).
mkdir -p /host/dev/shm/openni2/drivers
cp /host/usr/lib/*/OpenNI2/Drivers/libDummyDevice.so.0 /host/dev/shm/openni2/drivers/
printf '[Drivers]\nRepository=/dev/shm/openni2/drivers\n' > /host/dev/shm/openni2/OpenNI.ini
mount -o bind /host/dev/shm/openni2/OpenNI.ini /host/etc/openni2/OpenNI.ini ||
  echo "init: cannot point OpenNI2 at its dummy driver"
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ \\
  STEPGUARD_GPIO_CHIP=gpio-recorder STEPGUARD_ALSA_LOOPBACK=Loopback \\
  "$unit_tests" --gtest_color=no --gtest_filter='GpioChip*:AlsaLoopback*'
echo "init: tests exited \$?"
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ STEPGUARD_VIVID=vivid.0 \\
  "$unit_tests" --gtest_color=no --gtest_filter='V4l2Vivid*'
echo "init: cameras exited \$?"
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ STEPGUARD_OPENNI2=Dummy \\
  "$unit_tests" --gtest_color=no --gtest_filter='Openni2*'
echo "init: openni2 exited \$?"
chroot /host "$stepguard" run -c /dev/shm/openni2.yaml > /host/dev/shm/openni2-run.log 2>&1 &
wait_for "cue fault" /host/dev/shm/openni2-run.log
kill -INT \$!
wait \$!
echo "init: openni2 run exited \$?"
sed 's/^/openni2 run: /' /host/dev/shm/openni2-run.log
# libcamera lists only devices udev has initialised (udev_enumerate_add_match_is_initialized),
# and learns of removals from udev's monitor: run udevd for it, its database on a tmpfs.
mount -t tmpfs run /host/run
# (systemd's tools refuse to act in a chroot unless told to ignore it.)
chroot /host /usr/bin/env SYSTEMD_IGNORE_CHROOT=1 /lib/systemd/systemd-udevd --daemon
chroot /host /usr/bin/env SYSTEMD_IGNORE_CHROOT=1 /bin/udevadm trigger --action=add
chroot /host /usr/bin/env SYSTEMD_IGNORE_CHROOT=1 /bin/udevadm settle --timeout=30
echo "init: udev initialised:" /host/run/udev/data/c* | cut -c1-200
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ STEPGUARD_VIMC=vimc.0 \\
  LIBCAMERA_LOG_LEVELS=*:WARN "$unit_tests" --gtest_color=no --gtest_filter='LibcameraVimc*'
echo "init: libcamera exited \$?"
chroot /host /usr/bin/env LIBCAMERA_LOG_LEVELS=*:ERROR "$stepguard" run -c /dev/shm/vimc.yaml \\
  > /host/dev/shm/vimc-run.log 2>&1 &
wait_for "info: ready (" /host/dev/shm/vimc-run.log  # a first pair through every stage
kill -INT \$!
wait \$!
echo "init: libcamera run exited \$?"
sed 's/^/libcamera run: /' /host/dev/shm/vimc-run.log
# The cameras first (bound again by the V4l2Vivid test, their nodes handled by udevd).
for i in \$(seq 3000); do [ -e /host/dev/video0 ] && [ -e /host/dev/video1 ] && break; sleep 0.2; done
echo "init: before the run:" /host/dev/video*
chroot /host "$stepguard" run -c /dev/shm/vivid.yaml > /host/dev/shm/run.log 2>&1 &
# Unplug only once the cameras have delivered (a cue from their frames): a fixed sleep lost
# the race on a loaded CI machine, where the service had not yet opened the devices.
wait_for "cue danger" /host/dev/shm/run.log
sleep 1
echo vivid.0 > /sys/bus/platform/drivers/vivid/unbind
sleep 1.5
echo vivid.0 > /sys/bus/platform/drivers/vivid/bind
wait_for "camera back" /host/dev/shm/run.log
sleep 3
kill -INT \$!
wait \$!
echo "init: run exited \$?"
sed 's/^/run: /' /host/dev/shm/run.log
chroot /host /usr/bin/env TMPDIR=/dev/shm TEST_TMPDIR=/dev/shm/ STEPGUARD_GPIO_CHIP=gpio-recorder \\
  "$integration_tests" --gtest_color=no --gtest_filter='HapticWalk*'
echo "init: walk exited \$?"
echo o > /proc/sysrq-trigger
sleep 10
INIT
chmod +x "$initramfs/init"
(cd "$initramfs" && find . | busybox cpio -o -H newc 2> /dev/null) | gzip -1 > "$work/initramfs.gz"

timeout 2700 qemu-system-x86_64 -accel tcg -cpu max -m 1024 -smp 2 -nographic -no-reboot \
  -kernel "$kernel/boot/vmlinuz-$version" -initrd "$work/initramfs.gz" \
  -append "console=ttyS0 panic=-1 loglevel=4" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on \
  > "$work/console.log" 2>&1 || true
tr -d '\r' < "$work/console.log" > "$work/console.txt"
 grep -E "^(\[|cue to|report to|player|init:|centre motor|GREY|YUYV|vivid held|lost|refused|run:|openni2 run:|libcamera run:|OpenNI2|libcamera)" "$work/console.txt" |
  grep -v "^\[ *[0-9]*\.[0-9]*\]" || true
status=0
check() {  # check DESCRIPTION PATTERN: the console must hold a line matching PATTERN
  if ! grep -qE "$2" "$work/console.txt"; then
    echo "run_device_vm: FAILED: $1" >&2
    status=1
  fi
}
check "GPIO and loopback tests" "^init: tests exited 0"
check "five GPIO and loopback tests passed" "^\[  PASSED  \] 5 tests"
check "report to motor edge measured" "^report to first motor edge \(kernel time\): median"
check "report to sound measured" "^report to first sound on the card"
check "V4L2 tests on vivid" "^init: cameras exited 0"
check "four V4L2 tests passed" "^\[  PASSED  \] 4 tests"
check "vivid's held pattern is a frozen camera" "^vivid held still: frozen at pair"
check "OpenNI2 tests on its dummy device" "^init: openni2 exited 0"
check "OpenNI2 streamed the dummy's depth" "^OpenNI2 dummy: .* frames/s"
check "OpenNI2 refused a mode by name" "^refused: Dummy: asked for depth 640x480"
check "stepguard run on OpenNI2 exited cleanly on SIGINT" "^init: openni2 run exited 0"
check "stepguard run read the OpenNI2 device" "^openni2 run: .*pipeline ready.*SOURCE=openni2:Dummy"
check "a depth camera that sees nothing is a fault, not a safe floor" "^openni2 run: .*cue fault"
check "libcamera tests on vimc" "^init: libcamera exited 0"
check "stepguard run on libcamera exited cleanly on SIGINT" "^init: libcamera run exited 0"
check "stepguard run read vimc through libcamera" "^libcamera run: .*pipeline ready.*SOURCE=libcamera:0 PAIRS=live .*WIDTH=312 HEIGHT=240"
check "stepguard run counted libcamera's frames" "^libcamera run: .*cameras stopped \\(PAIRS=[1-9]"
check "two libcamera tests passed" "^\\[  PASSED  \\] 2 tests"
check "haptic walk" "^init: walk exited 0"
check "stepguard run exited cleanly on SIGINT" "^init: run exited 0"
check "stepguard run read the cameras" "^run: .*pipeline ready.*SOURCE=/dev/video0,/dev/video1"
check "stepguard run reported the loss as a fault" "^run: .*camera lost.*FAULT=camera"
# Mid-run, not at startup: the cameras delivered (a cue from their frames) before the loss.
if ! awk '/^run: .*cue danger/ && !cue { cue = NR } /^run: .*camera lost/ && !lost { lost = NR }
          END { exit !(cue && lost && cue < lost) }' "$work/console.txt"; then
  echo "run_device_vm: FAILED: the cameras were not lost mid-run, after frames" >&2
  status=1
fi
check "stepguard run raised the fault cue" "^run: .*CUE=fault"
check "stepguard run saw the cameras return" "^run: .*camera back"
# At least the one loss and its return (a loaded guest can miss frame_timeout_s once more).
check "stepguard run counted the loss and the return" "^run: .*cameras stopped.*LOSSES=[1-9][0-9]* REOPENS=[1-9]"
exit $status
