// The simulated plant (plant.hpp) against MuJoCo, a physics engine written
// elsewhere (Debian's libmujoco 2.2.2): the same robot, built in MuJoCo from
// the same PlantConfig and driven by the same open-loop duty sequences, must
// give the same pitch, wheel angles and yaw until the robot falls
// (docs/mujoco.md: what is compared, the tolerance, the measured deviations).
//
// The MuJoCo model and its conventions: mujoco_model.hpp.
//
// Compared: theta, phi_L, phi_R, psi every plant step (sim.physics_rate_hz)
// from rest upright, while |theta| < kFallen in both and the plant's tyres
// roll (the seed's tyres can slide, sim.ground.friction_coefficient; one
// does in the last 6 ms of the turn in place, as the falling body's load on
// the wheels drops; MuJoCo's wheels do not slip). Passes when each
// signal's max |plant - MuJoCo| is within kRelTolerance of the signal's
// max |value| in MuJoCo over that window, or within kAngleFloor (for a
// signal that stays ~0; none does in these sequences). The plant assumes
// both wheels on the ground: the test also checks that MuJoCo's wheels stay
// on it over the window.
#include "balancebot/sim/mujoco_model.hpp"
#include "balancebot/sim/plant.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace bb {
namespace {

using namespace mujoco_model;  // NOLINT: the model's names throughout

constexpr double kPi = 3.14159265358979323846;
constexpr double kMujocoStep = 1e-4;   // MuJoCo's time step [s]
constexpr double kFallen = 0.9;        // compared while |theta| is below this [rad]
constexpr double kRelTolerance = 0.01;  // max |deviation| / max |value|
constexpr double kAngleFloor = 1e-4;   // [rad]: the bound for a signal that stays ~0

// A stretch of constant duties.
struct Segment {
  double duration_s;
  double duty_left;
  double duty_right;
};
using Sequence = std::vector<Segment>;

DriveInput drive_input(const Segment& s) {
  DriveInput in;
  in.enabled = true;  // 12 V at both drivers, healthy motors
  in.duty_left = s.duty_left;
  in.duty_right = s.duty_right;
  return in;
}

// The compared signals of one run, one sample per plant step.
struct Trace {
  std::vector<double> theta, phi_l, phi_r, psi;
  void add(double th, double pl, double pr, double ps) {
    theta.push_back(th);
    phi_l.push_back(pl);
    phi_r.push_back(pr);
    psi.push_back(ps);
  }
  [[nodiscard]] std::size_t size() const { return theta.size(); }
};

double plant_step(const PlantConfig& cfg) { return 1.0 / cfg.sim.physics_rate_hz; }

// The plant's run: the signals, and per sample the larger motor current
// (sim.drive.current_limit_a may hold it: the limit is in Plant::motor_torque,
// which MuJoCo's motors use too). It ends when the robot falls or when a tyre
// starts to slide (sim.ground.friction_coefficient: as the body falls its load
// on the wheels drops): MuJoCo's wheels do not slip, so the comparison stands
// only while the plant's roll.
struct PlantRun {
  Trace trace;
  std::vector<double> current_a;
  double slide_s = -1.0;  // when a tyre started to slide (-1: none did)
};

PlantRun run_plant(const PlantConfig& cfg, const Sequence& seq) {
  const Plant plant(cfg);
  const double h = plant_step(cfg);
  PlantState s;
  PlantRun out;
  auto sample = [&](const DriveInput& in) {
    out.trace.add(s.theta_rad, s.phi_left_rad, s.phi_right_rad, s.psi_rad);
    const PlantRates r = plant.rates(s, in);
    out.current_a.push_back(std::max(std::abs(r.current_left_a), std::abs(r.current_right_a)));
  };
  sample(drive_input(seq.front()));
  for (const Segment& seg : seq) {
    const DriveInput in = drive_input(seg);
    const Plant::Drive drive = plant.prepare(in);
    for (long k = std::lround(seg.duration_s / h); k > 0; --k) {
      plant.rk4_step(s, drive, h);
      if (s.slide_left != 0 || s.slide_right != 0) {
        out.slide_s = static_cast<double>(out.trace.size()) * h;
        return out;
      }
      sample(in);
      if (std::abs(s.theta_rad) >= kFallen) return out;
    }
  }
  return out;
}


// What else MuJoCo shows at a sample: the checks of the model's assumptions.
struct MujocoSample {
  double load_n[2] = {0.0, 0.0};  // each wheel's normal force, mean over the steps to the sample (0: off the ground)
  double roll_rad = 0.0;
  double gear_error_rad = 0.0;    // geared rotor: max |rotor / G - wheel| (hinge angles), the equality's violation
};

struct MujocoRun {
  Trace trace;
  std::vector<MujocoSample> samples;  // beside trace
};

MujocoRun run_mujoco(const PlantConfig& cfg, Rotor rotor, const Sequence& seq) {
  MujocoRun out;
  const Model spec = model(cfg, rotor);
  std::string error;
  const Loaded loaded = load_model(cfg, spec, kMujocoStep, error);
  if (!loaded.model) {
    ADD_FAILURE() << "MuJoCo: " << error;
    return out;
  }
  mjModel* const m = loaded.model.get();
  mjData* const d = loaded.data.get();
  const Plant plant(cfg);  // for its motor law only
  MotorDrive drive;
  drive.plant = &plant;
  const WheelIndices wheels = wheel_indices(m);
  const int* const qpos = wheels.qpos;
  const int* const geom = wheels.geom;
  drive.dof[0] = wheels.dof[0];
  drive.dof[1] = wheels.dof[1];
  int rotor_qpos[2] = {-1, -1};
  if (rotor == Rotor::kGeared) {
    for (int side = 0; side < 2; ++side) {
      rotor_qpos[side] = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, spec.rotor[side].name.c_str())];
    }
  }
  const MotorCallback callback(drive);

  const double h = plant_step(cfg);
  const auto steps_per_sample = static_cast<int>(std::lround(h / kMujocoStep));
  double psi_prev = 0.0, psi_turns = 0.0;
  out.trace.add(0.0, 0.0, 0.0, 0.0);
  out.samples.push_back({});
  for (const Segment& seg : seq) {
    drive.in = drive_input(seg);
    for (long k = std::lround(seg.duration_s / h); k > 0; --k) {
      double normal[2] = {0.0, 0.0};  // summed over the sample's steps
      for (int i = 0; i < steps_per_sample; ++i) {
        mj_step(m, d);
        for (int c = 0; c < d->ncon; ++c) {
          mjtNum f[6];
          mj_contactForce(m, d, c, f);  // f[0]: normal force
          for (int side = 0; side < 2; ++side) {
            if (d->contact[c].geom1 == geom[side] || d->contact[c].geom2 == geom[side]) normal[side] += f[0];
          }
        }
      }
      MujocoSample at;
      for (int side = 0; side < 2; ++side) at.load_n[side] = normal[side] / steps_per_sample;
      const Attitude att = attitude(d);
      const double theta = att.theta_rad;
      const double psi = att.psi_rad;
      if (psi - psi_prev > kPi) psi_turns -= 2.0 * kPi;
      if (psi - psi_prev < -kPi) psi_turns += 2.0 * kPi;
      psi_prev = psi;
      at.roll_rad = att.roll_rad;
      for (int side = 0; side < 2 && rotor == Rotor::kGeared; ++side) {
        const double e = std::abs(d->qpos[rotor_qpos[side]] / spec.gear_ratio - d->qpos[qpos[side]]);
        at.gear_error_rad = std::max(at.gear_error_rad, e);
      }
      out.samples.push_back(at);
      out.trace.add(theta, d->qpos[qpos[0]] + theta, d->qpos[qpos[1]] + theta, psi + psi_turns);
      if (std::abs(theta) >= kFallen) return out;
    }
  }
  return out;
}

