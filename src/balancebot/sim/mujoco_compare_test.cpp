// The simulated plant (plant.hpp) against MuJoCo, a physics engine written
// elsewhere (Debian's libmujoco 2.2.2): the same robot, built in MuJoCo from
// the same PlantConfig and driven by the same open-loop duty sequences, must
// give the same pitch, wheel angles and yaw until the robot falls
// (docs/mujoco.md: what is compared, the tolerance, the measured deviations).
//
// The MuJoCo model (mjcf() below):
//   - chassis: a body with a free joint, its origin at the axle midpoint,
//     centre of mass L = robot.com_height_m above it along the body's up axis,
//     mass robot.body_mass_kg, principal inertias sim.body_roll_inertia_kgm2
//     (x), robot.body_pitch_inertia_kgm2 (y), robot.body_yaw_inertia_kgm2 (z);
//   - two wheels at y = +-b/2 on the axle (the left one at +y), each of mass
//     robot.wheel_mass_kg / 2 on a hinge about the chassis' y axis: the hinge
//     angle is the wheel's angle relative to the body, so the motor torque,
//     applied to the hinge dof (qfrc_applied), acts between body and wheel;
//   - wheel inertia about the axle: all of motors.<side>.inertia_kgm2, turning
//     with the wheel: the plant at robot.gear_ratio = 1, whose rotor turns
//     with the absolute wheel angle; about the wheel's two other axes
//     kTinyInertia: the plant neglects it;
//   - MuJoCo's compiler refuses principal inertias that break the triangle
//     inequality (A + B >= C, true of every rigid body). The wheels' above do,
//     and so do the seed robot's body inertias (roll 3.755e-4 + yaw 5.234e-4 <
//     pitch 3.76e-3 kg m^2): the MJCF gives each body a placeholder (its
//     largest inertia about every axis) and the inertias above are written
//     into the compiled model, before mj_setConst;
//   - wheel geometry: a sphere of radius robot.wheel_radius_m, so the contact
//     point is straight below the wheel's centre, as for the plant's thin
//     disc; sliding friction 3 (no torsional or rolling friction, condim 3),
//     the no-slip solver on and a stiff contact (time constant two steps,
//     critically damped, MuJoCo's default impedance): the wheels neither
//     slip nor sink measurably (3e-8 m under the robot's weight);
//   - RK4 at kMujocoStep; the motor torque is Plant::motor_torque (the
//     plant's own law, of the hinge speed) set at each of RK4's four stages
//     through the control callback. Held over each step instead (set before
//     mj_step), it is a first-order error that dominates the comparison:
//     7e-4 and 1e-3 of the pitch at 1e-4 s, 30 and 250 times the deviations
//     with the callback;
//   - Coulomb friction, deadband and backlash are off (the seed's defaults),
//     both drivers at 12 V.
//
// Conventions (the plant's, plant.hpp): world x forward at the start, y left,
// z up; the chassis' x axis is its forward axis and its y axis the axle.
//   theta: pitch, + leaning forward = + rotation about the body's y axis
//          (its up axis tilts towards +x);
//   phi_L, phi_R: wheel angles about the axle measured in the heading frame,
//          + rolling forward = + rotation about y; MuJoCo's hinge angle is
//          relative to the body, so phi = hinge + theta;
//   psi: yaw, + counter-clockwise seen from above (+ rotation about z),
//          unwrapped;
//   duty and motor torque: + drives the wheel forward relative to the body
//          (Plant::motor_torque of the hinge speed w = phi_dot - theta_dot).
// The body's attitude is read as z-y-x Euler angles: yaw psi, pitch theta
// and roll, which stays ~0 while both wheels are on the ground.
//
// Compared: theta, phi_L, phi_R, psi every plant step (sim.physics_rate_hz)
// from rest upright, while |theta| < kFallen in both. Passes when each
// signal's max |plant - MuJoCo| is within kRelTolerance of the signal's
// max |value| in the plant over that window, or within kAngleFloor (for a
// signal that stays ~0). The plant assumes both wheels on the ground: the
// test also checks that MuJoCo's wheels never leave it within the window.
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

