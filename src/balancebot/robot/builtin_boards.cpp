/// The built-in boards: the BeagleBone Blue on the 4.x-ti kernels and on the
/// 5.x/6.x kernels. Shipped as files too (config/boards/*.yaml, checked equal
/// by tests/board_cli_test.sh). Each value's source is in docs/robot.md
/// ("Built-in boards").
#include "balancebot/robot/board.hpp"

#include <array>
#include <string_view>
#include <utility>

namespace bb {

namespace {

// Wiring both assume (docs/robot.md): left motor on M1, right motor on M2,
// left encoder on E1 (eQEP0), right encoder on E2 (eQEP1), IMU on the board.
constexpr std::string_view kBbblue4xTi = R"(# BeagleBone Blue on a 4.x-ti kernel (4.9 to 4.19 -ti BeagleBoard images; librobotcontrol's era).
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
)";

constexpr std::string_view kBbblue5x = R"(# BeagleBone Blue on a 5.x or 6.x kernel (BeagleBoard Debian images with 5.10-ti and later).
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
)";

constexpr std::array<std::pair<std::string_view, std::string_view>, 2> kBoards{{
    {"bbblue-4x-ti", kBbblue4xTi},
    {"bbblue-5x", kBbblue5x},
}};

}  // namespace

std::vector<std::string> builtin_board_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : kBoards) names.emplace_back(name);
  return names;
}

std::string builtin_board_yaml(const std::string& name) {
  for (const auto& [n, text] : kBoards)
    if (n == name) return std::string(text);
  return {};
}

}  // namespace bb
