# balancebot robot configuration (see docs/configuration.md)
# Rigid-body and geometry parameters (report Table IV).
robot:
  # Mass of the body (everything but the wheels), m_b. [kg] (> 0)
  body_mass_kg: 1.062
  # Mass of both wheels together, m_w. [kg] (>= 0)
  wheel_mass_kg: 0.022
  # Body moment of inertia about its centre of mass, pitch axis (I_b). [kg m^2] (> 0)
  body_pitch_inertia_kgm2: 0.00376
  # Body moment of inertia about the vertical axis through its centre of mass (J_zz). [kg m^2] (> 0)
  body_yaw_inertia_kgm2: 0.0005234
  # Wheel radius r. [m] (> 0)
  wheel_radius_m: 0.04025
  # Distance L from the wheel axle to the body's centre of mass. [m] (> 0)
  com_height_m: 0.14
  # Distance between the two wheels' contact points (wheel base b). [m] (> 0)
  baseline_m: 0.206
  # Encoder counts per wheel revolution (after the gearbox). [counts] (> 0)
  encoder_counts_per_rev: 979.62
  # Gravitational acceleration g. [m/s^2] (> 0)
  gravity_mps2: 9.81
  # Each wheel's own inertia about its axle (J_w: wheel and tyre, turning with the wheel). The rest of motors.<side>.inertia_kgm2 is the motor's rotor and gears, turning with the motor relative to the body. [kg m^2] (> 0)
  wheel_inertia_kgm2: 8.911e-06
  # Gearbox ratio G (motor turns per wheel turn): the rotor turns at theta_dot + G (phi_dot - theta_dot). 1 puts the rotor on the absolute wheel angle; a large value gives the large-ratio limit. (in [1, 1e+06])
  gear_ratio: 20.4

# Motor parameters per side, at the wheel shaft (report Table III).
motors:
  # Left motor (Table III, left column).
  left:
    # Coil resistance R. [ohm] (> 0)
    resistance_ohm: 6.1
    # Motor constant K at the wheel shaft (torque per amp = back-EMF volts per rad/s). [N m/A] (> 0)
    torque_constant_nm_per_a: 0.278
    # Viscous friction b at the wheel shaft. [N m s/rad] (>= 0)
    friction_nms_per_rad: 2.82e-05
    # Stall torque tau_s at the nominal voltage (K V / R). [N m] (> 0)
    stall_torque_nm: 0.56
    # No-load wheel speed omega_NL at the nominal voltage (K V / (K^2 + R b)). [rad/s] (> 0)
    no_load_speed_radps: 42.76
    # Voltage at which stall torque and no-load speed hold. [V] (> 0)
    nominal_voltage_v: 12.0
    # Inertia of wheel, gearbox and armature at the wheel shaft with the body held, as a bench test measures it (I = tau_m (b + K^2/R)). The model splits it: robot.wheel_inertia_kgm2 turns with the wheel, the rest (the rotor J_r, reflected through the gearbox) with the motor relative to the body. [kg m^2] (> 0)
    inertia_kgm2: 0.0012
    # +1 or -1: sign from positive duty to forward wheel torque. (integer in [-1, 1])
    motor_polarity: 1
    # +1 or -1: sign from forward wheel rotation to encoder counts. (integer in [-1, 1])
    encoder_polarity: 1
  # Right motor (Table III, right column).
  right:
    # Coil resistance R. [ohm] (> 0)
    resistance_ohm: 5.9
    # Motor constant K at the wheel shaft (torque per amp = back-EMF volts per rad/s). [N m/A] (> 0)
    torque_constant_nm_per_a: 0.281
    # Viscous friction b at the wheel shaft. [N m s/rad] (>= 0)
    friction_nms_per_rad: 2.79e-05
    # Stall torque tau_s at the nominal voltage (K V / R). [N m] (> 0)
    stall_torque_nm: 0.54
    # No-load wheel speed omega_NL at the nominal voltage (K V / (K^2 + R b)). [rad/s] (> 0)
    no_load_speed_radps: 42.56
    # Voltage at which stall torque and no-load speed hold. [V] (> 0)
    nominal_voltage_v: 12.0
    # Inertia of wheel, gearbox and armature at the wheel shaft with the body held, as a bench test measures it (I = tau_m (b + K^2/R)). The model splits it: robot.wheel_inertia_kgm2 turns with the wheel, the rest (the rotor J_r, reflected through the gearbox) with the motor relative to the body. [kg m^2] (> 0)
    inertia_kgm2: 0.0012
    # +1 or -1: sign from positive duty to forward wheel torque. (integer in [-1, 1])
    motor_polarity: 1
    # +1 or -1: sign from forward wheel rotation to encoder counts. (integer in [-1, 1])
    encoder_polarity: 1