// One signal's deviation over the compared window.
struct Deviation {
  double max_dev = 0.0;  // max |plant - MuJoCo|
  double max_abs = 0.0;  // max |MuJoCo|
  [[nodiscard]] double bound() const { return std::max(kRelTolerance * max_abs, kAngleFloor); }
  [[nodiscard]] bool within() const { return max_dev <= bound(); }
  [[nodiscard]] double relative() const { return max_abs > 0.0 ? max_dev / max_abs : 0.0; }
};

Deviation deviation(const std::vector<double>& plant, const std::vector<double>& mujoco, std::size_t n) {
  Deviation d;
  for (std::size_t i = 0; i < n; ++i) {
    d.max_dev = std::max(d.max_dev, std::abs(plant[i] - mujoco[i]));
    d.max_abs = std::max(d.max_abs, std::abs(mujoco[i]));
  }
  return d;
}

struct Comparison {
  double window_s = 0.0;
  Deviation theta, phi_l, phi_r, psi;
  // MuJoCo's checks over the window:
  double min_load_n[2] = {0.0, 0.0};  // each wheel's least mean load over a sample (from the first step on)
  double max_abs_roll_rad = 0.0;
  double max_gear_error_rad = 0.0;
  double plant_slide_s = -1.0;       // when a plant tyre started to slide, ending its run (-1: none did)
  double plant_max_current_a = 0.0;  // the larger motor current, max over the window
  [[nodiscard]] bool within() const { return theta.within() && phi_l.within() && phi_r.within() && psi.within(); }
  [[nodiscard]] double worst_relative() const {
    return std::max({theta.relative(), phi_l.relative(), phi_r.relative(), psi.relative()});
  }
};

