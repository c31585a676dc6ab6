robot:
  wheel_radius_m: [0.04]
