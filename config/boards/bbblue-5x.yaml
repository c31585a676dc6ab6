# BeagleBone Blue on a 5.x or 6.x kernel (BeagleBoard Debian images with 5.10-ti and later).
# balancebot board file: every key is described in docs/robot.md.
# The motor PWMs (ehrpwm1) need a device tree that enables them: BeagleBoard's
# v5.10.x-ti-unified tree from December 2023 on does; the mainline tree does not.
# The kernel's inv_mpu6050 driver claims the IMU on these trees: unbind it first
# (hw-check says how).
name: bbblue-5x
description: BeagleBone Blue, 5.x/6.x kernel, counter-subsystem eQEP (ti-eqep), IMU read over i2c-dev
match:
  model_contains: BeagleBone Blue
  kernel_major_min: 5
  kernel_major_max: 6
imu:
  i2c_device: /dev/i2c-2
  i2c_address: 0x68
  sysfs_device: /sys/bus/i2c/devices/2-0068
  gyro_range_dps: 2000
  accel_range_g: 8
  dlpf_hz: 41   # below the 50 Hz Nyquist frequency of 100 Hz sampling; 184 lets motor and gearbox vibration alias
  rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  data_ready:
    mode: gpio
    gpio: {chip: 481ae000.gpio, line: 21, active_low: false}   # gpio3.21, IMU_INT
    edge: falling
    timeout_s: 0.05
encoder_left:
  interface: counter
  path: "48300180"                 # eQEP0's counter, found under /sys/bus/counter/devices
  sign: 1
  connector: E1
encoder_right:
  interface: counter
  path: "48302180"                 # eQEP1
  sign: 1
  connector: E2
motors:
  left:
    pwm_chip: "48302200"
    pwm_channel: 0
    period_ns: 40000
    dir_a: {chip: 481ac000.gpio, line: 0, active_low: false}
    dir_b: {chip: 44e07000.gpio, line: 31, active_low: false}
    polarity: 1
    connector: M1
  right:
    pwm_chip: "48302200"
    pwm_channel: 1
    period_ns: 40000
    dir_a: {chip: 4804c000.gpio, line: 16, active_low: false}
    dir_b: {chip: 44e07000.gpio, line: 10, active_low: false}
    polarity: -1
    connector: M2
  standby: {chip: 44e07000.gpio, line: 20, active_low: false}
adc:
  iio_name: TI-am335x-adc
  raw_max: 4095
  battery: {channel: 6, scale_v: 0.004835164835164835, offset_v: -0.10}
  dc_jack: {channel: 5, scale_v: 0.004835164835164835, offset_v: -0.15}
dsm:
  uart: /dev/ttyS4
buttons:
  pause: {chip: 481ac000.gpio, line: 5, active_low: true}
  mode: {chip: 481ac000.gpio, line: 4, active_low: true}
leds:
  red: /sys/class/leds/red
  green: /sys/class/leds/green