constexpr double kPi = 3.14159265358979323846;
constexpr double kMujocoStep = 1e-4;   // MuJoCo's time step [s]
constexpr double kFallen = 0.9;        // compared while |theta| is below this [rad]
constexpr double kTinyInertia = 1e-9;  // wheel inertia off the axle [kg m^2]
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

Trace run_plant(const PlantConfig& cfg, const Sequence& seq) {
  const Plant plant(cfg);
  const double h = plant_step(cfg);
  PlantState s;
  Trace out;
  out.add(0.0, 0.0, 0.0, 0.0);
  for (const Segment& seg : seq) {
    const Plant::Drive drive = plant.prepare(drive_input(seg));
    for (long k = std::lround(seg.duration_s / h); k > 0; --k) {
      plant.rk4_step(s, drive, h);
      out.add(s.theta_rad, s.phi_left_rad, s.phi_right_rad, s.psi_rad);
      if (std::abs(s.theta_rad) >= kFallen) return out;
    }
  }
  return out;
}

// Principal inertias of the model's bodies (about x, y, z of each body's
// frame), written into the compiled model (the MJCF has placeholders).
struct BodyInertia {
  const char* body;
  double diag[3];
};

std::vector<BodyInertia> inertias(const PlantConfig& cfg) {
  const RobotParams& rb = cfg.robot;
  return {{"chassis", {cfg.sim.body_roll_inertia_kgm2, rb.body_pitch_inertia_kgm2, rb.body_yaw_inertia_kgm2}},
          {"wheel_left", {kTinyInertia, cfg.motors.left.inertia_kgm2, kTinyInertia}},
          {"wheel_right", {kTinyInertia, cfg.motors.right.inertia_kgm2, kTinyInertia}}};
}

// MJCF text of the robot of `cfg` (numbers to full precision).
std::string mjcf(const PlantConfig& cfg) {
  const RobotParams& rb = cfg.robot;
  const std::vector<BodyInertia> inertia = inertias(cfg);
  std::ostringstream x;
  x.precision(17);
  auto inertial = [&](std::size_t i, double z, double mass) {
    const double* j = inertia[i].diag;
    const double c = std::max({j[0], j[1], j[2]});
    x << "<inertial pos='0 0 " << z << "' mass='" << mass << "' diaginertia='" << c << ' ' << c << ' ' << c << "'/>\n";
  };
  auto wheel = [&](std::size_t i, double y) {
    const char* name = inertia[i].body;
    x << "      <body name='" << name << "' pos='0 " << y << " 0'>\n"
      << "        <joint name='" << name << "' type='hinge' axis='0 1 0'/>\n        ";
    inertial(i, 0.0, rb.wheel_mass_kg / 2.0);
    x << "        <geom name='" << name << "' type='sphere' size='" << rb.wheel_radius_m << "'/>\n"
      << "      </body>\n";
  };
  x << "<mujoco model='balancebot'>\n"
    << "  <compiler angle='radian' inertiafromgeom='false'/>\n"
    << "  <option timestep='" << kMujocoStep << "' integrator='RK4' gravity='0 0 " << -rb.gravity_mps2
    << "' cone='elliptic' iterations='100' tolerance='1e-12' noslip_iterations='50' noslip_tolerance='1e-12'/>\n"
    << "  <default><geom condim='3' friction='3 0 0' solref='" << 2.0 * kMujocoStep
    << " 1' solimp='0.9 0.95 0.001'/></default>\n"
    << "  <worldbody>\n"
    << "    <geom name='floor' type='plane' size='0 0 1'/>\n"
    << "    <body name='chassis' pos='0 0 " << rb.wheel_radius_m << "'>\n"
    << "      <freejoint name='chassis'/>\n      ";
  inertial(0, rb.com_height_m, rb.body_mass_kg);
  wheel(1, rb.baseline_m / 2.0);
  wheel(2, -rb.baseline_m / 2.0);
  x << "    </body>\n  </worldbody>\n</mujoco>\n";
  return x.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

// Compiles MJCF text through MuJoCo's virtual file system; null on error (then in `error`).
ModelPtr load(const std::string& xml, std::string& error) {
  const std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);  // about 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "balancebot.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "no room in the virtual file system";
    return nullptr;
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char err[1000] = "";
  ModelPtr m(mj_loadXML(name, vfs.get(), err, sizeof err));
  if (!m) error = err;
  return m;
}

