#include "balancebot/robot/hw_check.hpp"

#include "balancebot/robot/adc.hpp"
#include "balancebot/robot/data_ready.hpp"
#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/encoder.hpp"
#include "balancebot/robot/motor.hpp"
#include "balancebot/robot/mpu.hpp"
#include "balancebot/robot/panel.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

namespace bb {

namespace {

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

std::string hex(std::uint64_t v) { return format_text("0x%llx", static_cast<unsigned long long>(v)); }

/// The pad lines: one per pad in the wrong mode, one ok line otherwise; without
/// the debugfs file an ok line saying why the pads were not read and how to.
void check_pads(const Board& b, const std::string& root, std::vector<HwCheckLine>& out) {
  const PinmuxBoardParams& pm = b.pinmux;
  if (pm.pins_file.empty()) return;
  const std::string path = rooted(root, pm.pins_file);
  std::ifstream in(path);
  if (!in) {
    const int err = errno;
    out.push_back({"pinmux", true,
                   "pad modes not checked: " + path + ": " + errno_text(err) +
                       " (debugfs is root only: run hw-check with sudo, and mount it if needed: "
                       "sudo mount -t debugfs none /sys/kernel/debug)"});
    return;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const auto pads = parse_pinctrl_pins(ss.str());
  int checked = 0, wrong = 0;
  pm.each_pad([&](const char* key, const PadParams& pad) {
    if (pad.offset == 0) return;
    const std::uint64_t addr = static_cast<std::uint64_t>(pm.base) + static_cast<std::uint64_t>(pad.offset);
    const std::string dev = std::string("pad_") + key;
    const std::string name = pad.name.empty() ? std::string(key) : pad.name;
    const auto it = pads.find(addr);
    if (it == pads.end()) {
      ++wrong;
      out.push_back({dev, false, name + ": pad " + hex(addr) + " is not in " + path + " (check pinmux.base and pinmux." + key + ".offset)"});
      return;
    }
    ++checked;
    const int mode = static_cast<int>(it->second & static_cast<std::uint32_t>(pm.mode_mask));
    if (mode != pad.mode) {
      ++wrong;
      out.push_back({dev, false, name + " mis-muxed: pad " + hex(addr) + format_text(" (value 0x%08x) is in mode %d, needs mode %d: ", it->second, mode, pad.mode) +
                                     (pad.fix.empty() ? pm.fix : pad.fix)});
    }
  });
  if (wrong == 0) out.push_back({"pinmux", true, std::to_string(checked) + " pads in their modes (" + path + ")"});
}

}  // namespace

std::map<std::uint64_t, std::uint32_t> parse_pinctrl_pins(const std::string& text) {
  std::map<std::uint64_t, std::uint32_t> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.size() < 6 || tok[0] != "pin" || tok.back() != "pinctrl-single") continue;
    const std::string& a = tok[tok.size() - 3];
    const std::string& v = tok[tok.size() - 2];
    char* end = nullptr;
    const unsigned long long addr = std::strtoull(a.c_str(), &end, 16);
    if (a.empty() || *end != '\0') continue;
    const unsigned long long val = std::strtoull(v.c_str(), &end, 16);
    if (v.empty() || *end != '\0' || val > 0xFFFFFFFFull) continue;
    out[addr] = static_cast<std::uint32_t>(val);
  }
  return out;
}

