#pragma once
/// @file mocap_truth.hpp
/// Motion-capture truth for `balancebot run` (docs/run.md, "Motion capture").
///
/// MocapTruthBackend forwards read(), write(), halt() and now_s() to the
/// robot's backend and answers truth() from a motion-capture pose input
/// (live/mocap.hpp: the ROB 550 relay's frame over a serial device or UDP),
/// polled without waiting once per tick, right after the robot's read(). Every
/// pose is stamped with the backend's clock when the loop reads it (at most
/// one tick after it arrived) and is absent while tracking is lost or no frame
/// came for `timeout_s`. The runtime logs it as true_x, true_y and true_psi
/// (the other true_* columns stay empty: motion capture gives no pitch here),
/// so the square's metrics and the report's truth overlay work on the robot.
///
/// Origin: with MocapOrigin::first (the default) the truth is expressed in the
/// frame of the first valid pose — the robot's start is (0, 0, 0), as for its
/// odometry and the square's reference; MocapOrigin::world keeps the motion
/// capture's own frame.
///
/// PilMocapRelay is the other end, for processor in the loop: it sends the
/// simulated robot's pose as relay frames over UDP, so a PIL run exercises
/// the whole chain (frame, datagram, parser, time stamp, origin).

#include "balancebot/hal/backend.hpp"
#include "balancebot/live/mocap.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace bb {

enum class MocapOrigin { first, world };

/// --mocap-origin and summary.json's mocap.origin: first (truth relative to the first valid pose) or world.
inline constexpr EnumNames<MocapOrigin, 2> kMocapOriginNames{{{{"first", MocapOrigin::first}, {"world", MocapOrigin::world}}}};

/// Where the poses come from and how they are read (the run's --mocap-* options).
struct MocapSourceOptions {
  std::string udp;              ///< ADDR:PORT to bind (port 0: the kernel picks); or empty
  std::string serial;           ///< serial device; or empty (exactly one of udp and serial)
  int baud = 57600;             ///< serial speed (the relay's XBee default)
  live::MocapAxes axes = live::MocapAxes::ned;
  MocapOrigin origin = MocapOrigin::first;
  double timeout_s = 0.1;       ///< truth absent after this long without a valid frame
};

/// "ADDR:PORT" split into its parts. @throws std::invalid_argument naming the option.
std::pair<std::string, std::uint16_t> parse_udp_endpoint(const std::string& text, const std::string& option);

struct MocapTruthStats {
  std::uint64_t ticks_with_truth = 0;
  std::uint64_t ticks_without_truth = 0;  ///< after the first valid pose (a dropout or stall)
  std::uint64_t read_errors = 0;          ///< the device failed (the first error is kept)
  std::string first_error;
  std::optional<live::MocapPose> origin;  ///< the pose taken as (0, 0, 0) (MocapOrigin::first)
};

class MocapTruthBackend final : public Backend {
 public:
  /// Opens the source (@throws std::runtime_error naming the device or address).
  MocapTruthBackend(Backend& inner, const MocapSourceOptions& options);

  SensorSample read() override;
  void write(const ActuatorCommand& cmd) override { inner_.write(cmd); }
  void halt() noexcept override { inner_.halt(); }
  [[nodiscard]] double now_s() const override { return inner_.now_s(); }
  [[nodiscard]] double sample_time_s() const override { return inner_.sample_time_s(); }
  [[nodiscard]] std::optional<GroundTruth> truth() const override { return truth_; }

  /// Polls the input and updates truth() (read() calls it after the robot's read).
  void update();

  [[nodiscard]] const MocapTruthStats& stats() const { return stats_; }
  [[nodiscard]] const live::MocapParser::Counters& counters() const { return input_.counters(); }
  [[nodiscard]] std::uint16_t udp_port() const { return input_.port(); }

 private:
  Backend& inner_;
  MocapOrigin origin_;
  live::MocapInput input_;
  std::optional<GroundTruth> truth_;
  MocapTruthStats stats_;
  bool seen_ = false;
};

/// Sends poses as relay frames (NED, as the ROB 550 base station does) to
/// 127.0.0.1:`port` over UDP. @throws std::runtime_error if no socket.
class PilMocapRelay {
 public:
  explicit PilMocapRelay(std::uint16_t port);
  PilMocapRelay(const PilMocapRelay&) = delete;
  PilMocapRelay& operator=(const PilMocapRelay&) = delete;
  ~PilMocapRelay();
  /// One frame of `g` (x, y, psi, theta) stamped `t_s`; a failed send is counted, not thrown.
  void send(const GroundTruth& g, double t_s) noexcept;
  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  [[nodiscard]] std::uint64_t failed() const { return failed_; }

 private:
  int fd_ = -1;
  std::uint16_t port_;
  std::uint64_t sent_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace bb
