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
  dlpf_hz: 184
  rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  data_ready:
    mode: gpio
    gpio: {chip: 481ae000.gpio, line: 21, active_low: false}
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
  uart: /dev/ttyO4
buttons:
  pause: {chip: 481ac000.gpio, line: 5, active_low: true}
  mode: {chip: 481ac000.gpio, line: 4, active_low: true}
leds:
  red: /sys/class/leds/red
  green: /sys/class/leds/green
