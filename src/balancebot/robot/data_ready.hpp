#pragma once
/// @file data_ready.hpp
/// What paces the robot's read(): the IMU's data-ready edge on a GPIO line
/// (libgpiod events), or, without the INT line, an absolute-deadline timer
/// (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) on t0 + k period, so a
/// late tick does not shift the ones after it).
///
/// An edge event exists only for a transition while the line is requested:
/// the line is requested before the IMU enables RAW_RDY (open_robot_devices),
/// and the IMU's INT is latched until its status is read, so an edge missed
/// once (INT held) means no edges until the chip is read; the backend reads it
/// after a timeout too (robot_backend.hpp).

#include "balancebot/robot/gpio.hpp"

#include <cstdint>
#include <ctime>
#include <memory>

namespace bb {

class DataReady {
 public:
  enum class Result { ready, timeout, error };
  virtual ~DataReady() = default;
  /// Blocks until the next sample is due.
  virtual Result wait() noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
};

/// Waits for an edge, at most `timeout_s` (timeout: no edge, whatever the chip holds).
class GpioDataReady : public DataReady {
 public:
  GpioDataReady(std::unique_ptr<GpioEdge> edge, double timeout_s) : edge_(std::move(edge)), timeout_s_(timeout_s) {}
  Result wait() noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return edge_->last_error(); }

 private:
  std::unique_ptr<GpioEdge> edge_;
  double timeout_s_;
};

/// Sleeps to the next multiple of the period after the first wait().
class TimerDataReady : public DataReady {
 public:
  explicit TimerDataReady(double period_s);
  Result wait() noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_; }
  /// Deadlines that had already passed when wait() was called.
  [[nodiscard]] std::int64_t overruns() const { return overruns_; }

 private:
  std::int64_t period_ns_;
  timespec next_{};
  bool started_ = false;
  int err_ = 0;
  std::int64_t overruns_ = 0;
};

}  // namespace bb
