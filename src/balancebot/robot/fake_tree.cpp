#include "balancebot/robot/fake_tree.hpp"

#include "balancebot/robot/mpu.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace bb {

namespace fs = std::filesystem;

namespace {

void write_tree_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

/// A class entry: the device directory under /sys/devices/platform/ocp and a relative symlink to it.
fs::path linked_device(const fs::path& root, const std::string& class_dir, const std::string& device, const std::string& entry) {
  const fs::path dev = root / "sys/devices/platform/ocp" / device / entry;
  fs::create_directories(dev);
  const fs::path link = root / fs::path(class_dir).relative_path() / entry;
  fs::create_directories(link.parent_path());
  if (!fs::exists(fs::symlink_status(link))) fs::create_directory_symlink(fs::relative(dev, link.parent_path()), link);
  return dev;
}

std::string raw_for(double volts, const AdcInputParams& in, int raw_max) {
  const double raw = std::clamp(std::round((volts - in.offset_v) / in.scale_v), 0.0, static_cast<double>(raw_max));
  return std::to_string(static_cast<long long>(raw)) + "\n";
}

std::set<std::string> gpio_chips(const Board& b) {
  return {b.imu.data_ready.gpio.chip, b.motors.left.dir_a.chip, b.motors.left.dir_b.chip, b.motors.right.dir_a.chip,
          b.motors.right.dir_b.chip, b.motors.standby.chip, b.buttons.pause.chip, b.buttons.mode.chip};
}

}  // namespace

std::string fake_kernel_release(const Board& b) { return b.match.kernel_major_max <= 4 ? "4.19.94-ti-r73" : "5.10.168-ti-r73"; }

