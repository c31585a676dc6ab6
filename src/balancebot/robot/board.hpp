#pragma once
/// @file board.hpp
/// The board file: where each device of the robot is (docs/robot.md). One YAML
/// file, declared once with param_visitor.hpp like the robot configuration and
/// loaded by the same machinery (params/yaml_visitors.hpp), so a bad file is
/// refused with file:line:col, key and reason for every problem.
///
/// Every path in a board file is absolute as seen on the robot ("/dev/i2c-2",
/// "/sys/..."); the drivers prefix it with a root directory ("/" on the robot,
/// a temporary folder holding a fake device tree in tests), see rooted().
///
/// Devices whose sysfs number changes between kernels and boots (gpiochipN,
/// pwmchipN, counterN, iio:deviceN) are named by their controller instead and
/// resolved at start-up (sysfs_paths.hpp): a GPIO chip by its label or its
/// controller's device name ("44e07000.gpio"), a PWM chip or a counter by its
/// controller's address ("48302200", matching "48302200.pwm"), an IIO device by
/// its `name` attribute.
///
/// Polarity: the board's `polarity` (motor) and `sign` (encoder) describe the
/// board's own channel wiring, applied by the drivers; the robot configuration's
/// motors.*.motor_polarity / encoder_polarity describe how the motors are
/// mounted on the robot, applied by the control step. A stock BBBlue needs the
/// board values below and nothing else changed.

#include "balancebot/params/issues.hpp"
#include "balancebot/core/param_visitor.hpp"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace bb {

/// One GPIO line.
struct GpioRef {
  std::string chip;         ///< label, controller device name ("481ae000.gpio") or "gpiochipN"
  int line = 0;             ///< offset on that chip
  bool active_low = false;  ///< the line reads/drives 0 for "on"

  template <class V>
  void visit(V& v) {
    v.text("chip", chip, "GPIO chip: its label, its controller's device name (e.g. 481ae000.gpio, stable across kernels) or gpiochipN.");
    v.integer("line", line, "", Range::closed(0, 511), "Line offset on that chip.");
    v.flag("active_low", active_low, "The line is low when active (pressed, enabled).");
  }
};

enum class DataReadyMode { gpio, timer };
enum class Edge { rising, falling };

struct DataReadyParams {
  DataReadyMode mode = DataReadyMode::gpio;
  GpioRef gpio;
  Edge edge = Edge::falling;
  double timeout_s = 0.02;  // s: two periods at 100 Hz, under the supervisor's watchdog (runtime.watchdog_periods)

  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"gpio", DataReadyMode::gpio}, {"timer", DataReadyMode::timer}},
             "How read() waits for a sample: the IMU's INT pin as a GPIO edge, or an absolute-deadline timer at the sample rate.");
    v.section("gpio", gpio, "The GPIO line wired to the IMU's INT pin (used when mode is gpio).");
    v.choice("edge", edge, {{"falling", Edge::falling}, {"rising", Edge::rising}},
             "Edge that signals data ready; falling programs the pin active-low (INT_PIN_CFG ACTL).");
    v.num("timeout_s", timeout_s, "s", Range::open_closed(0.0, 1.0),
          "Longest wait for a data-ready edge; past it the IMU is read anyway (which clears a latched INT) and its new sample is used once, not after a second timeout in a row.");
  }
};

struct ImuBoardParams {
  std::string i2c_device = "/dev/i2c-2";
  int i2c_address = 0x68;
  std::string sysfs_device = "/sys/bus/i2c/devices/2-0068";
  int gyro_range_dps = 2000;    // deg/s
  int accel_range_g = 8;        // g
  // Hz. 41, not 184: below the 50 Hz Nyquist frequency of the 100 Hz control
  // rate, so the chip's filter removes motor and gearbox vibration before
  // sampling instead of letting it alias into the band the controller sees
  // (gyro delay 5.9 ms, register map 4.5).
  int dlpf_hz = 41;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  DataReadyParams data_ready;