const char* rotor_name(Rotor r) {
  switch (r) {
    case Rotor::kOnWheel:
      return "rotor on the wheel";
    case Rotor::kArmature:
      return "rotor as armature";
    case Rotor::kGeared:
      return "geared rotor";
  }
  return "";
}

// Runs `seq` on the plant of `cfg` and on its MuJoCo model with `rotor`, and prints the deviations.
Comparison compare(const PlantConfig& cfg, Rotor rotor, const Sequence& seq, const char* name) {
  const PlantRun plant = run_plant(cfg, seq);
  const Trace& p = plant.trace;
  const MujocoRun mujoco = run_mujoco(cfg, rotor, seq);
  const Trace& q = mujoco.trace;
  Comparison c;
  const std::size_t n = std::min(p.size(), q.size());
  if (n == 0) return c;
  c.window_s = static_cast<double>(n - 1) * plant_step(cfg);
  c.theta = deviation(p.theta, q.theta, n);
  c.phi_l = deviation(p.phi_l, q.phi_l, n);
  c.phi_r = deviation(p.phi_r, q.phi_r, n);
  c.psi = deviation(p.psi, q.psi, n);
  c.min_load_n[0] = c.min_load_n[1] = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    c.plant_max_current_a = std::max(c.plant_max_current_a, plant.current_a[i]);
    const MujocoSample& at = mujoco.samples[i];
    for (int side = 0; side < 2 && i > 0; ++side) c.min_load_n[side] = std::min(c.min_load_n[side], at.load_n[side]);
    c.max_abs_roll_rad = std::max(c.max_abs_roll_rad, std::abs(at.roll_rad));
    c.max_gear_error_rad = std::max(c.max_gear_error_rad, at.gear_error_rad);
  }
  c.plant_slide_s = plant.slide_s;
  std::printf("%s, plant at G = %g, MuJoCo %s: compared over %.3f s (MuJoCo: least wheel load L %.3f N, R %.3f N, "
              "max |roll| %.2e rad; plant: motor current up to %.2f A)\n",
              name, cfg.robot.gear_ratio, rotor_name(rotor), c.window_s, c.min_load_n[0], c.min_load_n[1],
              c.max_abs_roll_rad, c.plant_max_current_a);
  if (c.plant_slide_s >= 0.0) std::printf("  window ended by a plant tyre sliding at %.3f s\n", c.plant_slide_s);
  if (rotor == Rotor::kGeared) {
    std::printf("  gear equality violated by at most %.2e rad at the wheel\n", c.max_gear_error_rad);
  }
  const std::pair<const char*, const Deviation*> rows[] = {
      {"theta", &c.theta}, {"phi_L", &c.phi_l}, {"phi_R", &c.phi_r}, {"psi", &c.psi}};
  for (const auto& [signal, d] : rows) {
    std::printf("  %-5s max |dev| %.3e rad of max |value| %.4f rad: %.2e (bound %.3e rad) %s\n", signal, d->max_dev,
                d->max_abs, d->relative(), d->bound(), d->within() ? "within" : "EXCEEDED");
  }
  std::fflush(stdout);
  return c;
}

