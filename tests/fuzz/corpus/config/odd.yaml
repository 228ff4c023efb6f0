dropoff:
  t_gl_margin_m: 0.04
  t_rl: 0.3
log:
  level: !!str debug
matcher:
  engine: "guided-bm"
  block_px: [9]