// What the control callback needs: MuJoCo calls it at every RK4 stage with
// the stage's state, before it sums the applied forces.
struct MotorDrive {
  const Plant* plant = nullptr;
  DriveInput in;
  int dof[2] = {0, 0};  // the wheel hinges' dofs, left and right
};
MotorDrive* g_drive = nullptr;  // the one run in progress (mjcb_control is a global)

void apply_motor_torques(const mjModel*, mjData* d) {
  const MotorDrive& m = *g_drive;
  const double duty[2] = {m.in.duty_left, m.in.duty_right};
  for (int side = 0; side < 2; ++side) {
    const int v = m.dof[side];
    d->qfrc_applied[v] = m.plant->motor_torque(side, duty[side], d->qvel[v], m.in);
  }
}

// Installs the callback for one run and removes it at the end.
class MotorCallback {
 public:
  explicit MotorCallback(MotorDrive& drive) {
    g_drive = &drive;
    mjcb_control = apply_motor_torques;
  }
  ~MotorCallback() {
    mjcb_control = nullptr;
    g_drive = nullptr;
  }
  MotorCallback(const MotorCallback&) = delete;
  MotorCallback& operator=(const MotorCallback&) = delete;
};

struct MujocoRun {
  Trace trace;
  double min_normal_force_n[2] = {0.0, 0.0};  // per wheel: the least of its means over each sample (0: off the ground)
  double max_abs_roll_rad = 0.0;
};

MujocoRun run_mujoco(const PlantConfig& cfg, const Sequence& seq) {
  MujocoRun out;
  std::string error;
  const ModelPtr m = load(mjcf(cfg), error);
  if (!m) {
    ADD_FAILURE() << "MuJoCo: " << error;
    return out;
  }
  for (const BodyInertia& b : inertias(cfg)) {
    const int id = mj_name2id(m.get(), mjOBJ_BODY, b.body);
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * id + k] = b.diag[k];
  }
  const std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  mj_setConst(m.get(), d.get());
  const Plant plant(cfg);  // for its motor law only
  MotorDrive drive;
  drive.plant = &plant;
  int qpos[2] = {0, 0}, geom[2] = {0, 0};
  const char* wheel[2] = {"wheel_left", "wheel_right"};
  for (int side = 0; side < 2; ++side) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, wheel[side]);
    qpos[side] = m->jnt_qposadr[j];
    drive.dof[side] = m->jnt_dofadr[j];
    geom[side] = mj_name2id(m.get(), mjOBJ_GEOM, wheel[side]);
    out.min_normal_force_n[side] = 1e300;
  }
  const MotorCallback callback(drive);

  const double h = plant_step(cfg);
  const auto steps_per_sample = static_cast<int>(std::lround(h / kMujocoStep));
  double psi_prev = 0.0, psi_turns = 0.0;
  out.trace.add(0.0, 0.0, 0.0, 0.0);
  for (const Segment& seg : seq) {
    drive.in = drive_input(seg);
    for (long k = std::lround(seg.duration_s / h); k > 0; --k) {
      double normal[2] = {0.0, 0.0};  // summed over the sample's steps
      for (int i = 0; i < steps_per_sample; ++i) {
        mj_step(m.get(), d.get());
        for (int c = 0; c < d->ncon; ++c) {
          mjtNum f[6];
          mj_contactForce(m.get(), d.get(), c, f);  // f[0]: normal force
          for (int side = 0; side < 2; ++side) {
            if (d->contact[c].geom1 == geom[side] || d->contact[c].geom2 == geom[side]) normal[side] += f[0];
          }
        }
      }
      for (int side = 0; side < 2; ++side) {
        out.min_normal_force_n[side] = std::min(out.min_normal_force_n[side], normal[side] / steps_per_sample);
      }
      double rot[9];
      mju_quat2Mat(rot, d->qpos + 3);  // row-major: column 0 is the body's x axis in the world
      const double theta = std::atan2(-rot[6], std::hypot(rot[0], rot[3]));
      const double psi = std::atan2(rot[3], rot[0]);
      if (psi - psi_prev > kPi) psi_turns -= 2.0 * kPi;
      if (psi - psi_prev < -kPi) psi_turns += 2.0 * kPi;
      psi_prev = psi;
      out.max_abs_roll_rad = std::max(out.max_abs_roll_rad, std::abs(std::atan2(rot[7], rot[8])));
      out.trace.add(theta, d->qpos[qpos[0]] + theta, d->qpos[qpos[1]] + theta, psi + psi_turns);
      if (std::abs(theta) >= kFallen) return out;
    }
  }
  return out;
}