# Control period, controllers and limits.
control:
  # Control period DT (report: 0.01 s, 100 Hz). [s] (in (0, 1])
  dt_s: 0.01
  # Balance controller in use: pid (cascade D1/D2) or lqr (full-state feedback; the default: it meets the report's targets in the +-30 % mass x centre-of-mass corners, where the cascade does not). (pid | lqr)
  controller: lqr
  # PID gains, designed on the corrected model (report Table I: theta 3/14/0.05, phi 0.005/0.0003/0.003, heading 0.01/0.0003/0.003).
  pid:
    # D1, inner loop: body-angle error (rad) to duty.
    theta:
      # Proportional gain K_P. (any finite value)
      kp: 2.8
      # Integral gain K_I. [1/s] (any finite value)
      ki: 40.0
      # Derivative gain K_D. [s] (any finite value)
      kd: 0.37
      # Derivative filter time constant T_f; must be at least dt/2. [s] (in (0, 3600])
      tf_s: 0.02
    # D2, outer loop: wheel-position error (rad) to body-angle reference (rad).
    phi:
      # Proportional gain K_P. (any finite value)
      kp: 0.00039
      # Integral gain K_I. [1/s] (any finite value)
      ki: 0.00029
      # Derivative gain K_D. [s] (any finite value)
      kd: 0.0078
      # Derivative filter time constant T_f; must be at least dt/2. [s] (in (0, 3600])
      tf_s: 0.05
    # D3: heading error (rad) to differential duty u3 (report eq. 31-32).
    heading:
      # Proportional gain K_P. (any finite value)
      kp: 0.4
      # Integral gain K_I. [1/s] (any finite value)
      ki: 0.0
      # Derivative gain K_D. [s] (any finite value)
      kd: 0.03
      # Derivative filter time constant T_f; must be at least dt/2. [s] (in (0, 3600])
      tf_s: 0.02
    # Body-angle trim added to the reference (the report used 0.03 on its robot). [rad] (in [-0.3, 0.3])
    theta_trim_rad: 0.0
  # LQR weights (report eq. 28).
  lqr:
    # State weight Q, state order [theta, theta_dot, phi, phi_dot]: a list of 4 numbers (its diagonal) or 4 rows of 4; symmetric positive semi-definite.
    q: [31.1044, 38.9868, 226.643, 0.461648]
    # Input weight R on the duty cycle; positive. (> 0)
    r: 459.637
  # Actuator and safety limits.
  limits:
    # Duty-cycle saturation |u| <= duty_max. (in (0, 1])
    duty_max: 1.0
    # Body angle |theta| past which the robot is tipped over and the motors are disarmed (the estimate lags the body by up to 0.15 rad while the wheels accelerate hard; no fall is stopped past 1.35 rad). With control.recovery.predict_fall a certain fall disarms earlier. [rad] (in (0, 1.5])
    tip_angle_rad: 1.1
  # Large-angle recovery: a righting law far from upright and the fall prediction (docs/control.md). (optional section: keys left out keep these defaults)
  recovery:
    # Large-angle recovery: beyond engage_angle_rad the balance duty comes from the recovery law (full righting duty, braked onto an approach curve to upright) in place of the PID cascade or the LQR, which take over again below release_angle_rad. (true or false)
    enabled: true
    # |theta| above which the recovery law takes over. [rad] (in (0, 1.5])
    engage_angle_rad: 0.4
    # |theta| below which the linear controller takes over again (below engage_angle_rad). [rad] (in (0, 1.5])
    release_angle_rad: 0.1
    # Approach curve: the pitch rate towards upright is at most sqrt(2 a |theta|), so that the body arrives at rest. [rad/s^2] (> 0)
    approach_decel_radps2: 20.0
    # Duty per rad/s by which the pitch rate misses the approach curve (then clamped to the duty limit). [s/rad] (> 0)
    rate_gain_per_radps: 1.0
    # Beyond engage_angle_rad, the planar model run ahead under full righting duty from the estimate: a body that reaches fall_angle_rad before it turns back towards upright cannot be caught, and the robot disarms (tip_over) at once instead of at control.limits.tip_angle_rad. (true or false)
    predict_fall: true
    # The prediction's fall: the angle past which no fall can be stopped. [rad] (in (0, 1.5707963267948966])
    fall_angle_rad: 1.35
    # Length of the fall prediction; a body still between upright and fall_angle_rad at its end counts as recoverable. [s] (in [0.1, 2])
    predict_horizon_s: 0.8

