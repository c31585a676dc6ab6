#include "balancebot/runtime/replay.hpp"

#include "balancebot/io/telemetry_csv.hpp"

#include <cmath>
#include <stdexcept>

namespace bb {

namespace {

double need(double v, const char* column, std::size_t row) {
  if (std::isnan(v))
    throw std::invalid_argument("telemetry row " + std::to_string(row + 1) + ": column " + column +
                                " is missing or empty; a replay needs the sensor columns");
  return v;
}

}  // namespace

std::vector<SensorSample> samples_from_telemetry(const std::vector<TelemetryRow>& rows) {
  std::vector<SensorSample> out;
  out.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TelemetryRow& r = rows[i];
    SensorSample s;
    s.t_s = need(r.t, "t", i);
    s.enc_left = static_cast<std::int64_t>(need(r.enc_left, "enc_left", i));
    s.enc_right = static_cast<std::int64_t>(need(r.enc_right, "enc_right", i));
    // A row of an IMU that delivered NaN keeps its NaN; imu_valid says whether a sample came at all.
    s.imu_valid = std::isnan(r.imu_valid) ? true : r.imu_valid != 0.0;
    s.gyro_radps = {r.gyro_x, r.gyro_y, r.gyro_z};
    s.accel_mps2 = {r.accel_x, r.accel_y, r.accel_z};
    s.battery_v = r.battery_v;
    // enc_valid (bit 0 left, bit 1 right); logs without the column read both valid.
    if (!std::isnan(r.enc_valid)) {
      if (!(r.enc_valid == 0.0 || r.enc_valid == 1.0 || r.enc_valid == 2.0 || r.enc_valid == 3.0))
        throw std::invalid_argument("telemetry row " + std::to_string(i + 1) +
                                    ": column enc_valid must be 0, 1, 2 or 3 (bit 0 left, bit 1 right)");
      const int bits = static_cast<int>(r.enc_valid);
      s.enc_valid = {(bits & 1) != 0, (bits & 2) != 0};
    }
    s.rc_valid = !std::isnan(r.rc_valid) && r.rc_valid != 0.0;
    s.rc[kRcThrottle] = std::isnan(r.rc_throttle) ? 0.0 : r.rc_throttle;
    s.rc[kRcTurn] = std::isnan(r.rc_turn) ? 0.0 : r.rc_turn;
    s.rc[kRcArm] = std::isnan(r.rc_arm) ? 0.0 : r.rc_arm;
    if (std::isnan(r.imu_valid)) {
      need(r.gyro_x, "gyro_x", i);
      need(r.accel_z, "accel_z", i);
      need(r.battery_v, "battery_v", i);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<SensorSample> load_sensor_samples(const std::string& path) {
  const TelemetryLog log = read_telemetry_csv(path);
  if (log.stopped_early) throw std::runtime_error(path + ": " + log.problem);
  return samples_from_telemetry(log.rows);
}

}  // namespace bb
