#include "balancebot/robot/orient.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <Eigen/Geometry>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace bb {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kDeg;
}

/// "+x", "-z": a unit chip axis.
std::string axis_name(const Eigen::Vector3d& v) {
  int k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return std::string(v(k) < 0 ? "-" : "+") + "xyz"[k];
}

/// The +-unit axis nearest `v` among the axes not in `exclude` (a bit mask).
Eigen::Vector3d snap(const Eigen::Vector3d& v, unsigned exclude, int* index) {
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (!(exclude & (1u << k)) && (best < 0 || std::abs(v(k)) > std::abs(v(best)))) best = k;
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  out(best) = v(best) < 0 ? -1.0 : 1.0;
  *index = best;
  return out;
}

std::string orient_number(double x) {
  const double r = std::round(x);
  return r == 0.0 ? "0" : format_text("%.0f", r);
}

}  // namespace

std::string rotation_yaml(const Eigen::Matrix3d& r) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    s += i ? ", [" : "[";
    for (int j = 0; j < 3; ++j) s += (j ? ", " : "") + orient_number(r(i, j));
    s += "]";
  }
  return s + "]";
}

OrientDerivation derive_imu_rotation(const OrientPose& upright, const OrientPose& forward, const OrientPose& right,
                                     const OrientLimits& lim) {
  OrientDerivation d;
  auto fail = [&d](const std::string& why) {
    d.ok = false;
    d.message = why;
    return d;
  };
  const double g = mpu_reg::kStandardGravity;
  const double up_norm = upright.accel_mps2.norm();
  if (std::abs(up_norm - g) > lim.gravity_tolerance * g)
    return fail(format_text("upright pose: the accelerometer read %.2f m/s^2, not about %.2f: hold the robot still (not moving) and repeat",
                    up_norm, g));
  if (forward.accel_mps2.norm() < 0.5 * g || right.accel_mps2.norm() < 0.5 * g)
    return fail("a tilted pose read almost no gravity (the robot was falling or the IMU stopped): repeat");

  const Eigen::Vector3d z = upright.accel_mps2.normalized();
  d.forward_tilt_deg = angle_deg(z, forward.accel_mps2);
  d.right_tilt_deg = angle_deg(z, right.accel_mps2);
  const std::pair<const char*, double> tilts[] = {{"forward", d.forward_tilt_deg}, {"right-wheel", d.right_tilt_deg}};
  for (const auto& [what, deg] : tilts) {
    if (deg < lim.min_tilt_deg)
      return fail(format_text("the %s tilt was %.1f deg, too small to tell the axes apart (at least %.0f): tilt the robot by 20-30 degrees "
                      "and repeat",
                      what, deg, lim.min_tilt_deg));
    if (deg > lim.max_tilt_deg)
      return fail(format_text("the %s tilt was %.1f deg (at most %.0f): tilt the robot by 20-30 degrees and repeat", what, deg, lim.max_tilt_deg));
  }

  // Upright gravity is body z. A forward lean of theta reads g (-sin theta, 0,
  // cos theta) in the body frame, a lean onto the right wheel g (0, sin phi,
  // cos phi): the part across z points to body -x and body +y.
  const Eigen::Vector3d f = forward.accel_mps2.normalized(), r = right.accel_mps2.normalized();
  const Eigen::Vector3d x = -(f - f.dot(z) * z).normalized();
  const Eigen::Vector3d y = (r - r.dot(z) * z).normalized();
  d.axes_deg = angle_deg(x, y);
  if (std::abs(d.axes_deg - 90.0) > lim.max_skew_deg)
    return fail(format_text("the forward and the right-wheel tilts were %.0f deg apart, not about 90 (at most %.0f off): tilt straight forward "
                    "(about the wheel axle) and straight onto the right wheel, and repeat",
                    d.axes_deg, lim.max_skew_deg));

  int kz = 0, kx = 0;
  const Eigen::Vector3d zs = snap(z, 0u, &kz);
  const Eigen::Vector3d xs = snap(x, 1u << kz, &kx);
  const Eigen::Vector3d ys = zs.cross(xs);
  if (y.dot(ys) < 0.0)
    return fail("the tilts disagree: the forward tilt puts the robot's left on chip " + axis_name(ys) + ", the right-wheel tilt on chip " +
                axis_name(-ys) + ". One tilt went the other way (forward = top toward the robot's front; right = onto its right " +
                "wheel, seen from behind): repeat");
  d.off_axis_deg = std::max({angle_deg(z, zs), angle_deg(x, xs), angle_deg(y, ys)});
  if (d.off_axis_deg > lim.max_off_axis_deg)
    return fail(format_text("a measured axis is %.0f deg from the nearest chip axis (at most %.0f): the robot was not upright or not tilted "
                    "straight, or the board is mounted at an angle (write imu.rotation by hand then): repeat",
                    d.off_axis_deg, lim.max_off_axis_deg));
  d.rotation.row(0) = xs.transpose();
  d.rotation.row(1) = ys.transpose();
  d.rotation.row(2) = zs.transpose();

  // The gyro, in the body frame this rotation gives, must have turned the same
  // way: +pitch (about y) into the forward tilt, +roll (about x) onto the right wheel.
  const double turn_pitch = (d.rotation * forward.gyro_turn_rad)(1) * kDeg;
  const double turn_roll = (d.rotation * right.gyro_turn_rad)(0) * kDeg;
  const std::tuple<const char*, const char*, double, double> turns[] = {
      {"forward", "pitch (about body y)", turn_pitch, d.forward_tilt_deg}, {"right-wheel", "roll (about body x)", turn_roll, d.right_tilt_deg}};
  for (const auto& [what, axis, turned, tilt] : turns) {
    if (turned <= -lim.min_gyro_fraction * tilt)
      return fail(format_text("the gyro turned %.0f deg in %s during the %s tilt, the accelerometer says %+.0f: they disagree (the robot "
                      "went the other way first, or the gyro's axes differ from the accelerometer's): repeat, moving only into the pose",
                      turned, axis, what, tilt));
    if (turned < lim.min_gyro_fraction * tilt)
      return fail(format_text("the gyro saw %.0f deg of the %.0f deg %s tilt in %s: tilt the robot after its prompt (not before), hold it, "
                      "then press Enter; repeat",
                      turned, tilt, what, axis));
  }
  d.ok = true;
  d.message = "imu.rotation: " + rotation_yaml(d.rotation) +
              format_text(" (forward tilt %.1f deg, right-wheel tilt %.1f deg, axes %.0f deg apart, %.1f deg from the chip axes at most; "
                  "gyro turned %.0f and %.0f deg)",
                  d.forward_tilt_deg, d.right_tilt_deg, d.axes_deg, d.off_axis_deg, turn_pitch, turn_roll);
  return d;
}

