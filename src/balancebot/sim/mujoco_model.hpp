// The seed robot built in MuJoCo (Debian's libmujoco 2.2.2), a physics engine
// written elsewhere, from the same PlantConfig as the simulated plant
// (plant.hpp): shared by the comparison (mujoco_compare_test.cpp) and the
// engine's bare loop (mujoco_bench.cpp). Only those two programs include it
// and link libmujoco (CMakeLists.txt); no library does.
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
//   - RK4 at the caller's step; the motor torque is Plant::motor_torque (the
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
#pragma once

#include "balancebot/sim/plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace bb::mujoco_model {

constexpr double kTinyInertia = 1e-9;  // wheels' and rotors' off the axle, which the plant neglects [kg m^2]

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

inline Model model(const PlantConfig& cfg, Rotor rotor) {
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
inline std::vector<const Body*> bodies(const Model& m) {
  std::vector<const Body*> out = {&m.chassis, &m.wheel[0], &m.wheel[1]};
  if (m.rotor_model == Rotor::kGeared) {
    out.push_back(&m.rotor[0]);
    out.push_back(&m.rotor[1]);
  }
  return out;
}

// MJCF text of the model at MuJoCo time step step_s (numbers to full precision).
inline std::string mjcf(const PlantConfig& cfg, const Model& m, double step_s) {
  const double stiff = 2.0 * step_s;  // time constant of the contacts and the gear equality [s]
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
    << "  <option timestep='" << step_s << "' integrator='RK4' gravity='0 0 " << -rb.gravity_mps2
    << "' cone='elliptic' iterations='100' tolerance='1e-12' noslip_iterations='50' noslip_tolerance='1e-12'/>\n"
    << "  <default>\n"
    << "    <geom condim='3' friction='3 0 0' solref='" << stiff << " 1' solimp='0.9 0.95 0.001'/>\n"
    << "    <equality solref='" << stiff << " 1' solimp='0.9 0.95 0.001'/>\n"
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
inline ModelPtr load(const std::string& xml, std::string& error) {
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
inline MotorDrive* g_drive = nullptr;  // the one run in progress (mjcb_control is a global)

inline void apply_motor_torques(const mjModel*, mjData* d) {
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

using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// A compiled model of `spec` at time step step_s with the bodies' inertias
// written in (the MJCF's are placeholders) and its constants set, and its
// data; null model on error (then in `error`).
struct Loaded {
  ModelPtr model;
  DataPtr data;
};
inline Loaded load_model(const PlantConfig& cfg, const Model& spec, double step_s, std::string& error) {
  Loaded out;
  out.model = load(mjcf(cfg, spec, step_s), error);
  if (!out.model) return out;
  mjModel* m = out.model.get();
  for (const Body* b : bodies(spec)) {
    const int id = mj_name2id(m, mjOBJ_BODY, b->name.c_str());
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * id + k] = b->inertia[k];
  }
  out.data.reset(mj_makeData(m));
  mj_setConst(m, out.data.get());
  return out;
}

// The wheel hinges' places in qpos and qvel (dofs) and the wheels' geoms, left and right.
struct WheelIndices {
  int qpos[2] = {0, 0};
  int dof[2] = {0, 0};
  int geom[2] = {0, 0};
};
inline WheelIndices wheel_indices(const mjModel* m) {
  WheelIndices w;
  const char* wheel[2] = {"wheel_left", "wheel_right"};
  for (int side = 0; side < 2; ++side) {
    const int j = mj_name2id(m, mjOBJ_JOINT, wheel[side]);
    w.qpos[side] = m->jnt_qposadr[j];
    w.dof[side] = m->jnt_dofadr[j];
    w.geom[side] = mj_name2id(m, mjOBJ_GEOM, wheel[side]);
  }
  return w;
}

// The chassis' attitude as z-y-x Euler angles (yaw psi in (-pi, pi], pitch
// theta, roll) from its free joint's quaternion.
struct Attitude {
  double theta_rad = 0.0;
  double psi_rad = 0.0;
  double roll_rad = 0.0;
};
inline Attitude attitude(const mjData* d) {
  double rot[9];
  mju_quat2Mat(rot, d->qpos + 3);  // row-major: column 0 is the body's x axis in the world
  return {std::atan2(-rot[6], std::hypot(rot[0], rot[3])), std::atan2(rot[3], rot[0]), std::atan2(rot[7], rot[8])};
}

}  // namespace bb::mujoco_model