// Left wheel back, right wheel forward: a counter-clockwise turn in place.
// The seed's motors differ (left 0.56 N m stall, right 0.54 N m), so the
// wheels' torques do not cancel and the body pitches over in about 1 s.
const Sequence kTurnInPlace = {{5.0, -0.1, 0.1}};
// Forward bearing right, then braking (which catches the backward lean) and
// backing away: unequal duties throughout; the robot falls after about 1 s.
const Sequence kForwardAndTurn = {{0.15, 0.15, 0.10}, {0.15, -0.20, -0.25}, {0.15, -0.15, -0.25}, {5.0, -0.25, -0.30}};

// The seed robot (the built-in configuration), robot.gear_ratio set to `gear_ratio` if given.
PlantConfig seed(const std::string& gear_ratio = "") {
  if (gear_ratio.empty()) return plant_config(load_config(""));
  return plant_config(load_config("", {"robot.gear_ratio=" + gear_ratio}));
}

void expect_agreement(const Comparison& c) {
  EXPECT_GT(c.window_s, 0.4);
  EXPECT_GT(c.min_load_n[0], 0.0) << "MuJoCo's left wheel left the ground";
  EXPECT_GT(c.min_load_n[1], 0.0) << "MuJoCo's right wheel left the ground";
  EXPECT_TRUE(c.within()) << "worst deviation " << c.worst_relative() << " of the signal's largest value";
}

// MuJoCo's gear (a soft equality) holds to well under the compared deviations.
constexpr double kGearTolerance = 1e-5;  // [rad] at the wheel

// The seed's gearbox (G = 20.4) exactly: the rotor a body of its own.
TEST(MujocoCompare, TurnInPlaceMatchesTheGearedRotor) {
  const Comparison c = compare(seed(), Rotor::kGeared, kTurnInPlace, "turn in place");
  expect_agreement(c);
  EXPECT_LT(c.max_gear_error_rad, kGearTolerance);
}

TEST(MujocoCompare, ForwardAndTurnMatchesTheGearedRotor) {
  const Comparison c = compare(seed(), Rotor::kGeared, kForwardAndTurn, "forward and turn");
  expect_agreement(c);
  EXPECT_LT(c.max_gear_error_rad, kGearTolerance);
}

// The large-ratio limit: MuJoCo's armature on the wheel hinge.
TEST(MujocoCompare, TurnInPlaceMatchesTheArmatureAtALargeRatio) {
  expect_agreement(compare(seed("1e6"), Rotor::kArmature, kTurnInPlace, "turn in place"));
}

TEST(MujocoCompare, ForwardAndTurnMatchesTheArmatureAtALargeRatio) {
  expect_agreement(compare(seed("1e6"), Rotor::kArmature, kForwardAndTurn, "forward and turn"));
}

// G = 1: the rotor turns with the wheel, all the motor's inertia on the
// absolute wheel angle (the plant before the rotor was split off).
TEST(MujocoCompare, TurnInPlaceMatchesTheRotorOnTheWheelAtRatioOne) {
  expect_agreement(compare(seed("1"), Rotor::kOnWheel, kTurnInPlace, "turn in place"));
}

TEST(MujocoCompare, ForwardAndTurnMatchesTheRotorOnTheWheelAtRatioOne) {
  expect_agreement(compare(seed("1"), Rotor::kOnWheel, kForwardAndTurn, "forward and turn"));
}

// The comparison tells the two places of the rotor apart: the plant with its
// rotor on the absolute wheel angle (G = 1) against MuJoCo's armature (the
// rotor on the relative angle) fails it.
TEST(MujocoCompare, TheRotorOnTheAbsoluteWheelAngleFailsAgainstTheArmature) {
  const std::pair<const Sequence*, const char*> runs[] = {{&kTurnInPlace, "turn in place"},
                                                          {&kForwardAndTurn, "forward and turn"}};
  for (const auto& [seq, name] : runs) {
    const Comparison c = compare(seed("1"), Rotor::kArmature, *seq, name);
    EXPECT_GT(c.window_s, 0.1) << name;
    EXPECT_FALSE(c.within()) << name;
    EXPECT_GT(c.worst_relative(), kRelTolerance) << name;
  }
}

}  // namespace
}  // namespace bb