  template <class V>
  void visit(V& v) {
    v.text("i2c_device", i2c_device, "i2c-dev character device of the IMU's bus.");
    v.integer("i2c_address", i2c_address, "", Range::closed(0x03, 0x77), "7-bit I2C address (0x68 with AD0 low, 0x69 with AD0 high).");
    v.text("sysfs_device", sysfs_device,
           "The kernel's device directory for that address (bus-00addr); its `driver` link shows a kernel driver holding the chip.");
    v.integer("gyro_range_dps", gyro_range_dps, "deg/s", Range::closed(250, 2000), "Gyro full scale: 250, 500, 1000 or 2000.");
    v.integer("accel_range_g", accel_range_g, "g", Range::closed(2, 16), "Accelerometer full scale: 2, 4, 8 or 16.");
    v.integer("dlpf_hz", dlpf_hz, "Hz", Range::closed(5, 184), "Gyro and accelerometer low-pass bandwidth: 184, 92, 41, 20, 10 or 5 (1 kHz internal rate).");
    v.matrix("rotation", rotation, "",
             "IMU-to-body rotation R (body = R chip), 3 rows of 3; a signed permutation or any proper rotation (orthonormal, det +1).");
    v.section("data_ready", data_ready, "When a new IMU sample is there.");
  }
};

enum class EncoderInterface { eqep, counter };

struct EncoderBoardParams {
  EncoderInterface interface = EncoderInterface::counter;
  std::string path;
  int sign = 1;
  std::string connector;

  template <class V>
  void visit(V& v) {
    v.choice("interface", interface, {{"eqep", EncoderInterface::eqep}, {"counter", EncoderInterface::counter}},
             "eqep: the 4.x-ti kernels' eQEP driver (files enabled, position); counter: the Generic Counter subsystem (count0/count, ceiling, enable).");
    v.text("path", path,
           "eqep: the eQEP device directory. counter: /sys/bus/counter/devices/counterN, or the controller's address (e.g. 48300180) to find it there.");
    v.integer("sign", sign, "", Range::closed(-1, 1), "+1 or -1: sign from the channel's count to the count reported.");
    v.text("connector", connector, "Board connector the encoder is plugged into (shown by hw-check).");
  }
};

struct MotorBoardParams {
  std::string pwm_chip;
  int pwm_channel = 0;
  int period_ns = 40000;  // ns
  GpioRef dir_a;
  GpioRef dir_b;
  int polarity = 1;
  std::string connector;

  template <class V>
  void visit(V& v) {
    v.text("pwm_chip", pwm_chip,
           "PWM chip: /sys/class/pwm/pwmchipN, or the PWM controller's address (e.g. 48302200) to find it under /sys/class/pwm.");
    v.integer("pwm_channel", pwm_channel, "", Range::closed(0, 15), "Channel of that chip (ehrpwm A = 0, B = 1).");
    v.integer("period_ns", period_ns, "ns", Range::closed(1000, 100000000), "PWM period (40000 ns = 25 kHz).");
    v.section("dir_a", dir_a, "H-bridge input A (IN1): high with B low drives in the positive direction.");
    v.section("dir_b", dir_b, "H-bridge input B (IN2).");
    v.integer("polarity", polarity, "", Range::closed(-1, 1), "+1 or -1: sign from the wheel's duty to the channel's positive direction.");
    v.text("connector", connector, "Board connector the motor is plugged into (shown by hw-check).");
  }
};

struct MotorsBoardParams {
  MotorBoardParams left;
  MotorBoardParams right;
  GpioRef standby;

  template <class V>
  void visit(V& v) {
    v.section("left", left, "Left wheel's motor channel.");
    v.section("right", right, "Right wheel's motor channel.");
    v.section("standby", standby, "H-bridge standby line (STBY): active = drivers enabled.");
  }
};

struct AdcInputParams {
  int channel = 0;
  double scale_v = 1.8 / 4095.0 * 11.0;  // V per count
  double offset_v = 0.0;                  // V

  template <class V>
  void visit(V& v) {
    v.integer("channel", channel, "", Range::closed(0, 15), "ADC channel: the file in_voltageN_raw.");
    v.num("scale_v", scale_v, "V", Range::positive(), "Volts per raw count, divider included (V = raw * scale_v + offset_v).");
    v.num("offset_v", offset_v, "V", Range::closed(-10.0, 10.0), "Offset added after scaling.");
  }
};

struct AdcBoardParams {
  std::string iio_name = "TI-am335x-adc";
  int raw_max = 4095;
  AdcInputParams battery;
  AdcInputParams dc_jack;