# State estimation of the control step: attitude filter, rate low-passes, heading, gyro bias. (optional section: keys left out keep these defaults)
estimation:
  # Crossover of the complementary body-angle filter: the accelerometer angle is trusted below it, the integrated gyro above it. [Hz] (> 0)
  attitude_crossover_hz: 0.2
  # Cut-off of the first-order low-pass on the gyro pitch rate (theta_dot). [Hz] (> 0)
  theta_dot_cutoff_hz: 8.0
  # Cut-off of the first-order low-pass on the differenced wheel angle (phi_dot); the report's remedy for LQR oscillation. [Hz] (> 0)
  phi_dot_cutoff_hz: 8.5081
  # Heading psi from the wheel encoders (r (phi_R - phi_L) / b), the integrated gyro, or both fused by a complementary filter. (encoders | gyro | fused)
  heading_source: fused
  # Fused heading: encoders trusted below this frequency, gyro above. [Hz] (> 0)
  heading_crossover_hz: 0.1
  # Still time averaged into the gyro bias; arming waits until this much still time has been seen. [s] (in (0, 3600])
  bias_time_s: 1.0
  # The robot counts as still while every gyro axis reads less than this. [rad/s] (> 0)
  still_gyro_radps: 0.2
  # The robot counts as still while the accelerometer magnitude is within this of g. [m/s^2] (> 0)
  still_accel_mps2: 0.5

