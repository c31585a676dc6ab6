/// `balancebot hw-check`: probe every device of a board and print one line per
/// device; --motors spins each wheel briefly and checks its encoder.
#include "command.hpp"

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/fake_kernel.hpp"
#include "balancebot/robot/fake_tree.hpp"
#include "balancebot/robot/hw_check.hpp"
#include "balancebot/robot/orient.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace bb::app {
namespace {

struct HwCheckCliOptions {
  CommonOptions common;
  std::string board, root = "/";
  bool motors = false, yes = false, fake_devices = false, orient = false, force = false;
  double duty = 0.2, spin_s = 0.5;
  std::string write;
};

/// The board to check: --board, or the one --detect finds; `text` gets its YAML.
Board pick_board(const HwCheckCliOptions& o, std::string* text = nullptr) {
  std::string name = o.board;
  if (name.empty()) {
    for (const auto& c : detect_builtin_boards(o.root))
      if (c.matches()) {
        name = c.board;
        break;
      }
    if (name.empty())
      throw UsageError("hw-check: no built-in board matches this machine (balancebot board --detect says why): give --board FILE|NAME");
  }
  Board b;
  try {
    b = load_board(name);
  } catch (const BoardError& e) {
    throw UsageError(e.what());
  }
  if (text) {
    *text = builtin_board_yaml(name);
    if (text->empty()) {
      std::ifstream in(name);
      std::stringstream ss;
      ss << in.rdbuf();
      *text = ss.str();
    }
  }
  return b;
}

/// --orient: the three poses, the rotation they give, and the board file written with it.
void run_orient_step(const HwCheckCliOptions& o, double rate_hz) {
  std::string text;
  const Board b = pick_board(o, &text);
  std::unique_ptr<RegisterBus> bus;
  FakeMpu* fake = nullptr;
  if (o.fake_devices) {
    auto f = make_fake_mpu(b);
    fake = f.get();
    bus = std::move(f);
  } else {
    bus = open_i2c_register_bus(o.root, b.imu);
  }
  ImuBoardParams chip = b.imu;  // read in the chip frame
  chip.rotation = Eigen::Matrix3d::Identity();
  Mpu9250::Options mo;
  mo.rate_hz = rate_hz;
  mo.data_ready_interrupt = false;
  Mpu9250 mpu(*bus, chip, mo);
  TimerDataReady ready(1.0 / rate_hz);
  // With --fake-devices a scripted user tilts a robot built as the board says.
  const OrientScript script = fake ? scripted_orient_user(*fake, b.imu.rotation) : OrientScript{};
  std::cerr << "hw-check --orient: board " << b.name << ", " << mpu.describe() << ". Three poses, each confirmed with Enter.\n";
  const OrientDerivation d = run_orient(mpu, ready, STDIN_FILENO, std::cerr, script);
  if (!d.ok) throw std::runtime_error("hw-check --orient: " + d.message);
  std::cout << d.message << "\n";
  std::cout << (d.rotation.isApprox(b.imu.rotation) ? "the board " + b.name + " has this rotation\n"
                                                     : "the board " + b.name + " has " + rotation_yaml(b.imu.rotation) +
                                                           ": write the measured one with --write FILE\n");
  if (!o.write.empty()) {
    write_file_replacing(o.write, board_yaml_with_rotation(text, d.rotation, o.write), o.force);
    std::cout << "wrote " << o.write << " (board " << b.name << " with the measured imu.rotation)\n";
  }
}

void setup_hw_check(CLI::App& root) {
  auto o = std::make_shared<HwCheckCliOptions>();
  CLI::App* sub = root.add_subcommand("hw-check", "Probe every device of the robot and print one line per device");
  add_common_options(sub, o->common);
  sub->add_option("--board", o->board, "Board file or built-in name (default: the built-in board --detect finds)")->type_name("FILE|NAME");
  sub->add_option("--root", o->root, "Root directory the devices' /sys and /dev paths are under (default /; a fake tree in tests)")
      ->type_name("DIR");
  sub->add_flag("--motors", o->motors, "Also spin each wheel briefly at low duty and check its encoder (asks first; WHEELS MOVE)");
  sub->add_flag("--yes", o->yes, "Do not ask before --motors spins the wheels");
  sub->add_option("--duty", o->duty, "Motor test duty (default 0.2)")->check(CLI::Range(0.05, 0.6));
  sub->add_option("--spin-s", o->spin_s, "Motor test time per wheel [s] (default 0.5)")->check(CLI::Range(0.05, 3.0));
  sub->add_flag("--orient", o->orient,
                "Measure imu.rotation instead: hold the robot upright, tilted forward, tilted onto the right wheel (Enter after each)");
  sub->add_option("--write", o->write, "With --orient: write the board with the measured imu.rotation to FILE")->type_name("FILE");
  sub->add_flag("--force", o->force, "With --write: replace FILE if it exists");
  sub->add_flag("--fake-devices", o->fake_devices,
                "Use in-process fakes for the I2C IMU and the GPIO lines (a fake tree from `board --fake-tree` has no character devices)");
  sub->footer(
      "\nExamples:\n"
      "  balancebot board --fake-tree fake --board bbblue-5x > /dev/null  # a fake device tree\n"
      "  balancebot hw-check --root fake --fake-devices                   # probe it\n"
      "  sudo balancebot hw-check --motors                                # on the robot: also spin each wheel (not run by the tests)\n"
      "  sudo balancebot hw-check --orient --write myboard.yaml           # on the robot: measure the IMU's mounting\n");
  sub->callback([o] {
    const Config cfg = o->common.load();
    if (!o->write.empty() && !o->orient) throw UsageError("hw-check: --write goes with --orient");
    if (o->orient && o->motors) throw UsageError("hw-check: --orient and --motors run one at a time");
    if (o->orient) {
      run_orient_step(*o, 1.0 / cfg.control.dt_s);
      return;
    }
    const Board b = pick_board(*o);
    HwCheckOptions ho;
    ho.rate_hz = 1.0 / cfg.control.dt_s;
    ho.motors = o->motors;
    ho.duty = o->duty;
    ho.spin_s = o->spin_s;
    ho.motor_polarity[0] = cfg.motors.left.motor_polarity;
    ho.motor_polarity[1] = cfg.motors.right.motor_polarity;
    ho.encoder_polarity[0] = cfg.motors.left.encoder_polarity;
    ho.encoder_polarity[1] = cfg.motors.right.encoder_polarity;
    if (o->motors && !o->yes) {
      std::cerr << "hw-check --motors spins each wheel for " << o->spin_s << " s at duty " << o->duty
                << ". Lift the robot so the wheels turn freely, then type yes: " << std::flush;
      std::string answer;
      if (!std::getline(std::cin, answer) || answer != "yes") throw UsageError("hw-check: motor test not confirmed (type yes, or give --yes)");
    }
    std::unique_ptr<GpioProvider> gpio;
    BusFactory bus;
    // The fake devices refuse what the kernel refuses (robot/fake_kernel.hpp).
    std::unique_ptr<FakeKernel> kernel;
    if (o->fake_devices) {
      kernel = std::make_unique<FakeKernel>(o->root);
      auto fake = make_fake_gpio(b);
      bus = [&b, g = fake.get()] { return std::unique_ptr<RegisterBus>(make_fake_mpu(b, g)); };  // INT wired to the data-ready line
      gpio = std::move(fake);
    } else {
      gpio = make_libgpiod_provider(o->root);
    }
    const HwCheckResult r = run_hw_check(b, o->root, *gpio, bus, ho);
    if (o->common.json) {
      nlohmann::json lines = nlohmann::json::array();
      for (const auto& l : r.lines) lines.push_back({{"device", l.device}, {"ok", l.ok}, {"text", l.text}});
      std::cout << nlohmann::json{{"board", b.name}, {"ok", r.all_ok()}, {"devices", lines}}.dump(2) << "\n";
    } else {
      for (const auto& l : r.lines) std::cout << (l.ok ? "ok      " : "PROBLEM ") << l.device << ": " << l.text << "\n";
      std::cout << (r.all_ok() ? "all devices ok\n" : "some devices need attention (lines marked PROBLEM)\n");
    }
    if (!r.all_ok()) throw std::runtime_error("hw-check found problems");
  });
}

}  // namespace
BB_REGISTER_COMMAND("hw-check", setup_hw_check);
}  // namespace bb::app