// One signal's deviation over the compared window.
struct Deviation {
  double max_dev = 0.0;  // max |plant - MuJoCo|
  double max_abs = 0.0;  // max |plant|
  [[nodiscard]] double bound() const { return std::max(kRelTolerance * max_abs, kAngleFloor); }
  [[nodiscard]] bool within() const { return max_dev <= bound(); }
  [[nodiscard]] double relative() const { return max_abs > 0.0 ? max_dev / max_abs : 0.0; }
};

Deviation deviation(const std::vector<double>& plant, const std::vector<double>& mujoco, std::size_t n) {
  Deviation d;
  for (std::size_t i = 0; i < n; ++i) {
    d.max_dev = std::max(d.max_dev, std::abs(plant[i] - mujoco[i]));
    d.max_abs = std::max(d.max_abs, std::abs(plant[i]));
  }
  return d;
}

struct Comparison {
  double window_s = 0.0;
  Deviation theta, phi_l, phi_r, psi;
  MujocoRun mujoco;
  [[nodiscard]] bool within() const { return theta.within() && phi_l.within() && phi_r.within() && psi.within(); }
  [[nodiscard]] double worst_relative() const {
    return std::max({theta.relative(), phi_l.relative(), phi_r.relative(), psi.relative()});
  }
};

Comparison compare(const PlantConfig& cfg, const Sequence& seq, const char* name) {
  const Trace p = run_plant(cfg, seq);
  Comparison c;
  c.mujoco = run_mujoco(cfg, seq);
  const Trace& q = c.mujoco.trace;
  const std::size_t n = std::min(p.size(), q.size());
  c.window_s = static_cast<double>(n - 1) * plant_step(cfg);
  c.theta = deviation(p.theta, q.theta, n);
  c.phi_l = deviation(p.phi_l, q.phi_l, n);
  c.phi_r = deviation(p.phi_r, q.phi_r, n);
  c.psi = deviation(p.psi, q.psi, n);
  std::printf("%s: compared over %.3f s (min wheel normal force L %.3f N, R %.3f N; max |roll| %.2e rad)\n", name,
              c.window_s, c.mujoco.min_normal_force_n[0], c.mujoco.min_normal_force_n[1], c.mujoco.max_abs_roll_rad);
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
// backing away: unequal duties throughout; the robot falls after 0.7 s.
const Sequence kForwardAndTurn = {{0.15, 0.15, 0.10}, {0.15, -0.20, -0.25}, {0.15, -0.15, -0.25}, {5.0, -0.25, -0.30}};

// The seed robot (the built-in configuration) at robot.gear_ratio = 1: the
// motor's rotor turns with the wheel, so all of motors.<side>.inertia_kgm2 is
// on the absolute wheel angle, as in the MuJoCo model above.
PlantConfig seed() { return plant_config(load_config("", {"robot.gear_ratio=1"})); }

void expect_agreement(const Comparison& c) {
  EXPECT_GT(c.window_s, 0.4);
  EXPECT_GT(c.mujoco.min_normal_force_n[0], 0.0) << "MuJoCo's left wheel left the ground";
  EXPECT_GT(c.mujoco.min_normal_force_n[1], 0.0) << "MuJoCo's right wheel left the ground";
  EXPECT_TRUE(c.within()) << "worst deviation " << c.worst_relative() << " of the signal's max";
}

TEST(MujocoCompare, TurnInPlaceMatchesWithTheMotorInertiaOnTheWheel) {
  expect_agreement(compare(seed(), kTurnInPlace, "turn in place"));
}

TEST(MujocoCompare, ForwardAndTurnMatchesWithTheMotorInertiaOnTheWheel) {
  expect_agreement(compare(seed(), kForwardAndTurn, "forward and turn"));
}

}  // namespace
}  // namespace bb