# Safety state machine: arming, soft start, fault detection and timeouts. (optional section: keys left out keep these defaults)
safety:
  # Pick-up to arm, step 1: |theta| above this counts as lying down. [rad] (in (0, 1.6])
  pickup_lying_angle_rad: 0.6
  # Pick-up to arm: time lying down. [s] (in [0, 3600])
  pickup_lying_time_s: 0.5
  # Pick-up to arm, step 2 (and arm command): |theta| below this counts as upright. [rad] (in (0, 1])
  pickup_upright_angle_rad: 0.1
  # Pick-up to arm: time held upright. [s] (in [0, 3600])
  pickup_upright_time_s: 0.5
  # After arming, the duty limit ramps from 0 to control.limits.duty_max over this time. [s] (in [0, 3600])
  soft_start_s: 0.3
  # Disarm when the inner balance loop stays saturated longer than this. [s] (in (0, 3600])
  saturation_time_s: 1.0
  # Disarm when no fresh IMU sample (valid, newer time stamp) arrives for longer than this. [s] (in (0, 3600])
  sensor_timeout_s: 0.02
  # Armed, a gap in the IMU readings (missing or non-finite) up to this long is bridged: the body angle and rate are predicted from the planar model with the last duty and the encoders, and the tick has warning bit 8; only a longer gap disarms (imu_stale, or sensor_nonfinite for non-finite readings; a missing reading also waits for sensor_timeout_s). 0: no bridge, a non-finite reading disarms at once. [s] (in [0, 0.2])
  imu_bridge_s: 0.03
  # Disarm when every IMU value repeats bit for bit for longer than this (a real IMU always has noise; 0.01 s: three identical samples at 100 Hz). [s] (in (0, 3600])
  stuck_time_s: 0.01
  # Disarm when the body-angle estimate and the low-passed accelerometer angle differ by more than this ... [rad] (> 0)
  disagree_angle_rad: 0.35
  # ... for longer than this. [s] (in (0, 3600])
  disagree_time_s: 0.5
  # RC link lost while driving by RC: controlled stop and hold, balancing; after this time the reason becomes rc_timeout (still holding, never disarmed). [s] (in (0, 3600])
  rc_timeout_s: 1.0
  # Battery below this: warning flag; arming is refused; armed, the low-passed reading below it: controlled stop and hold. [V] (> 0)
  battery_low_v: 10.5
  # Armed, the low-passed battery reading below this: disarm (the battery is spent). [V] (> 0)
  battery_stop_v: 9.6
  # Time constant of the low-pass on the battery reading for battery_low_v and battery_stop_v (a 2 V step crosses a 0.5 V margin after 1.4 of it). [s] (in (0, 3600])
  battery_filter_s: 0.1
  # Battery readings below this are implausible: a sensor fault (disarm). [V] (> 0)
  battery_min_v: 5.0
  # Battery readings above this are implausible: a sensor fault (disarm). [V] (> 0)
  battery_max_v: 17.0
  # Encoder jump: the wheels' yaw turn in one tick differs from the gyro's by more than this many counts of one wheel (hold on the other encoder). [counts] (> 0)
  encoder_jump_counts: 10.0
  # Encoder jump: a count change faster than this times the motor's no-load speed (at the battery's voltage) plus the pitch rate. (> 1)
  encoder_speed_margin: 1.5
  # Encoder stuck: while one wheel's count stays still, the yaw disagreement between the encoders and the gyro summed beyond this. [rad] (> 0)
  encoder_stuck_yaw_rad: 0.02
  # Leak time constant of the encoder-stuck sum (forgets old gyro drift). [s] (in (0, 3600])
  encoder_stuck_leak_s: 2.0
  # Bandwidth of the generalised-momentum observer whose residual is the torque the motors did not give. [1/s] (> 0)
  motor_observer_gain: 20.0
  # Forgetting time of the least-squares fit of each motor's strength. [s] (in (0, 3600])
  motor_window_s: 1.0
  # Excitation (sum of squared filtered motor-torque regressors, as axle force) before a motor's strength estimate is trusted. [N^2] (> 0)
  motor_min_information: 20.0
  # Estimated motor strength (1 healthy) below this: weak motor (hold). (in (0, 1])
  motor_weak_strength: 0.6
  # Estimated motor strength below this: dead motor (hold balancing on the other wheel; a fall disarms). (in (0, 1])
  motor_dead_strength: 0.25
  # A motor's strength estimate must stay below the threshold this long. [s] (in (0, 3600])
  motor_persist_s: 0.08
  # Controlled stop of a hold: the forward speed reference falls to 0 at this rate, then the position is held. [m/s^2] (> 0)
  stop_decel_mps2: 0.5
  # Controlled stop of a hold: the turn rate reference falls to 0 at this rate, then the heading is held. [rad/s^2] (> 0)
  stop_yaw_decel_radps2: 2.0

# Driving references: RC sticks and speed limits. (optional section: keys left out keep these defaults)
drive:
  # RC stick dead zone: |channel| below it reads 0; the rest is rescaled to [-1, 1]. (in [0, 1))
  rc_deadzone: 0.05
  # Forward speed at full throttle stick. [m/s] (> 0)
  max_speed_mps: 0.5
  # Turn rate at full turn stick (+ counter-clockwise). [rad/s] (> 0)
  max_turn_rate_radps: 2.0
  # Velocity references (RC throttle, velocity steps) ramp at this acceleration. [m/s^2] (> 0)
  max_accel_mps2: 1.0
  # Limit of the body-angle reference the PID position loop D2 may ask for. [rad] (in (0, 0.8])
  max_lean_rad: 0.25

