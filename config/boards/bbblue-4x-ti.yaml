# BeagleBone Blue on a 4.x-ti kernel (4.9 to 4.19 -ti BeagleBoard images; librobotcontrol's era).
# balancebot board file: every key is described in docs/robot.md.
name: bbblue-4x-ti
description: BeagleBone Blue, 4.x-ti kernel, legacy tieqep driver and userspace MPU-9250 (no kernel IMU driver bound)
match:
  model_contains: BeagleBone Blue
  kernel_major_min: 4
  kernel_major_max: 4
imu:
  i2c_device: /dev/i2c-2
  i2c_address: 0x68
  sysfs_device: /sys/bus/i2c/devices/2-0068
  gyro_range_dps: 2000
  accel_range_g: 8
  dlpf_hz: 41   # below the 50 Hz Nyquist frequency of 100 Hz sampling; 184 lets motor and gearbox vibration alias
  # Chip axes as the body axes (librobotcontrol's ORIENTATION_Z_UP, the ROB 550 template).
  rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  data_ready:
    mode: gpio
    gpio: {chip: 481ae000.gpio, line: 21, active_low: false}   # gpio3.21, IMU_INT
    edge: falling
    timeout_s: 0.05
encoder_left:
  interface: eqep
  path: /sys/devices/platform/ocp/48300000.epwmss/48300180.eqep
  sign: 1
  connector: E1
encoder_right:
  interface: eqep
  path: /sys/devices/platform/ocp/48302000.epwmss/48302180.eqep
  sign: 1
  connector: E2
motors:
  left:
    pwm_chip: "48302200"          # ehrpwm1 (PWMSS1), channel A
    pwm_channel: 0
    period_ns: 40000              # 25 kHz
    dir_a: {chip: 481ac000.gpio, line: 0, active_low: false}    # gpio2.0, MDIR_1A
    dir_b: {chip: 44e07000.gpio, line: 31, active_low: false}   # gpio0.31, MDIR_1B
    polarity: 1
    connector: M1
  right:
    pwm_chip: "48302200"          # ehrpwm1 (PWMSS1), channel B
    pwm_channel: 1
    period_ns: 40000
    dir_a: {chip: 4804c000.gpio, line: 16, active_low: false}   # gpio1.16, MDIR_2A
    dir_b: {chip: 44e07000.gpio, line: 10, active_low: false}   # gpio0.10, MDIR_2B
    polarity: -1
    connector: M2
  standby: {chip: 44e07000.gpio, line: 20, active_low: false}   # gpio0.20, MOT_STBY (high = run)
adc:
  iio_name: TI-am335x-adc
  raw_max: 4095
  battery: {channel: 6, scale_v: 0.004835164835164835, offset_v: -0.10}   # 1.8 V / 4095 x 11 divider
  dc_jack: {channel: 5, scale_v: 0.004835164835164835, offset_v: -0.15}
dsm:
  uart: /dev/ttyO4
buttons:
  pause: {chip: 481ac000.gpio, line: 5, active_low: true}   # gpio2.5, pressed = low
  mode: {chip: 481ac000.gpio, line: 4, active_low: true}    # gpio2.4
leds:
  red: /sys/class/leds/red
  green: /sys/class/leds/green
