mount:
  camera_height_m: 0.8
  tilt_deg: 35
rectifier:
  width_px: 320
  height_px: 240
source:
  type: replay
  path: /tmp/walk
