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
//   - wheel inertia about the axle robot.wheel_inertia_kgm2 (J_w), about the
//     wheel's two other axes kTinyInertia: the plant neglects it;
//   - each motor's rotor, J_r = motors.<side>.inertia_kgm2 - J_w reflected to
//     the wheel shaft, whose kinetic energy in the plant is
//     1/2 J_r (phi_dot - kappa theta_dot)^2, kappa = 1 - 1/G (robot.gear_ratio),
//     in one of three places (enum Rotor): a body of its own on the chassis,
//     inertia J_r / G^2 about the axle, its hinge tied to the wheel's by a
//     joint equality rotor = G wheel (the exact ratio); the wheel hinge's
//     armature, 1/2 J_r (phi_dot - theta_dot)^2 (the limit G -> infinity); or
//     in the wheel body, turning with the absolute wheel angle (G = 1);
//   - MuJoCo's compiler refuses principal inertias that break the triangle
//     inequality (A + B >= C, true of every rigid body). The wheels' and
//     rotors' above do, and so do the seed robot's body inertias (roll
//     3.755e-4 + yaw 5.234e-4 < pitch 3.76e-3 kg m^2): the MJCF gives each
//     body a placeholder (its largest inertia about every axis) and the
//     inertias above are written into the compiled model, before mj_setConst;
//     the geared rotors' mass is kTinyMass (the body's mass has them);
//   - wheel geometry: a sphere of radius robot.wheel_radius_m, so the contact
//     point is straight below the wheel's centre, as for the plant's thin
//     disc; sliding friction 3 (no torsional or rolling friction, condim 3),
//     the no-slip solver on and a stiff contact (time constant two steps,
//     critically damped, MuJoCo's default impedance; the gear equality the
//     same): the wheels neither slip nor sink measurably (3e-8 m under the
//     robot's weight), and the gear holds to 3e-6 rad at the wheel;
//   - RK4 at kMujocoStep; the motor torque is Plant::motor_torque (the
//     plant's own law, of the hinge speed) set at each of RK4's four stages
//     through the control callback. Held over each step instead (set before
//     mj_step), it is a first-order error that dominates the comparison:
//     5e-4 to 2e-3 of the pitch at 1e-4 s, 20 to 300 times the deviations
//     with the callback. With a geared rotor the torque
//     still acts on the wheel hinge: through an ideal gear that is the same
//     as tau / G on the rotor's;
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
// from rest upright, while |theta| < kFallen in both and the plant's tyres
// roll (the seed's tyres can slide, sim.ground.friction_coefficient; one
// does in the last 6 ms of the turn in place, as the falling body's load on
// the wheels drops; MuJoCo's wheels do not slip). Passes when each
// signal's max |plant - MuJoCo| is within kRelTolerance of the signal's
// max |value| in MuJoCo over that window, or within kAngleFloor (for a
// signal that stays ~0; none does in these sequences). The plant assumes
// both wheels on the ground: the test also checks that MuJoCo's wheels stay
// on it over the window.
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
constexpr double kTinyInertia = 1e-9;  // wheels' and rotors' off the axle, which the plant neglects [kg m^2]
constexpr double kRelTolerance = 0.01;  // max |deviation| / max |value|
constexpr double kAngleFloor = 1e-4;   // [rad]: the bound for a signal that stays ~0
constexpr double kStiff = 2.0 * kMujocoStep;  // time constant of the contacts and the gear equality [s]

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

// Where the MuJoCo model puts each motor's rotor (armature and gears,
// J_r = motors.<side>.inertia_kgm2 - robot.wheel_inertia_kgm2 reflected to
// the wheel shaft; rotor_inertia() in robot_params.hpp).
enum class Rotor {
  kOnWheel,   // in the wheel body: all of motors.<side>.inertia_kgm2 on the
              // absolute wheel angle (the plant at robot.gear_ratio = 1)
  kArmature,  // the wheel hinge's armature: 1/2 J_r (phi_dot - theta_dot)^2,
              // the rotor on the relative angle (the large-ratio limit)
  kGeared,    // a body of its own on the chassis, J_r / G^2 about the axle, its
              // hinge tied to the wheel's by an equality, rotor = G wheel (exact G)
};

// A body of the model: its name (and its hinge's), its place on the axle,
// centre of mass, mass, principal inertias (about x, y, z of its frame,
// written into the compiled model: the MJCF has placeholders) and its hinge's
// armature. The chassis' parent is the world, the others' the chassis.
struct Body {
  std::string name;
  double y = 0.0;          // on the axle, from the axle midpoint (+ left)
  double com_z = 0.0;      // centre of mass above the body's origin, body frame
  double mass = 0.0;
  double inertia[3] = {0.0, 0.0, 0.0};
  double armature = 0.0;   // of the hinge (wheels)
};

constexpr double kTinyMass = 1e-9;  // the geared rotors' [kg]: the body's mass has them

struct Model {
  Body chassis;
  Body wheel[2];  // left, right
  Body rotor[2];  // Rotor::kGeared only
  Rotor rotor_model = Rotor::kOnWheel;
  double gear_ratio = 1.0;
};