  template <class V>
  void visit(V& v) {
    v.text("iio_name", iio_name,
           "IIO device whose `name` attribute starts with this text (searched under /sys/bus/iio/devices; numbering follows probe order).");
    v.integer("raw_max", raw_max, "", Range::closed(1, 1 << 24), "Largest valid raw reading (4095 for 12 bits); above it a read is an error.");
    v.section("battery", battery, "Battery (2S LiPo) voltage input.");
    v.section("dc_jack", dc_jack, "DC jack voltage input.");
  }
};

struct DsmBoardParams {
  std::string uart = "/dev/ttyS4";

  template <class V>
  void visit(V& v) { v.text("uart", uart, "Serial device of the DSM (Spektrum satellite) receiver."); }
};

struct ButtonsBoardParams {
  GpioRef pause;
  GpioRef mode;

  template <class V>
  void visit(V& v) {
    v.section("pause", pause, "PAUSE button.");
    v.section("mode", mode, "MODE button.");
  }
};

struct LedsBoardParams {
  std::string red = "/sys/class/leds/red";
  std::string green = "/sys/class/leds/green";

  template <class V>
  void visit(V& v) {
    v.text("red", red, "Red LED's directory under /sys/class/leds (its brightness file is written).");
    v.text("green", green, "Green LED's directory under /sys/class/leds.");
  }
};

/// One pad of the SoC's pin multiplexer that a device needs in a given mode.
struct PadParams {
  int offset = 0;  ///< pad register offset from pinmux.base; 0 = not checked
  int mode = 0;    ///< mux mode the device needs
  std::string name;
  std::string fix;

  template <class V>
  void visit(V& v) {
    v.integer("offset", offset, "", Range::closed(0, 0xFFFF), "Pad register offset from pinmux.base (e.g. 0x9a0); 0: not checked.");
    v.integer("mode", mode, "", Range::closed(0, 255), "Mux mode the device needs (the value's bits under pinmux.mode_mask).");
    v.text("name", name, "What the pad carries, as hw-check names it (e.g. 'E1 eQEP0A').");
    v.text("fix", fix, "What to do when the pad is in another mode; empty: pinmux.fix.");
  }
};

/// The pad modes hw-check reads from the pin controller's debugfs `pins` file
/// (lines "pin N (NAME) [GPIO] ADDRESS VALUE pinctrl-single"); optional.
struct PinmuxBoardParams {
  std::string pins_file;
  int base = 0;
  int mode_mask = 7;
  std::string fix;
  PadParams motor_left_pwm, motor_right_pwm, motor_left_dir_a, motor_left_dir_b, motor_right_dir_a, motor_right_dir_b,
      motor_standby, imu_interrupt, button_pause, button_mode, encoder_left_a, encoder_left_b, encoder_right_a, encoder_right_b;

  template <class V>
  void visit(V& v) {
    v.text("pins_file", pins_file, "The pin controller's debugfs pins file (root and debugfs needed to read it); empty: no pad check.");
    v.integer("base", base, "", Range::closed(0, 0x7FFFFFFF),
              "Physical address the pad offsets are from (the AM335x control module, 0x44e10000).");
    v.integer("mode_mask", mode_mask, "", Range::closed(1, 255), "Bits of a pad's value that hold its mux mode (7 on the AM335x).");
    v.text("fix", fix, "What to do about a pad in the wrong mode, when the pad names no fix of its own.");
    v.section("motor_left_pwm", motor_left_pwm, "Left motor's PWM output.");
    v.section("motor_right_pwm", motor_right_pwm, "Right motor's PWM output.");
    v.section("motor_left_dir_a", motor_left_dir_a, "Left motor's IN1 (GPIO).");
    v.section("motor_left_dir_b", motor_left_dir_b, "Left motor's IN2 (GPIO).");
    v.section("motor_right_dir_a", motor_right_dir_a, "Right motor's IN1 (GPIO).");
    v.section("motor_right_dir_b", motor_right_dir_b, "Right motor's IN2 (GPIO).");
    v.section("motor_standby", motor_standby, "H-bridge standby (GPIO).");
    v.section("imu_interrupt", imu_interrupt, "IMU INT line (GPIO).");
    v.section("button_pause", button_pause, "PAUSE button (GPIO).");
    v.section("button_mode", button_mode, "MODE button (GPIO).");
    v.section("encoder_left_a", encoder_left_a, "Left encoder's A input.");
    v.section("encoder_left_b", encoder_left_b, "Left encoder's B input.");
    v.section("encoder_right_a", encoder_right_a, "Right encoder's A input.");
    v.section("encoder_right_b", encoder_right_b, "Right encoder's B input.");
  }