# Odometry model in use and calibrated wheel geometry (report §II.C). (optional section: keys left out keep these defaults)
odometry:
  # Odometry model whose pose (x, y, psi) feeds the controller: arc (motion model, eq. 33-37), icr (velocity model, eq. 38-43) or gyro (turn rate from the gyro). All three are computed and logged. (arc | icr | gyro)
  model: arc
  # Effective left wheel radius used by odometry (UMBmark output); 0 = robot.wheel_radius_m. [m] (>= 0)
  left_wheel_radius_m: 0.0
  # Effective right wheel radius used by odometry (UMBmark output); 0 = robot.wheel_radius_m. [m] (>= 0)
  right_wheel_radius_m: 0.0
  # Effective wheel base used by odometry (UMBmark output); 0 = robot.baseline_m. [m] (>= 0)
  baseline_m: 0.0
  # Yaw-gyro bias known in advance; subtracted before the start-up estimate. [rad/s] (in [-1, 1])
  gyro_bias_radps: 0.0
  # Start-up time (motors disarmed, robot still) over which the residual yaw-gyro bias is averaged; 0 = no estimate. [s] (in [0, 60])
  gyro_bias_window_s: 1.0

# Limits and tolerances of rotate-translate-rotate waypoint following. (optional section: keys left out keep these defaults)
planning:
  # Cruise speed of a translation. [m/s] (in (0, 5])
  max_speed_mps: 0.2
  # Peak forward acceleration of a translation (sinusoidal ramps: continuous acceleration). [m/s^2] (in (0, 10])
  max_accel_mps2: 0.2
  # Cruise yaw rate of a rotation. [rad/s] (in (0, 20])
  max_yaw_rate_radps: 1.0
  # Peak yaw acceleration of a rotation. [rad/s^2] (in (0, 100])
  max_yaw_accel_radps2: 2.0
  # Travelled-distance error under which a translation counts as arrived. [m] (> 0)
  position_tolerance_m: 0.005
  # Heading error under which a rotation counts as arrived. [rad] (> 0)
  heading_tolerance_rad: 0.005
  # Time a segment's error must stay within tolerance before the next segment starts. [s] (in [0, 3600])
  settle_time_s: 0.5
  # Time after a profile ends after which the next segment starts even if not within tolerance. [s] (in (0, 3600])
  segment_timeout_s: 5.0
  # While translating, the heading reference turns back toward the line by this much per metre of lateral offset (odometry); 0 = pure rotate-translate-rotate. [rad/m] (>= 0)
  cross_track_gain_radpm: 2.0
  # Bound on the cross-track heading correction. [rad] (in [0, 1])
  max_cross_track_correction_rad: 0.2
  # Heading PID (odometry heading error, rad, to differential duty u3) used while following a path, in place of control.pid.heading. (optional section: keys left out keep these defaults)
  heading:
    # Proportional gain K_P. (any finite value)
    kp: 0.3
    # Integral gain K_I. [1/s] (any finite value)
    ki: 0.3
    # Derivative gain K_D. [s] (any finite value)
    kd: 0.01
    # Derivative filter time constant T_f; must be at least dt/2. [s] (in (0, 3600])
    tf_s: 0.02
  # PID cascade only: wheel-travel error (travelled-distance error / r, rad) to body-angle reference (rad) used while following a path, in place of control.pid.phi. (optional section: keys left out keep these defaults)
  distance:
    # Proportional gain K_P. (any finite value)
    kp: 0.02
    # Integral gain K_I. [1/s] (any finite value)
    ki: 3e-04
    # Derivative gain K_D. [s] (any finite value)
    kd: 0.01
    # Derivative filter time constant T_f; must be at least dt/2. [s] (in (0, 3600])
    tf_s: 0.02
  # While following a path, add to u3 the duty that holds the planned yaw rate against the motors' back-EMF. (true or false)
  yaw_rate_feedforward: true

