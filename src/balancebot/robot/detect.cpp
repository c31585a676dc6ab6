#include "balancebot/robot/detect.hpp"

#include "balancebot/robot/encoder.hpp"
#include "balancebot/robot/motor.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <cstdlib>

namespace bb {

MachineFacts read_machine_facts(const std::string& root) {
  MachineFacts f;
  if (auto m = read_text_file(rooted(root, "/proc/device-tree/model"))) f.model = *m;
  if (auto r = read_text_file(rooted(root, "/proc/sys/kernel/osrelease"))) {
    f.kernel_release = *r;
    char* end = nullptr;
    const long major = std::strtol(r->c_str(), &end, 10);
    if (end != r->c_str()) f.kernel_major = static_cast<int>(major);
  }
  return f;
}

BoardCheck check_board(const Board& b, const std::string& root, const MachineFacts& facts) {
  BoardCheck c;
  c.board = b.name;
  auto add = [&](bool ok, std::string what) { c.findings.push_back({ok, std::move(what)}); };

  if (!b.match.model_contains.empty()) {
    if (facts.model.empty())
      add(false, "no device-tree model (" + rooted(root, "/proc/device-tree/model") + " missing): not a device-tree board");
    else
      add(facts.model.find(b.match.model_contains) != std::string::npos,
          "model '" + facts.model + "' " + (facts.model.find(b.match.model_contains) != std::string::npos ? "contains" : "does not contain") +
              " '" + b.match.model_contains + "'");
  }
  const bool in_range = facts.kernel_major >= b.match.kernel_major_min && facts.kernel_major <= b.match.kernel_major_max;
  add(in_range, "kernel " + (facts.kernel_release.empty() ? std::string("unknown") : facts.kernel_release) + " is " +
                    (in_range ? "within" : "outside") + " major versions " + std::to_string(b.match.kernel_major_min) + ".." +
                    std::to_string(b.match.kernel_major_max));

  const std::pair<const char*, const EncoderBoardParams*> enc[] = {{"left", &b.encoder_left}, {"right", &b.encoder_right}};
  for (const auto& [side, e] : enc) {
    const auto dir = resolve_encoder_dir(root, *e);
    const char* file = e->interface == EncoderInterface::eqep ? "/position" : "/count0/count";
    const bool ok = dir && path_exists(*dir + file);
    add(ok, std::string(side) + " encoder (" + (e->interface == EncoderInterface::eqep ? "eqep" : "counter") + ") " +
                (ok ? "at " + *dir : "not found: " + (dir ? *dir + file + " missing" : e->path + " not present")));
  }
  const std::pair<const char*, const MotorBoardParams*> mot[] = {{"left", &b.motors.left}, {"right", &b.motors.right}};
  for (const auto& [side, m] : mot) {
    const auto chip = resolve_class_device(root, "/sys/class/pwm", "pwmchip", m->pwm_chip);
    add(chip.has_value(), std::string(side) + " motor PWM chip " + m->pwm_chip + (chip ? " at " + *chip : " not found under /sys/class/pwm"));
  }
  const auto iio = find_iio_device(root, b.adc.iio_name);
  add(iio.has_value(), "ADC '" + b.adc.iio_name + "' " + (iio ? "at " + *iio : "not found under /sys/bus/iio/devices"));
  const std::string i2c = rooted(root, b.imu.i2c_device);
  add(path_exists(i2c), "IMU bus " + i2c + (path_exists(i2c) ? " present" : " missing"));
  return c;
}

std::vector<BoardCheck> detect_builtin_boards(const std::string& root) {
  const MachineFacts facts = read_machine_facts(root);
  std::vector<BoardCheck> out;
  for (const auto& name : builtin_board_names()) out.push_back(check_board(load_board(name), root, facts));
  return out;
}

}  // namespace bb
