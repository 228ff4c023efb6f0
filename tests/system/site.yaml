# The system test's site file (tests/system/guest_test.sh installs it as
# /etc/stepguard/stepguard.yaml, @CHIP@ replaced by the recording GPIO chip's name): the
# VM's rig, two vivid cameras at 320x180, the cues on the snd-aloop card and on three
# lines of the recording GPIO chip. The reload check edits the tilt_deg line.
# vivid's two test patterns are no stereo rig: the calibration check (rightly) finds their
# rows out of line and raises its fault before any other cue, so it is off here, as in the
# device VM (tests/vm/run_device_vm.sh); tests/cli/calibration_health_test.sh tests it.
source:
  type: v4l2
  calibration_file: /etc/stepguard/vivid-calibration.yaml
camera:
  left_device: /dev/video0
  right_device: /dev/video1
  pixel_format: grey
  width_px: 320
  height_px: 180
  fps: 30
  pair_tolerance_ms: 17
rectifier:
  width_px: 320
  height_px: 180
mount:
  tilt_deg: 38.0
audio:
  device: "hw:Loopback,0,0"
haptics:
  chip: "@CHIP@"
  left_line: 0
  centre_line: 1
  right_line: 2
calibration_check:
  enabled: false