# The tick loop: deadline accounting. (optional section: keys left out keep these defaults)
runtime:
  # Consecutive control ticks whose duration exceeded the control period before the safety layer disarms (reason deadline_overrun); 0 turns the check off. The simulator's ticks take no simulated time, so only the robot and `sim --realtime` can overrun. (integer in [0, 1000])
  max_consecutive_overruns: 5
  # SCHED_FIFO priority of the control loop of `balancebot run` (its supervisor runs one above it); 0 keeps normal scheduling. Where the system does not permit it, run warns and carries on. (integer in [0, 98])
  rt_priority: 50
  # Control periods without a tick after which the supervisor of `balancebot run` cuts the motors and kills the control process (hung: held by a debugger, deadlocked, in an endless loop); counted from the loop's first tick, so start-up is not watched. The cut comes this many periods after the last tick plus the supervisor's wake-up latency. 0 turns the watch off; so do --fast and --no-supervisor. (integer in [0, 100])
  watchdog_periods: 3
  # The PAUSE button's level must be steady this long (sampled once per tick) before a press or release counts, so contact bounce does not arm and disarm at once; 0 takes every sampled change. [s] (in [0, 1])
  pause_debounce_s: 0.03

# The simulated world: integration, ground contact, battery, drive train, IMU (read from the plant configuration). (optional section: keys left out keep these defaults)
sim:
  # Rate of the fixed-step 4th-order Runge-Kutta integration; commands are held over each control period. [Hz] (in [10, 1e+06])
  physics_rate_hz: 1000.0
  # Body angle |theta| at which the body touches the ground: the run records the fall and the robot stays there. [rad] (in (0, 1.5707963267948966])
  ground_contact_angle_rad: 1.45
  # Body moment of inertia about its forward axis through the centre of mass (J_xx, report Table II); enters the yaw inertia when the body leans. [kg m^2] (> 0)
  body_roll_inertia_kgm2: 0.0003755
  # True radius of the simulated left wheel (unequal wheels, for odometry calibration); 0 = robot.wheel_radius_m. [m] (>= 0)
  wheel_radius_left_m: 0.0
  # True radius of the simulated right wheel; 0 = robot.wheel_radius_m. [m] (>= 0)
  wheel_radius_right_m: 0.0
  # Battery seen by the motors and the voltage sensor. (optional section: keys left out keep these defaults)
  battery:
    # Open-circuit battery voltage at the start of a run. [V] (> 0)
    voltage_v: 12.0
    # Battery internal resistance: the motors see V - R_int I_batt (0 = ideal source). [ohm] (>= 0)
    internal_resistance_ohm: 0.0
    # Battery charge; the open-circuit voltage falls linearly to empty_voltage_v as it is used (0 = no discharge). [A h] (>= 0)
    capacity_ah: 0.0
    # Open-circuit voltage of an empty battery. [V] (> 0)
    empty_voltage_v: 10.0
    # White noise (standard deviation) of the battery-voltage reading. [V] (>= 0)
    sensor_noise_v: 0.0
  # Drive-train effects: current limit, Coulomb friction, deadband, gearbox play. (optional section: keys left out keep these defaults)
  drive:
    # Coulomb (dry) friction torque of each gearbox at the wheel shaft, opposing the wheel's motion relative to the body (0 = off). [N m] (>= 0)
    coulomb_friction_nm: 0.0
    # Duty deadband: |duty| below this drives nothing, above it the duty is used as given (0 = off). (in [0, 0.5])
    deadband_duty: 0.0
    # Gearbox backlash (total play) at the wheel shaft: inside it the motor side (the rotor, motors.<side>.inertia_kgm2 less robot.wheel_inertia_kgm2) turns without driving the wheel; the encoders, on the motor shaft, see the motor side (0 = rigid gearbox). [rad] (in [0, 0.5])
    backlash_rad: 0.0
    # Largest current each motor's H-bridge channel passes: the motor's electrical torque is held to +-K I (the TB6612FNG's 3.2 A peak rating; 0 = no limit). [A] (in [0, 100])
    current_limit_a: 3.2
  # Tyre-floor contact (slip). (optional section: keys left out keep these defaults)
  ground:
    # Friction coefficient mu between tyre and floor: a wheel rolls while the forward force it needs is at most mu N/2 (N the load on both wheels), and slides beyond, its spin and its ground speed parting; the encoders see the spin (0 = the tyres never slip). (in [0, 10])
    friction_coefficient: 0.8
  # IMU mounting point and error model (MPU-9250 defaults). (optional section: keys left out keep these defaults)
  imu:
    # IMU position from the axle midpoint along the body's forward axis. [m] (any finite value)
    offset_x_m: 0.0
    # IMU position from the axle midpoint along the body's left axis. [m] (any finite value)
    offset_y_m: 0.0
    # IMU position from the axle midpoint along the body's up axis. [m] (any finite value)
    offset_z_m: 0.1
    # Gyro white-noise density (MPU-9250: 0.01 deg/s/sqrt(Hz)); sigma per sample = density sqrt(bandwidth). [rad/s/sqrt(Hz)] (>= 0)
    gyro_noise_density_radps_rthz: 0.0001745
    # Constant gyro bias, applied as +b, -b, +b on x, y, z. [rad/s] (any finite value)
    gyro_bias_radps: 0.0
    # Gyro bias random walk: the bias changes by N(0, (q sqrt(dt))^2) each sample. [rad/s/sqrt(s)] (>= 0)
    gyro_bias_walk_radps_rts: 0.0
    # Gyro full scale: readings saturate at +-this (MPU-9250 at +-2000 deg/s). [rad/s] (> 0)
    gyro_full_scale_radps: 34.9066
    # Accelerometer white-noise density (MPU-9250: 300 ug/sqrt(Hz)). [m/s^2/sqrt(Hz)] (>= 0)
    accel_noise_density_mps2_rthz: 0.00294
    # Constant accelerometer bias, applied as +b, -b, +b on x, y, z. [m/s^2] (any finite value)
    accel_bias_mps2: 0.0
    # Accelerometer bias random walk density. [m/s^2/sqrt(s)] (>= 0)
    accel_bias_walk_mps2_rts: 0.0
    # Accelerometer full scale: readings saturate at +-this (MPU-9250 at +-4 g). [m/s^2] (> 0)
    accel_full_scale_mps2: 39.2266
    # Bandwidth that sets the per-sample noise from the densities; 0 = half the control rate. [Hz] (>= 0)
    bandwidth_hz: 0.0
    # Quantise readings to 16 bits over the full scale (LSB = full scale / 32768). (true or false)
    quantize: true

