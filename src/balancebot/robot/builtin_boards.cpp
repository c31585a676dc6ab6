/// The built-in boards: the BeagleBone Blue on the 4.x-ti kernels and on
/// 5.10-ti with the v5.10.x-ti-unified device tree. Shipped as files too (config/boards/*.yaml, checked equal
/// by tests/board_cli_test.sh). Each value's source is in docs/robot.md
/// ("Built-in boards").
#include "balancebot/robot/board.hpp"

#include <array>
#include <string_view>
#include <utility>

namespace bb {

namespace {

// The IMU section, the same on both kernels: the chip, its wiring and its mounting.
constexpr std::string_view kImu = R"board(imu:
  i2c_device: /dev/i2c-2
  i2c_address: 0x68
  sysfs_device: /sys/bus/i2c/devices/2-0068
  gyro_range_dps: 2000
  accel_range_g: 8
  dlpf_hz: 41   # below the 50 Hz Nyquist frequency of 100 Hz sampling; 184 lets motor and gearbox vibration alias
  # ROB 550 mounting: board flat, components up (chip z up, librobotcontrol's ORIENTATION_Z_UP),
  # chip x along the axle toward the left wheel, chip y backward. Body = R chip (x forward, y left,
  # z up): a forward lean is +pitch about body y = chip x (the template's TB_PITCH_X). Board facing
  # the other way (chip x toward the right wheel): [[0, 1, 0], [-1, 0, 0], [0, 0, 1]].
  # docs/robot.md, "IMU orientation"; hw-check --orient measures it.
  rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
  data_ready:
    mode: gpio
    gpio: {chip: 481ae000.gpio, line: 21, active_low: false}   # gpio3.21, IMU_INT
    edge: falling
    timeout_s: 0.02   # a missing edge: the loop ticks on, stale, well inside the watchdog (runtime.watchdog_periods)
)board";

// The pads hw-check reads, the same on both kernels (the pins file and the fix before them differ).
constexpr std::string_view kPads = R"board(  motor_left_pwm: {offset: 0x848, mode: 6, name: "M1 PWM (ehrpwm1A, U14 gpmc_a2)"}
  motor_right_pwm: {offset: 0x84c, mode: 6, name: "M2 PWM (ehrpwm1B, T14 gpmc_a3)"}
  motor_left_dir_a: {offset: 0x888, mode: 7, name: "MDIR_1A (gpio2.0, T13 gpmc_csn3)"}
  motor_left_dir_b: {offset: 0x874, mode: 7, name: "MDIR_1B (gpio0.31, U17 gpmc_wpn)"}
  motor_right_dir_a: {offset: 0x840, mode: 7, name: "MDIR_2A (gpio1.16, R13 gpmc_a0)"}
  motor_right_dir_b: {offset: 0x8d8, mode: 7, name: "MDIR_2B (gpio0.10, V4 lcd_data14)"}
  motor_standby: {offset: 0x9b4, mode: 7, name: "MOT_STBY (gpio0.20, D14 xdma_event_intr1)"}
  imu_interrupt: {offset: 0x9ac, mode: 7, name: "IMU_INT (gpio3.21, A14 mcasp0_ahclkx)"}
  button_pause: {offset: 0x89c, mode: 7, name: "PAUSE button (gpio2.5, T6 gpmc_be0n_cle)"}
  button_mode: {offset: 0x898, mode: 7, name: "MODE button (gpio2.4, U6 gpmc_wen)"}
  encoder_left_a:
    offset: 0x9a0
    mode: 1
    name: E1 eQEP0A (B12 mcasp0_aclkr)
    fix: use the v5.10-ti unified device tree (v5.10.x-ti-unified), an overlay that muxes B12 to mode 1, or move the encoder to E3 (eQEP2)
  encoder_left_b: {offset: 0x9a4, mode: 1, name: "E1 eQEP0B (C13 mcasp0_fsr)"}
  encoder_right_a: {offset: 0x8d0, mode: 2, name: "E2 eQEP1A (V2 lcd_data12)"}
  encoder_right_b: {offset: 0x8d4, mode: 2, name: "E2 eQEP1B (V3 lcd_data13)"}
)board";