  /// Every pad with its key, in the file's order.
  template <class F>
  void each_pad(F&& f) const {
    const std::pair<const char*, const PadParams*> pads[] = {
        {"motor_left_pwm", &motor_left_pwm},       {"motor_right_pwm", &motor_right_pwm},
        {"motor_left_dir_a", &motor_left_dir_a},   {"motor_left_dir_b", &motor_left_dir_b},
        {"motor_right_dir_a", &motor_right_dir_a}, {"motor_right_dir_b", &motor_right_dir_b},
        {"motor_standby", &motor_standby},         {"imu_interrupt", &imu_interrupt},
        {"button_pause", &button_pause},           {"button_mode", &button_mode},
        {"encoder_left_a", &encoder_left_a},       {"encoder_left_b", &encoder_left_b},
        {"encoder_right_a", &encoder_right_a},     {"encoder_right_b", &encoder_right_b}};
    for (const auto& [key, pad] : pads) f(key, *pad);
  }
};

/// What `balancebot board --detect` checks before saying a board matches.
struct BoardMatchParams {
  std::string model_contains;
  int kernel_major_min = 0;
  int kernel_major_max = 99;

  template <class V>
  void visit(V& v) {
    v.text("model_contains", model_contains, "Text the device-tree model (/proc/device-tree/model) must contain; empty: any.");
    v.integer("kernel_major_min", kernel_major_min, "", Range::closed(0, 99), "Lowest kernel major version (/proc/sys/kernel/osrelease).");
    v.integer("kernel_major_max", kernel_major_max, "", Range::closed(0, 99), "Highest kernel major version.");
  }
};

struct Board {
  std::string name;
  std::string description;
  BoardMatchParams match;
  ImuBoardParams imu;
  EncoderBoardParams encoder_left;
  EncoderBoardParams encoder_right;
  MotorsBoardParams motors;
  AdcBoardParams adc;
  DsmBoardParams dsm;
  ButtonsBoardParams buttons;
  LedsBoardParams leds;
  PinmuxBoardParams pinmux;

  template <class V>
  void visit(V& v) {
    v.text("name", name, "Board name (shown by hw-check and board --detect).");
    v.text("description", description, "What the board is and which kernels and device trees it is for.");
    v.section("match", match, "How board --detect recognises the running machine.");
    v.section("imu", imu, "MPU-9250/9255/6500 on i2c-dev.");
    v.section("encoder_left", encoder_left, "Left wheel encoder.");
    v.section("encoder_right", encoder_right, "Right wheel encoder.");
    v.section("motors", motors, "H-bridge channels of the two wheels and the standby line.");
    v.section("adc", adc, "Battery and DC-jack voltages from the IIO ADC.");
    v.section("dsm", dsm, "DSM radio receiver port.");
    v.section("buttons", buttons, "PAUSE and MODE buttons.");
    v.section("leds", leds, "Red and green LEDs.");
    v.section("pinmux", pinmux, "Pad modes hw-check checks (optional section).", Presence::optional);
  }
};

/// Thrown for a bad board file; what() lists every issue, one per line.
class BoardError : public IssuesError {
 public:
  explicit BoardError(std::vector<ConfigIssue> issues) : IssuesError("invalid board file", std::move(issues)) {}
};

/// Loads a board: `file_or_name` is a path to a YAML file or the name of a
/// built-in board (builtin_board_names()).
/// @throws BoardError listing every problem found.
Board load_board(const std::string& file_or_name);

/// Same, from YAML text; `source_name` names it in messages.
Board load_board_text(const std::string& yaml_text, const std::string& source_name);

/// The built-in boards, by name, and their YAML text.
std::vector<std::string> builtin_board_names();
/// @return the YAML of built-in board `name`, or an empty string if there is none.
std::string builtin_board_yaml(const std::string& name);

/// Markdown reference of every board-file key.
std::string board_reference_markdown();

/// `root` + `path` ("/" + "/dev/i2c-2" = "/dev/i2c-2"; "/tmp/t" + "/sys/x" = "/tmp/t/sys/x").
std::string rooted(const std::string& root, const std::string& path);

}  // namespace bb
