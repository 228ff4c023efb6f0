# stepguard row correction
calibration: "0123456789abcdef"
shift_px: 0.625
rotation: 0.001
scale: -0.0002