// Wiring both assume (docs/robot.md): left motor on M1, right motor on M2,
// left encoder on E1 (eQEP0), right encoder on E2 (eQEP1), IMU on the board.
constexpr std::string_view kBbblue4xTiMatch = R"board(# BeagleBone Blue on a 4.x-ti kernel (4.9 to 4.19 -ti BeagleBoard images; librobotcontrol's era).
# balancebot board file: every key is described in docs/robot.md.
name: bbblue-4x-ti
description: BeagleBone Blue, 4.x-ti kernel, legacy tieqep driver and userspace MPU-9250 (no kernel IMU driver bound)
match:
  model_contains: BeagleBone Blue
  kernel_major_min: 4
  kernel_major_max: 4
)board";

constexpr std::string_view kBbblue4xTiDevices = R"board(encoder_left:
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
  uart: /dev/ttyS4   # the kernel's node; /dev/ttyO4 is a udev link some images lack
buttons:
  pause: {chip: 481ac000.gpio, line: 5, active_low: true}   # gpio2.5, pressed = low
  mode: {chip: 481ac000.gpio, line: 4, active_low: true}    # gpio2.4
leds:
  red: /sys/class/leds/red
  green: /sys/class/leds/green
pinmux:
  # Pad modes, read by hw-check from debugfs (AM335x control module 0x44e10000 + offset; mode = bits 0-2).
  # Before 5.x the kernel names the directory without "-pinctrl-single" (ls /sys/kernel/debug/pinctrl).
  pins_file: /sys/kernel/debug/pinctrl/44e10800.pinmux/pins
  base: 0x44e10000
  mode_mask: 7
  fix: boot a device tree that muxes the pad (librobotcontrol's 4.14 tree or BeagleBoard's v4.19.x-ti-overlays), or add an overlay
)board";

constexpr std::string_view kBbblue5xMatch = R"board(# BeagleBone Blue on a 5.10-ti kernel with BeagleBoard's v5.10.x-ti-unified device tree (Debian images from December 2023).
# balancebot board file: every key is described in docs/robot.md.
# The motor PWMs (ehrpwm1) need a device tree that enables them: BeagleBoard's
# v5.10.x-ti-unified tree from December 2023 on does; no 6.x Beagle tree and no
# mainline tree does, so a 6.x kernel cannot drive the left/right motors.
# The kernel's inv_mpu6050 driver claims the IMU on these trees: unbind it first
# (hw-check says how).
name: bbblue-5x
description: BeagleBone Blue, 5.10-ti kernel (v5.10.x-ti-unified tree), counter-subsystem eQEP (ti-eqep), IMU read over i2c-dev
match:
  model_contains: BeagleBone Blue
  kernel_major_min: 5
  kernel_major_max: 5   # no 6.x or mainline tree enables ehrpwm1, the motor PWM: --board bbblue-5x to use one anyway
)board";

constexpr std::string_view kBbblue5xDevices = R"board(encoder_left:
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
pinmux:
  # Pad modes, read by hw-check from debugfs (AM335x control module 0x44e10000 + offset; mode = bits 0-2).
  pins_file: /sys/kernel/debug/pinctrl/44e10800.pinmux-pinctrl-single/pins
  base: 0x44e10000
  mode_mask: 7
  fix: boot BeagleBoard's v5.10.x-ti-unified device tree, or add an overlay that muxes the pad
)board";

// Each board's file, in the order its parts stand in it.
constexpr std::array<std::pair<std::string_view, std::array<std::string_view, 4>>, 2> kBoards{{
    {"bbblue-4x-ti", {kBbblue4xTiMatch, kImu, kBbblue4xTiDevices, kPads}},
    {"bbblue-5x", {kBbblue5xMatch, kImu, kBbblue5xDevices, kPads}},
}};

}  // namespace

std::vector<std::string> builtin_board_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : kBoards) names.emplace_back(name);
  return names;
}

std::string builtin_board_yaml(const std::string& name) {
  std::string text;
  for (const auto& [n, parts] : kBoards)
    if (n == name)
      for (const auto part : parts) text += part;
  return text;
}

}  // namespace bb
