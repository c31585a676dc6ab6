robot:
  body_mass_kg: 1.062
  wheel_mass_kg: 0.022
  body_pitch_inertia_kgm2: 0.00376
  body_yaw_inertia_kgm2: 0.0005234
  wheel_radius_m: 0.04025
  com_height_m: 0.14
  baseline_m: 0.206
  encoder_counts_per_rev: 979.62
  gravity_mps2: 9.81

motors:
  left:
    resistance_ohm: 6.1
    torque_constant_nm_per_a: 0.278
    friction_nms_per_rad: 2.82e-05
    stall_torque_nm: 0.56
    no_load_speed_radps: 42.76
    nominal_voltage_v: 12.0
    inertia_kgm2: 0.0012
    motor_polarity: 1
    encoder_polarity: 1
  right:
    resistance_ohm: 5.9
    torque_constant_nm_per_a: 0.281
    friction_nms_per_rad: 2.79e-05
    stall_torque_nm: 0.54
    no_load_speed_radps: 42.56
    nominal_voltage_v: 12.0
    inertia_kgm2: 0.0012
    motor_polarity: 1
    encoder_polarity: 1

control:
  dt_s: 0.01
  controller: pid
  pid:
    theta:
      kp: 3.0
      ki: 14.0
      kd: 0.05
      tf_s: 0.02
    phi:
      kp: 0.005
      ki: 0.001
      kd: 0.01
      tf_s: 0.05
    heading:
      kp: 0.4
      ki: 0.0
      kd: 0.03
      tf_s: 0.02
    theta_trim_rad: 0.0
  lqr:
    q: [50.0, 10.0, 1000.0, 0.1]
    r: 500.0
  limits:
    duty_max: 1.0
    tip_angle_rad: 0.85