# Simulated identification experiments: motor bench run and bifilar pendulum (scenarios motor-test, bifilar). (optional section: keys left out keep these defaults)
bench:
  # Motor bench run of scenario motor-test (wheels off the ground). (optional section: keys left out keep these defaults)
  motor:
    # Logging period of the simulated bench run. [s] (in (0, 0.1])
    sample_period_s: 0.001
    # Duty levels per direction, max_duty k/levels for k = 1..levels, each stepped up from the last, then one step down to max_duty/2. (integer in [1, 20])
    levels: 4
    # Largest |duty| of the bench run. (in (0, 1])
    max_duty: 1.0
    # How long each duty level is held (long levels average the current noise down). [s] (in (0, 3600])
    hold_s: 15.0
    # Duty 0 (brake) at the start, between the two directions and at the end. [s] (in [0, 3600])
    rest_s: 1.0
    # Coil inductance of the simulated motor (0 = none). [H] (>= 0)
    inductance_h: 5e-04
    # White noise (standard deviation) of the motor-current reading. [A] (>= 0)
    current_noise_a: 0.005
    # Quantisation step of the motor-current reading (0 = none). [A] (>= 0)
    current_resolution_a: 0.001
  # Bifilar pendulum of scenario bifilar. (optional section: keys left out keep these defaults)
  bifilar:
    # Body axis made vertical: pitch (true inertia robot.body_pitch_inertia_kgm2, gyro y), roll (sim.body_roll_inertia_kgm2, gyro x) or yaw (robot.body_yaw_inertia_kgm2, gyro z). (pitch | roll | yaw)
    axis: pitch
    # Hung mass; 0 = robot.body_mass_kg. [kg] (>= 0)
    mass_kg: 0.0
    # Length L of each string. [m] (> 0)
    string_length_m: 0.8
    # Distance d between the two strings (less than L). [m] (> 0)
    separation_m: 0.15
    # Initial twist, released at rest. [rad] (in (0, 1.5])
    amplitude_rad: 0.35
    # Viscous damping ratio of the swing (air drag, string twist). (in [0, 0.5])
    damping_ratio: 0.005
    # Gyro logging period. [s] (in (0, 0.1])
    sample_period_s: 0.01
