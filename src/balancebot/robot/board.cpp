#include "balancebot/robot/board.hpp"

#include "balancebot/core/input_file.hpp"
#include "balancebot/params/yaml_text.hpp"
#include "balancebot/params/yaml_visitors.hpp"

#include <Eigen/LU>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace bb {

namespace {

using yaml_visit::DocWriter;
using yaml_visit::Loader;
using yaml_visit::Reporter;
using yaml_visit::short_number;

bool one_of(int x, std::initializer_list<int> allowed) {
  for (int a : allowed)
    if (a == x) return true;
  return false;
}

std::string list_text(std::initializer_list<int> allowed) {
  std::string s;
  for (int a : allowed) s += (s.empty() ? "" : ", ") + std::to_string(a);
  return s;
}

/// Rules that the per-key ranges cannot express.
void check_rules(const Board& b, Reporter& rep) {
  auto check_set = [&](const char* key, int value, std::initializer_list<int> allowed) {
    if (!one_of(value, allowed)) rep.add(key, "must be one of " + list_text(allowed) + ", got " + std::to_string(value));
  };
  check_set("imu.gyro_range_dps", b.imu.gyro_range_dps, {250, 500, 1000, 2000});
  check_set("imu.accel_range_g", b.imu.accel_range_g, {2, 4, 8, 16});
  check_set("imu.dlpf_hz", b.imu.dlpf_hz, {184, 92, 41, 20, 10, 5});

  const Eigen::Matrix3d& r = b.imu.rotation;
  const double ortho = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6) {
    rep.add("imu.rotation", "must be orthonormal (R R^T = I; rows of unit length at right angles), off by " + short_number(ortho));
  } else if (r.determinant() < 0.0) {
    rep.add("imu.rotation", "must be a proper rotation (det +1), got a reflection (det -1): flip the sign of one row");
  }

  const std::pair<const char*, const EncoderBoardParams*> encoders[] = {{"encoder_left", &b.encoder_left},
                                                                         {"encoder_right", &b.encoder_right}};
  for (const auto& [key, e] : encoders) {
    if (e->sign == 0) rep.add(std::string(key) + ".sign", "must be +1 or -1, got 0");
    if (e->path.empty()) rep.add(std::string(key) + ".path", "must name the encoder's device");
  }
  if (b.encoder_left.path == b.encoder_right.path && !b.encoder_left.path.empty())
    rep.add("encoder_right.path", "is the same device as encoder_left.path");

  const std::pair<const char*, const MotorBoardParams*> motors[] = {{"motors.left", &b.motors.left},
                                                                     {"motors.right", &b.motors.right}};
  for (const auto& [key, m] : motors) {
    const std::string k = key;
    if (m->polarity == 0) rep.add(k + ".polarity", "must be +1 or -1, got 0");
    if (m->pwm_chip.empty()) rep.add(k + ".pwm_chip", "must name the PWM chip");
    if (m->dir_a.chip.empty()) rep.add(k + ".dir_a.chip", "must name the GPIO chip");
    if (m->dir_b.chip.empty()) rep.add(k + ".dir_b.chip", "must name the GPIO chip");
    if (m->dir_a.chip == m->dir_b.chip && m->dir_a.line == m->dir_b.line)
      rep.add(k + ".dir_b", "is the same GPIO line as " + k + ".dir_a");
  }
  if (b.motors.left.pwm_chip == b.motors.right.pwm_chip && b.motors.left.pwm_channel == b.motors.right.pwm_channel)
    rep.add("motors.right.pwm_channel", "is the same PWM channel as motors.left");
  if (b.motors.standby.chip.empty()) rep.add("motors.standby.chip", "must name the GPIO chip");

  if (b.imu.data_ready.mode == DataReadyMode::gpio && b.imu.data_ready.gpio.chip.empty())
    rep.add("imu.data_ready.gpio.chip", "must name the GPIO chip (or set imu.data_ready.mode: timer)");
  if (b.match.kernel_major_min > b.match.kernel_major_max)
    rep.add("match.kernel_major_min", "must not exceed match.kernel_major_max (" + std::to_string(b.match.kernel_major_max) + ")");
  if (b.adc.battery.channel == b.adc.dc_jack.channel) rep.add("adc.dc_jack.channel", "is the same channel as adc.battery.channel");
  if (b.imu.i2c_device.empty()) rep.add("imu.i2c_device", "must name the i2c-dev device");
  b.pinmux.each_pad([&](const char* key, const PadParams& pad) {
    if (pad.offset != 0 && (pad.mode & ~b.pinmux.mode_mask) != 0)
      rep.add("pinmux." + std::string(key) + ".mode",
              "must fit in pinmux.mode_mask (" + std::to_string(b.pinmux.mode_mask) + "), got " + std::to_string(pad.mode));
  });
}

Board load_from_text(const std::string& text, const std::string& source) {
  YAML::Node root = load_yaml_map_or_throw<BoardError>(text, source, "sections");
  std::vector<ConfigIssue> issues;
  Reporter rep(source, {}, issues);
  Board b;
  Loader loader(root, rep);
  b.visit(loader);
  loader.finish();
  if (issues.empty()) check_rules(b, rep);
  if (!issues.empty()) throw BoardError(std::move(issues));
  return b;
}

}  // namespace

Board load_board_text(const std::string& yaml_text, const std::string& source_name) {
  return load_from_text(yaml_text, source_name);
}

Board load_board(const std::string& file_or_name) {
  const std::string builtin = builtin_board_yaml(file_or_name);
  if (!builtin.empty()) return load_from_text(builtin, "<built-in board " + file_or_name + ">");
  const InputFile f = read_input_file(file_or_name);
  if (!f.ok()) {
    std::string names;
    for (const auto& n : builtin_board_names()) names += (names.empty() ? "" : ", ") + n;
    throw BoardError({{file_or_name, 0, 0, "", "the board file " + f.error + " (built-in boards: " + names + ")"}});
  }
  return load_from_text(f.text, file_or_name);
}

std::string board_reference_markdown() {
  DocWriter w;
  Board b;
  b.visit(w);
  return "| key | unit | valid | default | meaning |\n|---|---|---|---|---|\n" + w.str();
}

std::string rooted(const std::string& root, const std::string& path) {
  if (root.empty() || root == "/") return path;
  std::string r = root;
  while (r.size() > 1 && r.back() == '/') r.pop_back();
  if (path.empty()) return r;
  return path.front() == '/' ? r + path : r + "/" + path;
}

}  // namespace bb
