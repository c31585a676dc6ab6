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

std::string hex_text(std::uint64_t v) { return format_text("0x%llx", static_cast<unsigned long long>(v)); }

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
      out.push_back({dev, false, name + ": pad " + hex_text(addr) + " is not in " + path + " (check pinmux.base and pinmux." + key + ".offset)"});
      return;
    }
    ++checked;
    const int mode = static_cast<int>(it->second & static_cast<std::uint32_t>(pm.mode_mask));
    if (mode != pad.mode) {
      ++wrong;
      out.push_back({dev, false, name + " mis-muxed: pad " + hex_text(addr) + format_text(" (value 0x%08x) is in mode %d, needs mode %d: ", it->second, mode, pad.mode) +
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

namespace {

// ---- the stages of run_hw_check, one per device, in the order it runs them.

/// The check's lines: ok, bad, and a device's check whose exception is its bad line.
struct HwReport {
  HwCheckResult& r;
  void ok(const std::string& dev, const std::string& text) const { r.lines.push_back({dev, true, text}); }
  void bad(const std::string& dev, const std::string& text) const { r.lines.push_back({dev, false, text}); }
  void guard(const std::string& dev, const std::function<void()>& f) const {
    try {
      f();
    } catch (const std::exception& e) {
      bad(dev, e.what());
    }
  }
};

constexpr const char* kSide[2] = {"left", "right"};

/// Motors first, forced off, and kept for the motor test.
std::unique_ptr<SysfsMotorDriver> check_motors(const HwReport& rep, const Board& b, const std::string& root, GpioProvider& gpio) {
  std::unique_ptr<SysfsMotorDriver> motors;
  rep.guard("motors", [&] {
    motors = std::make_unique<SysfsMotorDriver>(root, b.motors, gpio);
    rep.ok("motors", "off (standby active, PWM " + b.motors.left.pwm_chip + " ch " + std::to_string(b.motors.left.pwm_channel) + " and " +
                         b.motors.right.pwm_chip + " ch " + std::to_string(b.motors.right.pwm_channel) + " at duty 0)");
  });
  return motors;
}

/// Each encoder opened and read once; kept for the motor test.
void check_encoders(const HwReport& rep, const Board& b, const std::string& root, std::unique_ptr<SysfsEncoder> (&enc)[2]) {
  const EncoderBoardParams* ep[2] = {&b.encoder_left, &b.encoder_right};
  for (int i = 0; i < 2; ++i) {
    const std::string dev = std::string("encoder_") + kSide[i];
    rep.guard(dev, [&] {
      enc[i] = std::make_unique<SysfsEncoder>(root, *ep[i], std::string(kSide[i]) + " encoder (" + ep[i]->connector + ")");
      std::int64_t c = 0;
      if (!enc[i]->read(c)) throw DeviceError(dev, enc[i]->describe(), enc[i]->last_error(), "read failed");
      rep.ok(dev, "count " + std::to_string(c) + " at " + enc[i]->directory());
    });
  }
}

/// The mean of the IMU's fresh samples over kSamples waits for data-ready.
struct ImuMeans {
  static constexpr int kSamples = 20;
  int got = 0, timeouts = 0, stale = 0;
  double acc[3] = {0, 0, 0}, gyr[3] = {0, 0, 0}, temp = 0;
};

ImuMeans read_imu_means(Mpu9250& mpu, DataReady& ready) {
  ImuMeans m;
  for (int k = 0; k < ImuMeans::kSamples; ++k) {
    if (ready.wait() != DataReady::Result::ready) {
      ++m.timeouts;
      continue;
    }
    ImuSample s;
    if (!mpu.read(s)) throw DeviceError("IMU", mpu.describe(), mpu.last_error(), "reading the sample failed");
    if (!s.fresh) {
      ++m.stale;
      continue;
    }
    for (int j = 0; j < 3; ++j) {
      m.acc[j] += s.accel_mps2[static_cast<std::size_t>(j)];
      m.gyr[j] += s.gyro_radps[static_cast<std::size_t>(j)];
    }
    m.temp += s.temp_c;
    ++m.got;
  }
  if (m.got > 0) {
    for (int j = 0; j < 3; ++j) {
      m.acc[j] /= m.got;
      m.gyr[j] /= m.got;
    }
    m.temp /= m.got;
  }
  return m;
}

/// The IMU and its data-ready line: 20 samples, their means, pitch and roll from gravity.
void check_imu(const HwReport& rep, const Board& b, const std::string& root, GpioProvider& gpio, const BusFactory& bus_factory,
               const HwCheckOptions& o) {
  rep.guard("imu", [&] {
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
        rep.bad("imu_data_ready", std::string(e.what()) + "; the robot can run with imu.data_ready.mode: timer");
      }
    }
    // After the line's request (mpu.hpp: an INT latched before it makes no edge).
    Mpu9250 mpu(*bus, b.imu, mo);
    if (!ready) ready = std::make_unique<TimerDataReady>(1.0 / o.rate_hz);
    const ImuMeans m = read_imu_means(mpu, *ready);
    if (ready_ok && mo.data_ready_interrupt) {
      if (m.timeouts > 0)
        rep.bad("imu_data_ready", std::to_string(m.timeouts) + " of " + std::to_string(ImuMeans::kSamples) + " waits saw no edge within " +
                                      format_text("%g s", b.imu.data_ready.timeout_s) +
                                      ": check imu.data_ready (chip, line, edge) or use imu.data_ready.mode: timer");
      else
        rep.ok("imu_data_ready", ready_text);
    }
    if (m.got == 0) {
      rep.bad("imu", mpu.describe() + ": no new sample in " + std::to_string(ImuMeans::kSamples) + " tries (" + std::to_string(m.stale) +
                         " stale)");
      return;
    }
    // Body angles from gravity: pitch + leaning forward (x forward, z up).
    auto deg = [](double rad) {
      const double d = rad * 180.0 / std::numbers::pi;
      return std::abs(d) < 0.05 ? 0.0 : d;  // no "-0.0"
    };
    const double pitch = deg(std::atan2(-m.acc[0], m.acc[2]));
    const double roll = deg(std::atan2(m.acc[1], m.acc[2]));
    rep.ok("imu", mpu.describe() + ": accel " + format_text("[%.2f, %.2f, %.2f] m/s^2", m.acc[0], m.acc[1], m.acc[2]) + ", gyro " +
                      format_text("[%.3f, %.3f, %.3f] rad/s", m.gyr[0], m.gyr[1], m.gyr[2]) + ", pitch " +
                      format_text("%.1f deg, roll %.1f deg", pitch, roll) + ", " + format_text("%.1f degC", m.temp));
  });
}

/// The ADC's voltages, the buttons, the LEDs and the DSM receiver's port.
void check_panel(const HwReport& rep, const Board& b, const std::string& root, GpioProvider& gpio) {
  const std::pair<const char*, const AdcInputParams*> adcs[] = {{"battery", &b.adc.battery}, {"dc_jack", &b.adc.dc_jack}};
  // Plain names, not structured bindings: clang before 16 cannot capture a
  // binding in a lambda (the sanitizer and fuzz builds use Debian's clang 14).
  for (const auto& adc : adcs) {
    const char* const name = adc.first;
    const AdcInputParams* const in = adc.second;
    rep.guard(name, [&] {
      IioVoltage v(root, b.adc, *in, std::string(name) + " voltage");
      double volts = 0.0;
      v.read(volts);
      rep.ok(name, format_text("%.2f V", volts) + " (" + v.path() + ")");
    });
  }
  const std::pair<const char*, const GpioRef*> buttons[] = {{"button_pause", &b.buttons.pause}, {"button_mode", &b.buttons.mode}};
  for (const auto& button : buttons) {
    const char* const name = button.first;
    const GpioRef* const ref = button.second;
    rep.guard(name, [&] {
      Button btn(gpio, *ref, name);
      const int p = btn.pressed();
      if (p < 0) throw DeviceError(name, ref->chip, EIO, "reading the line failed");
      rep.ok(name, std::string(p ? "pressed" : "released") + " (" + ref->chip + " line " + std::to_string(ref->line) + ")");
    });
  }
  const std::pair<const char*, const std::string*> leds[] = {{"led_red", &b.leds.red}, {"led_green", &b.leds.green}};
  for (const auto& l : leds) {
    const char* const name = l.first;
    const std::string* const dir = l.second;
    rep.guard(name, [&] {
      SysfsLed led(root, *dir, name);
      rep.ok(name, "off (" + rooted(root, *dir) + "/brightness)");
    });
  }
  rep.guard("dsm", [&] {
    const std::string path = rooted(root, b.dsm.uart);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw DeviceError("DSM receiver port", path, errno, "check dsm.uart (UART4 is /dev/ttyS4 on every kernel; /dev/ttyO4 is a link some 4.x images add)");
    ::close(fd);
    rep.ok("dsm", path + " opens (the radio's frames are checked by the DSM receiver's own test)");
  });
}

/// One wheel spun forward for o.spin_s: both encoders before and after, this
/// wheel's count while it spins (its range and how often it changed tell an
/// encoder that counts only +-1, one input missing, from a still one).
struct Spin {
  bool set_ok = false, read_ok = false;
  std::int64_t before[2] = {0, 0}, after[2] = {0, 0};
  std::int64_t lo = 0, hi = 0;
  int changes = 0;
};

Spin spin_wheel(int i, SysfsMotorDriver& motors, std::unique_ptr<SysfsEncoder> (&enc)[2], const HwCheckOptions& o) {
  Spin sp;
  sp.read_ok = enc[0]->read(sp.before[0]) && enc[1]->read(sp.before[1]);
  // Forward for this wheel as the robot configuration has it.
  const double u = o.duty * o.motor_polarity[i];
  sp.set_ok = i == 0 ? motors.set(u, 0.0) : motors.set(0.0, u);
  std::int64_t last = sp.before[i];
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.spin_s);
  while (std::chrono::steady_clock::now() < t_end) {
    sleep_s(std::min(0.005, o.spin_s));
    std::int64_t c = 0;
    if (!enc[i]->read(c)) {
      sp.read_ok = false;
      break;
    }
    if (c != last) ++sp.changes;
    last = c;
    sp.lo = std::min(sp.lo, c - sp.before[i]);
    sp.hi = std::max(sp.hi, c - sp.before[i]);
  }
  sp.read_ok = enc[0]->read(sp.after[0]) && enc[1]->read(sp.after[1]) && sp.read_ok;
  motors.disable();
  return sp;
}

/// What a wheel's spin says: forward, backward, the other wheel, +-1 only, or still.
void judge_spin(const HwReport& rep, const Board& b, int i, const Spin& sp, const HwCheckOptions& o) {
  const std::string dev = std::string("motor_test_") + kSide[i];
  const EncoderBoardParams& ep = i == 0 ? b.encoder_left : b.encoder_right;
  const std::int64_t own = (sp.after[i] - sp.before[i]) * o.encoder_polarity[i];
  const std::int64_t other = sp.after[1 - i] - sp.before[1 - i];
  const std::string counts = std::to_string(own) + " counts forward, " + kSide[1 - i] + " encoder " + std::to_string(other);
  const MotorBoardParams& m = i == 0 ? b.motors.left : b.motors.right;
  const std::string where = "motor " + m.connector + ", encoder " + ep.connector;
  if (own >= o.min_counts && std::abs(other) < o.min_counts) {
    rep.ok(dev, "moved forward: " + counts);
  } else if (own <= -o.min_counts) {
    rep.bad(dev, "moved backward: " + counts + ". Motor or encoder direction is inverted: flip motors." + kSide[i] +
                     ".polarity or encoder_" + kSide[i] + ".sign in the board file (or the robot configuration's motors." + kSide[i] +
                     ".motor_polarity / encoder_polarity)");
  } else if (std::abs(other) >= o.min_counts) {
    rep.bad(dev, "the other wheel's encoder moved: " + counts + ". Motors or encoders are swapped (" + where + ")");
  } else if (sp.changes >= 2 && sp.hi - sp.lo <= 2) {
    // A quadrature counter that sees only one of its inputs steps up and
    // back on each edge: -1, 0, +1 while the wheel turns.
    const PadParams& pad_a = i == 0 ? b.pinmux.encoder_left_a : b.pinmux.encoder_right_a;
    const std::string fix = pad_a.offset != 0 && !pad_a.fix.empty() ? pad_a.fix : b.pinmux.fix;
    rep.bad(dev, "counts only +-1: encoder " + ep.connector + " changed " + std::to_string(sp.changes) + " times between " +
                     std::to_string(sp.lo) + " and " + std::to_string(sp.hi) + " while the wheel turned (" + counts +
                     "). One of its A/B inputs does not reach the counter: a mis-muxed pad (the pad_ lines, run as root) or a loose "
                     "encoder wire" + (fix.empty() ? std::string(".") : ". " + (pad_a.name.empty() ? std::string("Pad") : pad_a.name) + ": " + fix));
  } else {
    rep.bad(dev, "did not move: " + counts + ". Check " + where + ", the battery and the wheel (duty " + format_text("%.2f", o.duty) + ")");
  }
}

/// --motors: each wheel in turn, once the motors and both encoders are ok.
void motor_test(const HwReport& rep, const Board& b, SysfsMotorDriver* motors, std::unique_ptr<SysfsEncoder> (&enc)[2],
                const HwCheckOptions& o) {
  if (!motors || !enc[0] || !enc[1]) {
    rep.bad("motor_test", "skipped: the motors and both encoders must be ok first");
    return;
  }
  for (int i = 0; i < 2; ++i) {
    const Spin sp = spin_wheel(i, *motors, enc, o);
    if (!sp.set_ok || !sp.read_ok) {
      rep.bad(std::string("motor_test_") + kSide[i],
              "device error during the test: " + errno_text(sp.set_ok ? enc[i]->last_error() : motors->last_error()));
      continue;
    }
    judge_spin(rep, b, i, sp, o);
  }
}

}  // namespace

HwCheckResult run_hw_check(const Board& b, const std::string& root, GpioProvider& gpio, const BusFactory& bus_factory,
                           const HwCheckOptions& o) {
  HwCheckResult r;
  const HwReport rep{r};
  const MachineFacts facts = read_machine_facts(root);
  r.lines.push_back({"machine", true,
                     "model '" + (facts.model.empty() ? std::string("unknown") : facts.model) + "', kernel " +
                         (facts.kernel_release.empty() ? std::string("unknown") : facts.kernel_release) + ", board " + b.name});
  check_pads(b, root, r.lines);
  std::unique_ptr<SysfsMotorDriver> motors = check_motors(rep, b, root, gpio);
  std::unique_ptr<SysfsEncoder> enc[2];
  check_encoders(rep, b, root, enc);
  check_imu(rep, b, root, gpio, bus_factory, o);
  check_panel(rep, b, root, gpio);
  if (o.motors) motor_test(rep, b, motors.get(), enc, o);
  return r;
}

}  // namespace bb
