# The system test's site file (tests/system/guest_test.sh installs it as
# /etc/stepguard/stepguard.yaml, @CHIP@ replaced by the recording GPIO chip's name): the
# VM's rig, two vivid cameras at 320x180, the cues on the snd-aloop card and on three
# lines of the recording GPIO chip. The reload check edits the tilt_deg line.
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