namespace {

/// Enter on a file descriptor, polled without blocking (no stdio buffering, so
/// lines piped in ahead are taken one per pose).
class EnterReader {
 public:
  explicit EnterReader(int fd) : fd_(fd) {}
  enum class Got { nothing, enter, end };
  Got poll_enter() const {
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      const int n = ::poll(&p, 1, 0);
      if (n <= 0 || !(p.revents & (POLLIN | POLLHUP))) return Got::nothing;
      char c = 0;
      const ssize_t got = ::read(fd_, &c, 1);
      if (got == 0) return Got::end;
      if (got < 0) return errno == EAGAIN || errno == EINTR ? Got::nothing : Got::end;
      if (c == '\n') return Got::enter;
    }
  }

 private:
  int fd_;
};

const char* const kPrompts[3] = {
    "Pose 1 of 3: stand the robot upright at its balance point and hold it still, then press Enter.",
    "Pose 2 of 3: tilt the robot forward (top toward its front, nose down) by 20-30 degrees, hold it still, then press Enter.",
    "Pose 3 of 3: bring it upright, then tilt it onto its right wheel by 20-30 degrees, hold it still, then press Enter."};

}  // namespace

OrientDerivation run_orient(Imu& imu, DataReady& ready, int input_fd, std::ostream& prompts, const OrientScript& script,
                            const OrientOptions& o) {
  using clock = std::chrono::steady_clock;
  const EnterReader input(input_fd);
  OrientPose poses[3];
  for (int pose = 0; pose < 3; ++pose) {
    prompts << kPrompts[pose] << std::endl;
    const auto t0 = clock::now();
    auto t_prev = t0, t_enter = t0;
    bool confirmed = false;
    Eigen::Vector3d turn = Eigen::Vector3d::Zero(), sum = Eigen::Vector3d::Zero();
    int n = 0;
    double still_s = 0.0;
    for (;;) {
      if (script) script(pose, std::chrono::duration<double>(clock::now() - t0).count());
      const DataReady::Result res = ready.wait();
      if (res == DataReady::Result::error)
        throw std::runtime_error("IMU data ready: " + errno_text(ready.last_error()));
      if (res == DataReady::Result::timeout) continue;
      ImuSample s;
      if (!imu.read(s)) throw std::runtime_error(imu.describe() + ": reading a sample failed: " + errno_text(imu.last_error()));
      if (!s.fresh) continue;
      const auto now = clock::now();
      const double dt = std::min(std::chrono::duration<double>(now - t_prev).count(), 0.5);
      t_prev = now;
      const Eigen::Vector3d a(s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
      const Eigen::Vector3d w(s.gyro_radps[0], s.gyro_radps[1], s.gyro_radps[2]);
      turn += w * dt;
      if (!confirmed) {
        const EnterReader::Got got = input.poll_enter();
        if (got == EnterReader::Got::end)
          throw std::runtime_error("hw-check --orient: the input ended before pose " + std::to_string(pose + 1) +
                                   " was confirmed with Enter");
        if (got == EnterReader::Got::enter) {
          confirmed = true;
          t_enter = now;
        }
        continue;
      }
      if (w.norm() < o.still_gyro_radps) {
        sum += a;
        ++n;
        still_s += dt;
        if (still_s >= o.hold_s && n >= 5) break;
      } else {
        sum.setZero();
        n = 0;
        still_s = 0.0;
      }
      if (std::chrono::duration<double>(now - t_enter).count() > o.settle_timeout_s)
        throw std::runtime_error(format_text("hw-check --orient: pose %d: the robot was not still (gyro under %.2f rad/s) for %.1f s within "
                                     "%.0f s of Enter: hold it still and run again",
                                     pose + 1, o.still_gyro_radps, o.hold_s, o.settle_timeout_s));
    }
    poses[pose].accel_mps2 = sum / static_cast<double>(n);
    poses[pose].gyro_turn_rad = turn;
    prompts << format_text("  gravity in the chip frame [%.2f, %.2f, %.2f] m/s^2", poses[pose].accel_mps2(0), poses[pose].accel_mps2(1),
                   poses[pose].accel_mps2(2))
            << std::endl;
  }
  return derive_imu_rotation(poses[0], poses[1], poses[2], o.limits);
}

OrientScript scripted_orient_user(FakeMpu& mpu, const Eigen::Matrix3d& true_rotation, double forward_deg, double right_deg,
                                  double move_s) {
  const double th = forward_deg / kDeg, ph = right_deg / kDeg;
  // The lean about body y and about body x at time t of a pose's move.
  auto angles = [th, ph, move_s](int pose, double t) {
    const double u = std::clamp(t / move_s, 0.0, 1.0), u2 = std::clamp(t / move_s - 1.0, 0.0, 1.0);
    if (pose == 1) return Eigen::Vector2d(th * u, 0.0);
    if (pose == 2) return Eigen::Vector2d(th * (1.0 - u), ph * u2);  // back upright, then onto the right wheel
    return Eigen::Vector2d(0.0, 0.0);
  };
  struct Last {
    int pose = -1;
    double t = 0.0;
    Eigen::Vector2d angles = Eigen::Vector2d::Zero();
  };
  return [&mpu, rt = Eigen::Matrix3d(true_rotation.transpose()), angles, last = Last{}](int pose, double t) mutable {
    const Eigen::Vector2d now = angles(pose, t);
    // The body rate is the turn since the previous call over the time it took,
    // so the integrated gyro is the turn however the reads are spaced.
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    if (last.pose == pose && t > last.t) {
      w.x() = (now(1) - last.angles(1)) / (t - last.t);
      w.y() = (now(0) - last.angles(0)) / (t - last.t);
    }
    last = {pose, t, now};
    const Eigen::Matrix3d att = (Eigen::AngleAxisd(now(0), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(now(1), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
    const Eigen::Vector3d a = rt * (att.transpose() * Eigen::Vector3d(0.0, 0.0, mpu_reg::kStandardGravity));
    const Eigen::Vector3d gy = rt * w;
    mpu.hold_sample({a(0), a(1), a(2)}, {gy(0), gy(1), gy(2)}, 25.0);
  };
}

std::string board_yaml_with_rotation(const std::string& yaml, const Eigen::Matrix3d& r, const std::string& source) {
  std::vector<std::string> lines;
  {
    std::istringstream in(yaml);
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
  }
  auto indent_of = [](const std::string& l) { return l.find_first_not_of(' '); };
  auto is_key = [&](const std::string& l, const std::string& key) {
    const std::size_t i = indent_of(l);
    return i != std::string::npos && l.compare(i, key.size() + 1, key + ":") == 0;
  };
  std::size_t imu = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (indent_of(lines[i]) == 0 && is_key(lines[i], "imu")) imu = i;
  if (imu == lines.size()) throw std::runtime_error(source + ": no imu: section to write imu.rotation into");
  const std::string comment = "  # Measured on the robot by balancebot hw-check --orient (body = R chip; docs/robot.md, \"IMU orientation\").";
  const std::string line = "  rotation: " + rotation_yaml(r);
  std::size_t at = imu + 1;
  for (std::size_t i = imu + 1; i < lines.size(); ++i) {
    const std::size_t ind = indent_of(lines[i]);
    if (ind == std::string::npos || lines[i][ind] == '#') continue;
    if (ind == 0) break;  // the next section
    if (ind == 2 && is_key(lines[i], "rotation")) {
      // The value's continuation lines, and the comment block just above it.
      std::size_t end = i + 1;
      while (end < lines.size() && indent_of(lines[end]) != std::string::npos && indent_of(lines[end]) > 2) ++end;
      std::size_t begin = i;
      while (begin > imu + 1 && indent_of(lines[begin - 1]) == 2 && lines[begin - 1][2] == '#') --begin;
      lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(begin), lines.begin() + static_cast<std::ptrdiff_t>(end));
      at = begin;
      break;
    }
  }
  lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(at), {comment, line});
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  const Board b = load_board_text(out, source);
  if (!b.imu.rotation.isApprox(r)) throw std::runtime_error(source + ": imu.rotation did not take the new value (is it set twice?)");
  return out;
}

void write_file_replacing(const std::string& path, const std::string& text, bool overwrite) {
  struct stat st {};
  if (!overwrite && ::lstat(path.c_str(), &st) == 0)
    throw std::runtime_error(path + ": exists; give --force to replace it");
  std::string tmpl = path + ".XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error(path + ": cannot create a temporary file beside it: " + errno_text(errno));
  std::size_t done = 0;
  int err = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fchmod(fd, 0644) != 0) err = errno;
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmpl.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmpl.c_str());
    throw std::runtime_error(path + ": cannot write: " + errno_text(err));
  }
}

}  // namespace bb