void write_fake_tree(const Board& b, const std::string& dir, const FakeTreeOptions& o) {
  const fs::path root(dir);
  const std::string release = o.kernel_release.empty() ? fake_kernel_release(b) : o.kernel_release;
  try {
    fs::create_directories(root);
    write_tree_file(root / "proc/device-tree/model", o.model + std::string(1, '\0'));
    write_tree_file(root / "proc/sys/kernel/osrelease", release + "\n");

    // IMU: the i2c-dev node (a stand-in) and the kernel's device directory.
    write_tree_file(root / fs::path(b.imu.i2c_device).relative_path(), "");
    const fs::path i2c_dev = root / fs::path(b.imu.sysfs_device).relative_path();
    fs::create_directories(i2c_dev);
    write_tree_file(i2c_dev / "name", "mpu9250\n");
    if (o.kernel_imu_driver) {
      const fs::path drv = root / "sys/bus/i2c/drivers/inv-mpu6050-i2c";
      fs::create_directories(drv);
      if (!fs::exists(fs::symlink_status(i2c_dev / "driver"))) fs::create_directory_symlink(fs::relative(drv, i2c_dev), i2c_dev / "driver");
    }

    // GPIO chips: numbered in name order, found through /sys/bus/gpio/devices.
    int n = 0;
    for (const auto& chip : gpio_chips(b)) {
      if (chip.empty() || chip.front() == '/' || chip.rfind("gpiochip", 0) == 0) continue;
      const std::string entry = "gpiochip" + std::to_string(n++);
      linked_device(root, "/sys/bus/gpio/devices", chip, entry);
      write_tree_file(root / "dev" / entry, "");
    }

    // Encoders.
    int counter = 0;
    for (const EncoderBoardParams* e : {&b.encoder_left, &b.encoder_right}) {
      if (e->interface == EncoderInterface::eqep) {
        const fs::path d = root / fs::path(e->path).relative_path();
        write_tree_file(d / "enabled", "0\n");
        write_tree_file(d / "position", "0\n");
        write_tree_file(d / "mode", "0\n");
        write_tree_file(d / "period", "1000000000\n");
      } else {
        fs::path d;
        if (!e->path.empty() && e->path.front() == '/') {
          d = root / fs::path(e->path).relative_path();
        } else {
          d = linked_device(root, "/sys/bus/counter/devices", e->path + ".counter", "counter" + std::to_string(counter++));
        }
        write_tree_file(d / "name", e->path + ".counter\n");
        write_tree_file(d / "count0/count", "0\n");
        write_tree_file(d / "count0/ceiling", "0\n");
        write_tree_file(d / "count0/enable", "0\n");
        write_tree_file(d / "count0/function", "quadrature x4\n");
      }
    }

    // PWM chips after boot: nothing exported (the channel directories appear on export).
    std::map<std::string, fs::path> chips;
    int pwm = 0;
    for (const MotorBoardParams* m : {&b.motors.left, &b.motors.right}) {
      if (chips.count(m->pwm_chip)) continue;
      fs::path d;
      if (!m->pwm_chip.empty() && m->pwm_chip.front() == '/') {
        d = root / fs::path(m->pwm_chip).relative_path();
      } else {
        const std::string entry = "pwmchip" + std::to_string(pwm);
        pwm += 2;
        d = linked_device(root, "/sys/class/pwm", m->pwm_chip + ".pwm/pwm", entry);
      }
      write_tree_file(d / "export", "");
      write_tree_file(d / "unexport", "");
      write_tree_file(d / "npwm", "2\n");
      chips[m->pwm_chip] = d;
    }

    // ADC.
    const fs::path iio = root / "sys/bus/iio/devices/iio:device0";
    // On 5.x kernels the ADC's platform device (and so its IIO name) has a suffix.
    write_tree_file(iio / "name", b.adc.iio_name + (release.rfind("4.", 0) == 0 ? "" : ".0.auto") + "\n");
    // Appended, not "literal" + std::to_string(): that trips GCC 12's
    // -Wrestrict false positive (bug 105329) on armhf.
    const auto raw_file = [&iio](int ch) {
      std::string name = "in_voltage";
      name += std::to_string(ch);
      name += "_raw";
      return iio / name;
    };
    for (int ch = 0; ch < 8; ++ch) write_tree_file(raw_file(ch), "0\n");
    write_tree_file(raw_file(b.adc.battery.channel), raw_for(o.battery_v, b.adc.battery, b.adc.raw_max));
    write_tree_file(raw_file(b.adc.dc_jack.channel), raw_for(o.dc_jack_v, b.adc.dc_jack, b.adc.raw_max));

    // LEDs and the DSM port.
    write_tree_file(root / fs::path(b.leds.red).relative_path() / "brightness", "0\n");
    write_tree_file(root / fs::path(b.leds.green).relative_path() / "brightness", "0\n");
    write_tree_file(root / fs::path(b.dsm.uart).relative_path(), "");

    // The pin controller's debugfs pins file, every pad the board names in its mode.
    if (o.pinmux_debugfs && !b.pinmux.pins_file.empty()) {
      std::string pins = "registered pins: 14\n";
      int pin = 0;
      b.pinmux.each_pad([&](const char*, const PadParams& pad) {
        if (pad.offset == 0) return;
        char line[96];
        std::snprintf(line, sizeof line, "pin %d (PIN%d) %d:? %llx %08x pinctrl-single \n", pin, pin, pin,
                      static_cast<unsigned long long>(b.pinmux.base) + static_cast<unsigned>(pad.offset),
                      static_cast<unsigned>(pad.mode | 0x20));
        pins += line;
        ++pin;
      });
      write_tree_file(root / fs::path(b.pinmux.pins_file).relative_path(), pins);
    }
  } catch (const fs::filesystem_error& e) {
    throw std::runtime_error(std::string("cannot write the fake device tree: ") + e.what());
  }
}

std::unique_ptr<FakeGpio> make_fake_gpio(const Board& b) {
  auto g = std::make_unique<FakeGpio>();
  for (const auto& chip : gpio_chips(b)) g->add_chip(chip);
  // The data-ready line pulled to the INT pin's idle level (high for an
  // active-low INT): with the pin unwired it makes no edges.
  const GpioRef& ready = b.imu.data_ready.gpio;
  g->set_pull(ready.chip, ready.line, b.imu.data_ready.edge == Edge::falling);
  // Buttons released: pulled to the inactive level.
  for (const GpioRef* r : {&b.buttons.pause, &b.buttons.mode}) g->set_pull(r->chip, r->line, r->active_low);
  return g;
}

std::unique_ptr<FakeMpu> make_fake_mpu(const Board& b, FakeGpio* gpio) {
  auto mpu = std::make_unique<FakeMpu>(mpu_reg::kWhoAmI9250);
  const Eigen::Vector3d chip = b.imu.rotation.transpose() * Eigen::Vector3d(0.0, 0.0, mpu_reg::kStandardGravity);
  mpu->hold_sample({chip(0), chip(1), chip(2)}, {0.0, 0.0, 0.0}, 25.0);
  if (gpio) mpu->connect_int(*gpio, b.imu.data_ready.gpio);
  return mpu;
}

}  // namespace bb
