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
  controller: lqr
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

estimation:
  attitude_crossover_hz: 0.2
  theta_dot_cutoff_hz: 8.0
  phi_dot_cutoff_hz: 10.0
  heading_source: fused
  heading_crossover_hz: 0.1
  bias_time_s: 1.0
  still_gyro_radps: 0.2
  still_accel_mps2: 0.5

safety:
  pickup_lying_angle_rad: 0.6
  pickup_lying_time_s: 0.5
  pickup_upright_angle_rad: 0.1
  pickup_upright_time_s: 0.5
  soft_start_s: 0.3
  saturation_time_s: 1.0
  sensor_timeout_s: 0.05
  stuck_time_s: 0.25
  disagree_angle_rad: 0.35
  disagree_time_s: 0.5
  rc_timeout_s: 1.0
  battery_low_v: 10.5
  battery_min_v: 5.0
  battery_max_v: 17.0

drive:
  rc_deadzone: 0.05
  max_speed_mps: 0.5
  max_turn_rate_radps: 2.0
  max_accel_mps2: 1.0
  max_lean_rad: 0.25

odometry:
  model: arc
  left_wheel_radius_m: 0.0
  right_wheel_radius_m: 0.0
  baseline_m: 0.0
  gyro_bias_radps: 0.0
  gyro_bias_window_s: 1.0

planning:
  max_speed_mps: 0.2
  max_accel_mps2: 0.2
  max_yaw_rate_radps: 1.0
  max_yaw_accel_radps2: 2.0
  position_tolerance_m: 0.005
  heading_tolerance_rad: 0.005
  settle_time_s: 0.5
  segment_timeout_s: 5.0
  cross_track_gain_radpm: 2.0
  max_cross_track_correction_rad: 0.2
  heading:
    kp: 0.3
    ki: 0.3
    kd: 0.01
    tf_s: 0.02
  distance:
    kp: 0.02
    ki: 3e-04
    kd: 0.01
    tf_s: 0.02
  yaw_rate_feedforward: true

sim:
  physics_rate_hz: 1000.0
  ground_contact_angle_rad: 1.45
  body_roll_inertia_kgm2: 0.0003755
  wheel_radius_left_m: 0.0
  wheel_radius_right_m: 0.0
  battery:
    voltage_v: 12.0
    internal_resistance_ohm: 0.0
    capacity_ah: 0.0
    empty_voltage_v: 10.0
    sensor_noise_v: 0.0
  drive:
    coulomb_friction_nm: 0.0
    deadband_duty: 0.0
    backlash_rad: 0.0
    backlash_motor_inertia_fraction: 0.9
  imu:
    offset_x_m: 0.0
    offset_y_m: 0.0
    offset_z_m: 0.1
    gyro_noise_density_radps_rthz: 0.0001745
    gyro_bias_radps: 0.0
    gyro_bias_walk_radps_rts: 0.0
    gyro_full_scale_radps: 34.9066
    accel_noise_density_mps2_rthz: 0.00294
    accel_bias_mps2: 0.0
    accel_bias_walk_mps2_rts: 0.0
    accel_full_scale_mps2: 39.2266
    bandwidth_hz: 0.0
    quantize: true

bench:
  motor:
    sample_period_s: 0.001
    levels: 4
    max_duty: 1.0
    hold_s: 15.0
    rest_s: 1.0
    inductance_h: 5e-04
    current_noise_a: 0.005
    current_resolution_a: 0.001
  bifilar:
    axis: pitch
    mass_kg: 0.0
    string_length_m: 0.8
    separation_m: 0.15
    amplitude_rad: 0.35
    damping_ratio: 0.005
    sample_period_s: 0.01
