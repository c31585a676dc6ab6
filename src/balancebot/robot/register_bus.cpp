#include "balancebot/robot/register_bus.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>

namespace bb {

namespace fs = std::filesystem;

namespace {

std::string hex_address(int a) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", a);
  return buf;
}

std::string unbind_hint(const std::string& driver, const std::string& sysfs_device) {
  const std::string dev = fs::path(sysfs_device).filename().string();
  return "the kernel driver " + driver + " holds the IMU; release it with: echo " + dev + " | sudo tee /sys/bus/i2c/drivers/" +
         driver + "/unbind (or blacklist its module / remove the device-tree node to make it permanent)";
}

class I2cDevBus : public RegisterBus {
 public:
  I2cDevBus(int fd, std::string path, int address) : fd_(fd), path_(std::move(path)), address_(address) {}
  ~I2cDevBus() override { ::close(fd_); }
  I2cDevBus(const I2cDevBus&) = delete;
  I2cDevBus& operator=(const I2cDevBus&) = delete;

  bool write_reg(std::uint8_t reg, std::uint8_t value) noexcept override {
    std::uint8_t buf[2] = {reg, value};
    i2c_msg msg{static_cast<__u16>(address_), 0, 2, buf};
    i2c_rdwr_ioctl_data data{&msg, 1};
    return transfer(data);
  }

  bool read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept override {
    i2c_msg msgs[2] = {{static_cast<__u16>(address_), 0, 1, &reg},
                       {static_cast<__u16>(address_), I2C_M_RD, static_cast<__u16>(n), out}};
    i2c_rdwr_ioctl_data data{msgs, 2};
    return transfer(data);
  }

  [[nodiscard]] int last_error() const noexcept override { return err_; }
  [[nodiscard]] std::string describe() const override { return path_ + " address " + hex_address(address_); }

 private:
  bool transfer(i2c_rdwr_ioctl_data& data) noexcept {
    if (::ioctl(fd_, I2C_RDWR, &data) < 0) {
      err_ = errno;
      return false;
    }
    return true;
  }
  int fd_;
  std::string path_;
  int address_;
  int err_ = 0;
};

}  // namespace

std::string kernel_driver_of(const std::string& root, const std::string& sysfs_device) {
  std::error_code ec;
  const fs::path link = fs::path(rooted(root, sysfs_device)) / "driver";
  const fs::path target = fs::read_symlink(link, ec);
  if (ec) return {};
  return target.filename().string();
}

std::unique_ptr<RegisterBus> open_i2c_register_bus(const std::string& root, const ImuBoardParams& imu) {
  const std::string device = "IMU (I2C " + hex_address(imu.i2c_address) + ")";
  const std::string driver = kernel_driver_of(root, imu.sysfs_device);
  if (!driver.empty())
    throw DeviceError(device, rooted(root, imu.sysfs_device) + "/driver", EBUSY, unbind_hint(driver, imu.sysfs_device));
  const std::string path = rooted(root, imu.i2c_device);
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw DeviceError(device, path, err,
                      err == ENOENT ? "load the i2c-dev module (modprobe i2c-dev) and check imu.i2c_device"
                                    : err == EACCES ? "run as root or add the user to the i2c group" : "check imu.i2c_device");
  }
  // I2C_SLAVE (unlike I2C_RDWR) refuses an address a kernel driver holds: the check
  // the sysfs link above makes, asked of the kernel itself.
  if (::ioctl(fd, I2C_SLAVE, static_cast<unsigned long>(imu.i2c_address)) < 0) {
    const int err = errno;
    ::close(fd);
    const std::string bound = kernel_driver_of(root, imu.sysfs_device);
    throw DeviceError(device, path, err,
                      err == EBUSY ? unbind_hint(bound.empty() ? "inv-mpu6050-i2c" : bound, imu.sysfs_device)
                                   : "not an i2c-dev device? check imu.i2c_device");
  }
  return std::make_unique<I2cDevBus>(fd, path, imu.i2c_address);
}

}  // namespace bb
