#include "balancebot/config/plausibility.hpp"

#include "balancebot/core/text.hpp"

#include <cmath>

namespace bb {

namespace {

/// Another unit the value may have been typed in: value x factor in the key's unit.
struct OtherUnit {
  double factor;
  const char* name;
};

struct Plausible {
  const char* key;
  double (*get)(const Config&);
  double lo, hi;
  const char* unit;
  std::vector<OtherUnit> others;
};

const std::vector<Plausible>& table() {
  static const std::vector<Plausible> t = {
      {"robot.body_mass_kg", [](const Config& c) { return c.robot.body_mass_kg; }, 0.1, 20.0, "kg", {{1e-3, "g"}}},
      {"robot.wheel_mass_kg", [](const Config& c) { return c.robot.wheel_mass_kg; }, 1e-3, 5.0, "kg", {{1e-3, "g"}}},
      {"robot.wheel_radius_m", [](const Config& c) { return c.robot.wheel_radius_m; }, 0.01, 0.3, "m", {{1e-3, "mm"}, {1e-2, "cm"}}},
      {"robot.com_height_m", [](const Config& c) { return c.robot.com_height_m; }, 0.01, 1.5, "m", {{1e-3, "mm"}, {1e-2, "cm"}}},
      {"robot.baseline_m", [](const Config& c) { return c.robot.baseline_m; }, 0.03, 1.5, "m", {{1e-3, "mm"}, {1e-2, "cm"}}},
      {"robot.body_pitch_inertia_kgm2", [](const Config& c) { return c.robot.body_pitch_inertia_kgm2; }, 1e-6, 1.0, "kg m^2",
       {{1e-7, "g cm^2"}, {1e-4, "kg cm^2"}, {1e-6, "g mm^2"}}},
      {"robot.body_yaw_inertia_kgm2", [](const Config& c) { return c.robot.body_yaw_inertia_kgm2; }, 1e-6, 1.0, "kg m^2",
       {{1e-7, "g cm^2"}, {1e-4, "kg cm^2"}, {1e-6, "g mm^2"}}},
      {"robot.gravity_mps2", [](const Config& c) { return c.robot.gravity_mps2; }, 9.7, 9.9, "m/s^2", {{0.3048, "ft/s^2"}}},
      {"control.dt_s", [](const Config& c) { return c.control.dt_s; }, 1e-4, 0.1, "s", {{1e-3, "ms"}}},
  };
  return t;
}

ConfigWarningHandler& handler() {
  static ConfigWarningHandler h;
  return h;
}

}  // namespace

std::vector<Implausible> implausible_values(const Config& c) {
  std::vector<Implausible> out;
  for (const Plausible& p : table()) {
    const double x = p.get(c);
    if (x == 0.0 || (x >= p.lo && x <= p.hi)) continue;  // 0 is an explicit "none" where the range allows it
    std::string w = std::string(p.key) + " = " + num_text(x) + " " + p.unit + " is far outside a balancing robot of this class (" +
                    num_text(p.lo) + " to " + num_text(p.hi) + " " + p.unit + ")";
    const double middle = std::sqrt(p.lo * p.hi);
    const OtherUnit* best = nullptr;
    for (const OtherUnit& u : p.others) {
      const double y = x * u.factor;
      if (y >= p.lo && y <= p.hi && (!best || std::abs(std::log(y / middle)) < std::abs(std::log(x * best->factor / middle))))
        best = &u;
    }
    if (best) w += "; in " + std::string(best->name) + " it would be " + num_text(x * best->factor) + " " + p.unit;
    out.push_back({p.key, w});
  }
  return out;
}

void set_config_warning_handler(ConfigWarningHandler h) { handler() = std::move(h); }

void send_config_warnings(const Config& c, const std::string& source, const std::vector<std::string>& overrides) {
  if (!handler()) return;
  const auto where = [&](const std::string& key) {
    for (const auto& o : overrides)
      if (o.rfind(key + "=", 0) == 0) return "--set " + o;
    return source;
  };
  for (const Implausible& w : implausible_values(c)) handler()(where(w.key), w.text);
}

}  // namespace bb