HwCheckResult run_hw_check(const Board& b, const std::string& root, GpioProvider& gpio, const BusFactory& bus_factory,
                           const HwCheckOptions& o) {
  HwCheckResult r;
  auto ok = [&](const std::string& dev, const std::string& text) { r.lines.push_back({dev, true, text}); };
  auto bad = [&](const std::string& dev, const std::string& text) { r.lines.push_back({dev, false, text}); };
  auto guard = [&](const std::string& dev, const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      bad(dev, e.what());
    }
  };

  const MachineFacts facts = read_machine_facts(root);
  r.lines.push_back({"machine", true,
                     "model '" + (facts.model.empty() ? std::string("unknown") : facts.model) + "', kernel " +
                         (facts.kernel_release.empty() ? std::string("unknown") : facts.kernel_release) + ", board " + b.name});
  check_pads(b, root, r.lines);

  // Motors first, forced off, and kept for the motor test.
  std::unique_ptr<SysfsMotorDriver> motors;
  guard("motors", [&] {
    motors = std::make_unique<SysfsMotorDriver>(root, b.motors, gpio);
    ok("motors", "off (standby active, PWM " + b.motors.left.pwm_chip + " ch " + std::to_string(b.motors.left.pwm_channel) + " and " +
                     b.motors.right.pwm_chip + " ch " + std::to_string(b.motors.right.pwm_channel) + " at duty 0)");
  });

  std::unique_ptr<SysfsEncoder> enc[2];
  const EncoderBoardParams* ep[2] = {&b.encoder_left, &b.encoder_right};
  const char* side[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const std::string dev = std::string("encoder_") + side[i];
    guard(dev, [&] {
      enc[i] = std::make_unique<SysfsEncoder>(root, *ep[i], std::string(side[i]) + " encoder (" + ep[i]->connector + ")");
      std::int64_t c = 0;
      if (!enc[i]->read(c)) throw DeviceError(dev, enc[i]->describe(), enc[i]->last_error(), "read failed");
      ok(dev, "count " + std::to_string(c) + " at " + enc[i]->directory());
    });
  }

  guard("imu", [&] {
    std::unique_ptr<RegisterBus> bus = bus_factory ? bus_factory() : open_i2c_register_bus(root, b.imu);
    Mpu9250::Options mo;
    mo.rate_hz = o.rate_hz;
    mo.data_ready_interrupt = b.imu.data_ready.mode == DataReadyMode::gpio;
    std::unique_ptr<DataReady> ready;
    std::string ready_text = "timer at " + format_text("%.0f Hz", o.rate_hz);
    bool ready_ok = true;
    if (mo.data_ready_interrupt) {
      try {
        ready = std::make_unique<GpioDataReady>(gpio.edge(b.imu.data_ready.gpio, b.imu.data_ready.edge, "balancebot hw-check"),
                                                b.imu.data_ready.timeout_s);
        ready_text = "data-ready edges on " + b.imu.data_ready.gpio.chip + " line " + std::to_string(b.imu.data_ready.gpio.line);
      } catch (const std::exception& e) {
        ready_ok = false;
        bad("imu_data_ready", std::string(e.what()) + "; the robot can run with imu.data_ready.mode: timer");
      }
    }
    // After the line's request (mpu.hpp: an INT latched before it makes no edge).
    Mpu9250 mpu(*bus, b.imu, mo);
    if (!ready) ready = std::make_unique<TimerDataReady>(1.0 / o.rate_hz);
    constexpr int kSamples = 20;
    int got = 0, timeouts = 0, stale = 0;
    double acc[3] = {0, 0, 0}, gyr[3] = {0, 0, 0}, temp = 0;
    for (int k = 0; k < kSamples; ++k) {
      if (ready->wait() != DataReady::Result::ready) {
        ++timeouts;
        continue;
      }
      ImuSample s;
      if (!mpu.read(s)) throw DeviceError("IMU", mpu.describe(), mpu.last_error(), "reading the sample failed");
      if (!s.fresh) {
        ++stale;
        continue;
      }
      for (int j = 0; j < 3; ++j) {
        acc[j] += s.accel_mps2[static_cast<std::size_t>(j)];
        gyr[j] += s.gyro_radps[static_cast<std::size_t>(j)];
      }
      temp += s.temp_c;
      ++got;
    }
    if (ready_ok && mo.data_ready_interrupt) {
      if (timeouts > 0)
        bad("imu_data_ready", std::to_string(timeouts) + " of " + std::to_string(kSamples) + " waits saw no edge within " +
                                  format_text("%g s", b.imu.data_ready.timeout_s) +
                                  ": check imu.data_ready (chip, line, edge) or use imu.data_ready.mode: timer");
      else
        ok("imu_data_ready", ready_text);
    }
    if (got == 0) {
      bad("imu", mpu.describe() + ": no new sample in " + std::to_string(kSamples) + " tries (" + std::to_string(stale) + " stale)");
      return;
    }
    for (int j = 0; j < 3; ++j) {
      acc[j] /= got;
      gyr[j] /= got;
    }
    temp /= got;
    // Body angles from gravity: pitch + leaning forward (x forward, z up).
    auto deg = [](double rad) {
      const double d = rad * 180.0 / std::numbers::pi;
      return std::abs(d) < 0.05 ? 0.0 : d;  // no "-0.0"
    };
    const double pitch = deg(std::atan2(-acc[0], acc[2]));
    const double roll = deg(std::atan2(acc[1], acc[2]));
    ok("imu", mpu.describe() + ": accel " + format_text("[%.2f, %.2f, %.2f] m/s^2", acc[0], acc[1], acc[2]) + ", gyro " +
                  format_text("[%.3f, %.3f, %.3f] rad/s", gyr[0], gyr[1], gyr[2]) + ", pitch " + format_text("%.1f deg, roll %.1f deg", pitch, roll) +
                  ", " + format_text("%.1f degC", temp));
  });

  const std::pair<const char*, const AdcInputParams*> adcs[] = {{"battery", &b.adc.battery}, {"dc_jack", &b.adc.dc_jack}};
  // Plain names, not structured bindings: clang before 16 cannot capture a
  // binding in a lambda (the sanitizer and fuzz builds use Debian's clang 14).
  for (const auto& adc : adcs) {
    const char* const name = adc.first;
    const AdcInputParams* const in = adc.second;
    guard(name, [&] {
      IioVoltage v(root, b.adc, *in, std::string(name) + " voltage");
      double volts = 0.0;
      v.read(volts);
      ok(name, format_text("%.2f V", volts) + " (" + v.path() + ")");
    });
  }

  const std::pair<const char*, const GpioRef*> buttons[] = {{"button_pause", &b.buttons.pause}, {"button_mode", &b.buttons.mode}};
  for (const auto& button : buttons) {
    const char* const name = button.first;
    const GpioRef* const ref = button.second;
    guard(name, [&] {
      Button btn(gpio, *ref, name);
      const int p = btn.pressed();
      if (p < 0) throw DeviceError(name, ref->chip, EIO, "reading the line failed");
      ok(name, std::string(p ? "pressed" : "released") + " (" + ref->chip + " line " + std::to_string(ref->line) + ")");
    });
  }

  const std::pair<const char*, const std::string*> leds[] = {{"led_red", &b.leds.red}, {"led_green", &b.leds.green}};
  for (const auto& l : leds) {
    const char* const name = l.first;
    const std::string* const dir = l.second;
    guard(name, [&] {
      SysfsLed led(root, *dir, name);
      ok(name, "off (" + rooted(root, *dir) + "/brightness)");
    });
  }

  guard("dsm", [&] {
    const std::string path = rooted(root, b.dsm.uart);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw DeviceError("DSM receiver port", path, errno, "check dsm.uart (UART4 is /dev/ttyS4 on every kernel; /dev/ttyO4 is a link some 4.x images add)");
    ::close(fd);
    ok("dsm", path + " opens (the radio's frames are checked by the DSM receiver's own test)");
  });

  if (o.motors) {
    if (!motors || !enc[0] || !enc[1]) {
      bad("motor_test", "skipped: the motors and both encoders must be ok first");
    } else {
      for (int i = 0; i < 2; ++i) {
        const std::string dev = std::string("motor_test_") + side[i];
        std::int64_t before[2] = {0, 0}, after[2] = {0, 0};
        bool read_ok = enc[0]->read(before[0]) && enc[1]->read(before[1]);
        // Forward for this wheel as the robot configuration has it.
        const double u = o.duty * o.motor_polarity[i];
        const bool set_ok = i == 0 ? motors->set(u, 0.0) : motors->set(0.0, u);
        // This wheel's count while it spins: its range and how often it changed
        // tell an encoder that counts only +-1 (one input missing) from a still one.
        std::int64_t lo = 0, hi = 0, last = before[i];
        int changes = 0;
        const auto t_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.spin_s);
        while (std::chrono::steady_clock::now() < t_end) {
          sleep_s(std::min(0.005, o.spin_s));
          std::int64_t c = 0;
          if (!enc[i]->read(c)) {
            read_ok = false;
            break;
          }
          if (c != last) ++changes;
          last = c;
          lo = std::min(lo, c - before[i]);
          hi = std::max(hi, c - before[i]);
        }
        read_ok = enc[0]->read(after[0]) && enc[1]->read(after[1]) && read_ok;
        motors->disable();
        if (!set_ok || !read_ok) {
          bad(dev, "device error during the test: " + errno_text(set_ok ? enc[i]->last_error() : motors->last_error()));
          continue;
        }
        const std::int64_t own = (after[i] - before[i]) * o.encoder_polarity[i];
        const std::int64_t other = after[1 - i] - before[1 - i];
        const std::string counts = std::to_string(own) + " counts forward, " + side[1 - i] + " encoder " + std::to_string(other);
        const MotorBoardParams& m = i == 0 ? b.motors.left : b.motors.right;
        const std::string where = "motor " + m.connector + ", encoder " + ep[i]->connector;
        if (own >= o.min_counts && std::abs(other) < o.min_counts) {
          ok(dev, "moved forward: " + counts);
        } else if (own <= -o.min_counts) {
          bad(dev, "moved backward: " + counts + ". Motor or encoder direction is inverted: flip motors." + side[i] +
                       ".polarity or encoder_" + side[i] + ".sign in the board file (or the robot configuration's motors." + side[i] +
                       ".motor_polarity / encoder_polarity)");
        } else if (std::abs(other) >= o.min_counts) {
          bad(dev, "the other wheel's encoder moved: " + counts + ". Motors or encoders are swapped (" + where + ")");
        } else if (changes >= 2 && hi - lo <= 2) {
          // A quadrature counter that sees only one of its inputs steps up and
          // back on each edge: -1, 0, +1 while the wheel turns.
          const PadParams& pad_a = i == 0 ? b.pinmux.encoder_left_a : b.pinmux.encoder_right_a;
          const std::string fix = pad_a.offset != 0 && !pad_a.fix.empty() ? pad_a.fix : b.pinmux.fix;
          bad(dev, "counts only +-1: encoder " + ep[i]->connector + " changed " + std::to_string(changes) + " times between " +
                       std::to_string(lo) + " and " + std::to_string(hi) + " while the wheel turned (" + counts +
                       "). One of its A/B inputs does not reach the counter: a mis-muxed pad (the pad_ lines, run as root) or a loose "
                       "encoder wire" + (fix.empty() ? std::string(".") : ". " + (pad_a.name.empty() ? std::string("Pad") : pad_a.name) + ": " + fix));
        } else {
          bad(dev, "did not move: " + counts + ". Check " + where + ", the battery and the wheel (duty " + format_text("%.2f", o.duty) + ")");
        }
      }
    }
  }
  return r;
}

}  // namespace bb