Model model(const PlantConfig& cfg, Rotor rotor) {
  const RobotParams& rb = cfg.robot;
  Model m;
  m.rotor_model = rotor;
  m.gear_ratio = rb.gear_ratio;
  m.chassis = {"chassis", 0.0, rb.com_height_m, rb.body_mass_kg,
               {cfg.sim.body_roll_inertia_kgm2, rb.body_pitch_inertia_kgm2, rb.body_yaw_inertia_kgm2}, 0.0};
  const MotorParams* motor[2] = {&cfg.motors.left, &cfg.motors.right};
  const char* side[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    const double y = (i == 0 ? 0.5 : -0.5) * rb.baseline_m;
    const double j_r = rotor_inertia(rb, *motor[i]);
    const double j_w = motor[i]->inertia_kgm2 - j_r;  // = robot.wheel_inertia_kgm2 when it is the smaller
    Body& w = m.wheel[i];
    w = {std::string("wheel_") + side[i], y, 0.0, rb.wheel_mass_kg / 2.0, {kTinyInertia, j_w, kTinyInertia}, 0.0};
    switch (rotor) {
      case Rotor::kOnWheel:
        w.inertia[1] = motor[i]->inertia_kgm2;
        break;
      case Rotor::kArmature:
        w.armature = j_r;
        break;
      case Rotor::kGeared:
        m.rotor[i] = {std::string("rotor_") + side[i], y / 2.0, 0.0, kTinyMass,
                      {kTinyInertia, j_r / (rb.gear_ratio * rb.gear_ratio), kTinyInertia}, 0.0};
        break;
    }
  }
  return m;
}

// The bodies whose inertias are written into the compiled model.
std::vector<const Body*> bodies(const Model& m) {
  std::vector<const Body*> out = {&m.chassis, &m.wheel[0], &m.wheel[1]};
  if (m.rotor_model == Rotor::kGeared) {
    out.push_back(&m.rotor[0]);
    out.push_back(&m.rotor[1]);
  }
  return out;
}

// MJCF text of the model (numbers to full precision).
std::string mjcf(const PlantConfig& cfg, const Model& m) {
  const RobotParams& rb = cfg.robot;
  std::ostringstream x;
  x.precision(17);
  auto inertial = [&](const Body& b) {
    const double c = std::max({b.inertia[0], b.inertia[1], b.inertia[2]});
    x << "<inertial pos='0 0 " << b.com_z << "' mass='" << b.mass << "' diaginertia='" << c << ' ' << c << ' ' << c
      << "'/>\n";
  };
  auto hinge_body = [&](const Body& b, bool geom) {
    x << "      <body name='" << b.name << "' pos='0 " << b.y << " 0'>\n"
      << "        <joint name='" << b.name << "' type='hinge' axis='0 1 0' armature='" << b.armature << "'/>\n        ";
    inertial(b);
    if (geom) x << "        <geom name='" << b.name << "' type='sphere' size='" << rb.wheel_radius_m << "'/>\n";
    x << "      </body>\n";
  };
  x << "<mujoco model='balancebot'>\n"
    << "  <compiler angle='radian' inertiafromgeom='false'/>\n"
    << "  <option timestep='" << kMujocoStep << "' integrator='RK4' gravity='0 0 " << -rb.gravity_mps2
    << "' cone='elliptic' iterations='100' tolerance='1e-12' noslip_iterations='50' noslip_tolerance='1e-12'/>\n"
    << "  <default>\n"
    << "    <geom condim='3' friction='3 0 0' solref='" << kStiff << " 1' solimp='0.9 0.95 0.001'/>\n"
    << "    <equality solref='" << kStiff << " 1' solimp='0.9 0.95 0.001'/>\n"
    << "  </default>\n"
    << "  <worldbody>\n"
    << "    <geom name='floor' type='plane' size='0 0 1'/>\n"
    << "    <body name='chassis' pos='0 0 " << rb.wheel_radius_m << "'>\n"
    << "      <freejoint name='chassis'/>\n      ";
  inertial(m.chassis);
  for (const Body& w : m.wheel) hinge_body(w, true);
  if (m.rotor_model == Rotor::kGeared) {
    for (const Body& r : m.rotor) hinge_body(r, false);
  }
  x << "    </body>\n  </worldbody>\n";
  if (m.rotor_model == Rotor::kGeared) {
    x << "  <equality>\n";
    for (int i = 0; i < 2; ++i) {
      x << "    <joint joint1='" << m.rotor[i].name << "' joint2='" << m.wheel[i].name  // rotor = G wheel
        << "' polycoef='0 " << m.gear_ratio << " 0 0 0'/>\n";
    }
    x << "  </equality>\n";
  }
  x << "</mujoco>\n";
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
  const ModelPtr m = load(mjcf(cfg, spec), error);
  if (!m) {
    ADD_FAILURE() << "MuJoCo: " << error;
    return out;
  }
  for (const Body* b : bodies(spec)) {
    const int id = mj_name2id(m.get(), mjOBJ_BODY, b->name.c_str());
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * id + k] = b->inertia[k];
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
  }
  int rotor_qpos[2] = {-1, -1};
  if (rotor == Rotor::kGeared) {
    for (int side = 0; side < 2; ++side) {
      rotor_qpos[side] = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, spec.rotor[side].name.c_str())];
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
        mj_step(m.get(), d.get());
        for (int c = 0; c < d->ncon; ++c) {
          mjtNum f[6];
          mj_contactForce(m.get(), d.get(), c, f);  // f[0]: normal force
          for (int side = 0; side < 2; ++side) {
            if (d->contact[c].geom1 == geom[side] || d->contact[c].geom2 == geom[side]) normal[side] += f[0];
          }
        }
      }
      MujocoSample at;
      for (int side = 0; side < 2; ++side) at.load_n[side] = normal[side] / steps_per_sample;
      double rot[9];
      mju_quat2Mat(rot, d->qpos + 3);  // row-major: column 0 is the body's x axis in the world
      const double theta = std::atan2(-rot[6], std::hypot(rot[0], rot[3]));
      const double psi = std::atan2(rot[3], rot[0]);
      if (psi - psi_prev > kPi) psi_turns -= 2.0 * kPi;
      if (psi - psi_prev < -kPi) psi_turns += 2.0 * kPi;
      psi_prev = psi;
      at.roll_rad = std::atan2(rot[7], rot[8]);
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
