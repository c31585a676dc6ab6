#pragma once
/// @file plant.hpp
/// Rigid-body dynamics of the two-wheeled robot on flat ground, with its two
/// motors (docs/architecture.md, Conventions; model/planar_model.hpp for the planar model it reduces to).
///
/// Bodies: the body (mass m_b, centre of mass at height L above the axle along
/// its own up axis, principal inertias J_xx roll, I_b pitch, J_zz yaw about its
/// centre of mass); two wheels of mass m_w/2 each at +-b/2 on the axle, each
/// with its own inertia J_w about the axle (robot.wheel_inertia_kgm2); and per
/// side the motor's rotor and gears, J_r = motors.<side>.inertia_kgm2 - J_w
/// reflected to the wheel shaft, turning with the motor relative to the body:
/// the rotor's absolute speed is theta_dot + G (phi_i_dot - theta_dot), so its
/// kinetic energy is 1/2 J_r (phi_i_dot - kappa theta_dot)^2, kappa = 1 - 1/G
/// (robot.gear_ratio G; exact, and kappa -> 1 is the large-ratio limit;
/// docs/model.md). Flat ground, rolling without slip, no lateral slip.
/// The wheels may differ in radius (sim.wheel_radius_left_m / _right_m, for
/// odometry calibration): then v = (r_L phi_L_dot + r_R phi_R_dot) / 2,
/// psi_dot = (r_R phi_R_dot - r_L phi_L_dot) / b, and below J / r^2 becomes
/// J_L / r_L^2 + J_R / r_R^2, dJ / r^2 becomes J_R / r_R^2 - J_L / r_L^2, tau / r
/// becomes tau_L / r_L + tau_R / r_R and (tau_R - tau_L) / r becomes
/// tau_R / r_R - tau_L / r_L (the axle tilt of unequal wheels is neglected).
///
/// Frames: the heading frame H (e1 forward, e2 left, e3 up) turns with yaw psi;
/// the body frame is H pitched by theta about e2 (theta + leaning forward).
/// Wheel angles phi_L, phi_R are the wheels' rotation about the axle measured
/// in H (world-frame sense of the planar model: + rolling forward).
///
/// Generalised speeds (Kane's method): forward speed of the axle midpoint
/// v = r (phi_L_dot + phi_R_dot) / 2, yaw rate psi_dot = r (phi_R_dot - phi_L_dot) / b
/// and pitch rate theta_dot. With s = sin(theta), c = cos(theta),
/// J_i = J_w + J_r,i (the bench inertia), J = J_L + J_R, dJ = J_R - J_L,
/// J_rot = J_r,L + J_r,R, dJ_rot = J_r,R - J_r,L, tau = tau_L + tau_R (motor
/// torques on the wheels, reaction on the body):
///
///   M(theta) [v_dot, psi_dd, theta_dd]' = f
///   M11 = m_b + m_w + J / r^2          M12 = dJ b / (2 r^2)      M13 = m_b L c - kappa J_rot / r
///   M22 = (J_xx + m_b L^2) s^2 + J_zz c^2 + m_w b^2 / 4 + J b^2 / (4 r^2)
///   M33 = I_b + m_b L^2 + kappa^2 J_rot M23 = -kappa dJ_rot b / (2 r)
///   f1 = tau / r + m_b L s (theta_d^2 + psi_d^2)
///   f2 = b (tau_R - tau_L) / (2 r) - 2 (J_xx - J_zz + m_b L^2) s c theta_d psi_d - m_b L s v psi_d
///   f3 = m_b g L s - tau + (J_xx - J_zz + m_b L^2) s c psi_d^2
///
/// (the rotor terms have constant coefficients: they add no velocity terms).
/// M is the Hessian of the kinetic energy in (v, psi_dot, theta_dot), so
/// E = 1/2 q' M q + m_b g L cos(theta) is conserved when tau = 0. With equal
/// wheels (psi_dot = 0, dJ = 0) and v = r phi_dot, rows 1 and 3 times (r, 1)
/// are exactly the planar model of model/planar_model.hpp.
///
/// Motors (per side, at the wheel shaft; the seed report's eq. 6-14, corrected): with the
/// wheel's speed relative to the body w = phi_i_dot - theta_dot and the duty
/// d (saturated to [-1, 1], polarity as configured, deadband applied),
///   tau_e = k ((tau_s / V_nom) d V - (tau_s / omega_NL - b) w)      (electrical, driven)
///   tau_i = tau_e - b w - tau_c tanh(w / w_c)
/// where V is the voltage at the driver, k the motor's strength (1 = healthy;
/// a weakened motor or connection has its circuit resistance raised to R / k,
/// so stall torque falls by k and the no-load speed stays; 0 = failed open
/// circuit) and tau_c the
/// optional Coulomb friction (smoothed over w_c = 0.05 rad/s). With a current
/// limit I_lim (sim.drive.current_limit_a) tau_e is held to +-K I_lim. Motors disabled
/// (driver in standby, free spin) give tau_e = 0: only friction remains.
/// tau_s / omega_NL = K^2/R + b, so the driven total damping is the planar
/// model's tau_s / omega_NL.
///
/// Tyre slip (sim.ground.friction_coefficient = mu > 0): each wheel rolls
/// while the floor's forward force on it, F_i, what rolling needs, is at most
/// mu N / 2, N = (m_b + m_w) g - m_b L (theta_dd s + theta_d^2 c) the load on
/// both wheels (shared equally: the load shift in turns is neglected). Beyond,
/// it slides: its spin phi_i and the ground speed of its centre v_i part by the
/// slip sigma_i = v_i - r_i phi_i_dot, F_i = -mu N/2 sign(sigma_i), until the slip
/// returns through 0. Sliding, the accelerations solve the five-speed system
/// (v, psi, theta, phi_L, phi_R) with the floor forces as unknowns (one row per
/// wheel: rolling, v_i_dot = r_i phi_i_dd; sliding, the friction law). Lateral
/// slip is not modelled. The mode is decided at the start of each physics step.
///
/// Gearbox backlash (sim.drive.backlash_rad = B > 0, off by default): each
/// rotor (J_r, angle alpha_i = phi_i + delta_i at the wheel shaft) is a body
/// of its own; the wheel keeps J_w. The motor torque tau_m (of
/// w = alpha_i_dot - theta_dot) acts between body and rotor; the gear
/// torque tau_g between rotor and wheel is zero while |delta| < B/2 and
/// a stiff spring-damper beyond (stiffness J_r (physics rate / 3)^2; never
/// pulling; damping ratio 0.7 for the rotor against the wheel side's lightest
/// mode, the turn while rolling, the wheel alone while sliding; each physics
/// step cut into sub-steps of h omega <= 1 for that mode's rate). Then M and f above have J_w for J and no rotor terms, the
/// wheel rows use tau_g, the pitch row -(1 - kappa) sum tau_m - kappa sum tau_g,
/// and J_r (alpha_dd - kappa theta_dd) = tau_m - tau_g. Rigid contact gives
/// back the model above. Encoders (on the motor shaft) see alpha.

#include "balancebot/model/robot_params.hpp"
#include "balancebot/sim/sim_params.hpp"

#include <array>

namespace bb {

/// The simulated robot: its rigid body and geometry, its motors and the
/// simulated world (config/config.hpp's plant_config() takes them from the
/// `--plant` configuration).
struct PlantConfig {
  RobotParams robot;
  MotorPair motors;
  SimParams sim;
};

/// Full mechanical state of the plant (SI units).
struct PlantState {
  double x_m = 0.0;                  ///< axle midpoint, world x
  double y_m = 0.0;                  ///< axle midpoint, world y
  double psi_rad = 0.0;              ///< heading, + counter-clockwise
  double theta_rad = 0.0;            ///< body pitch, + leaning forward
  double phi_left_rad = 0.0;         ///< left wheel angle about the axle, + rolling forward
  double phi_right_rad = 0.0;        ///< right wheel angle
  double theta_dot_radps = 0.0;
  double phi_left_dot_radps = 0.0;
  double phi_right_dot_radps = 0.0;
  double gear_left_rad = 0.0;         ///< backlash: motor side minus wheel angle (0 without backlash)
  double gear_right_rad = 0.0;
  double gear_left_dot_radps = 0.0;
  double gear_right_dot_radps = 0.0;
  double slip_left_mps = 0.0;         ///< tyre slip: the wheel centre's ground speed minus r phi_dot (0 while rolling)
  double slip_right_mps = 0.0;
  int slide_left = 0;                 ///< 0 rolling; +1 or -1 sliding, with slip of that sign
  int slide_right = 0;
};

/// What reaches the motors during one integration step.
struct DriveInput {
  double duty_left = 0.0;    ///< duty as wired; saturated to [-1, 1] by the plant
  double duty_right = 0.0;
  bool enabled = false;      ///< false: driver in standby, wheels spin freely
  double voltage_left_v = 12.0;   ///< voltage at each driver
  double voltage_right_v = 12.0;
  double strength_left = 1.0;     ///< 1 healthy, (0, 1) weakened, 0 failed
  double strength_right = 1.0;
};

/// Accelerations and motor quantities at one state.
struct PlantRates {
  double v_mps = 0.0;          ///< forward speed of the axle midpoint
  double psi_dot_radps = 0.0;  ///< yaw rate
  double v_dot_mps2 = 0.0;
  double psi_ddot_radps2 = 0.0;
  double theta_ddot_radps2 = 0.0;
  double tau_left_nm = 0.0;     ///< torque of each motor on its wheel (forward +; with backlash the gear torque)
  double tau_right_nm = 0.0;
  double gear_left_ddot_radps2 = 0.0;   ///< backlash: acceleration of the motor side relative to the wheel
  double gear_right_ddot_radps2 = 0.0;
  double current_left_a = 0.0;  ///< motor currents (driven motors; 0 in standby)
  double current_right_a = 0.0;
  double phi_left_ddot_radps2 = 0.0;    ///< wheel spin accelerations
  double phi_right_ddot_radps2 = 0.0;
  double traction_left_n = 0.0;         ///< forward force of the floor on each tyre (what rolling needs, or mu N/2 sliding)
  double traction_right_n = 0.0;
  double normal_n = 0.0;                ///< load of the floor on both wheels
};

class Plant {
 public:
  /// Uses the `robot`, `motors` and `sim` sections of `plant_config`.
  explicit Plant(const PlantConfig& plant_config);

  /// Accelerations and torques at state `s` with input `in`.
  [[nodiscard]] PlantRates rates(const PlantState& s, const DriveInput& in) const;

  /// Time derivative of every member of PlantState.
  [[nodiscard]] PlantState derivative(const PlantState& s, const DriveInput& in) const;

  /// A DriveInput reduced to what the dynamics use, per motor:
  /// torque = tau0 - damp w (- Coulomb friction), w = phi_i_dot - theta_dot.
  struct Drive {
    double tau0[2];    ///< k (tau_s / V_nom) d V  [N m]
    double damp_e[2];  ///< k (tau_s / omega_NL - b): back-EMF part  [N m s/rad]
    double damp[2];    ///< damp_e + b  [N m s/rad]
  };
  [[nodiscard]] Drive prepare(const DriveInput& in) const;
  /// rk4_step with the input prepared once (for many steps with the same input).
  void rk4_step(PlantState& s, const Drive& drive, double h_s) const;

  /// Sines and cosines of theta and psi of a state.
  struct Trig {
    double s_th, c_th, s_psi, c_psi;
  };
  [[nodiscard]] static Trig trig_of(const PlantState& s);
  /// rk4_step given the start state's Trig in `trig`, which is left holding
  /// the end state's (by angle addition from the start: the caller refreshes
  /// it with trig_of now and then to keep rounding from accumulating).
  void rk4_step(PlantState& s, const Drive& drive, double h_s, Trig& trig) const;
  /// rates() with the input prepared and the state's Trig known.
  [[nodiscard]] PlantRates rates(const PlantState& s, const Drive& d, const Trig& t) const;

  /// One classical 4th-order Runge-Kutta step of length h_s, input held.
  /// The stages' sin/cos of theta and psi come from the step's start by the
  /// angle-addition formulas with Taylor series of the (small) increments,
  /// exact to rounding for increments below 0.2 rad (else computed directly).
  void rk4_step(PlantState& s, const DriveInput& in, double h_s) const;

  /// Kinetic plus potential energy (potential zero at axle height) [J].
  [[nodiscard]] double energy(const PlantState& s) const;

  /// Forward torque of one motor on its wheel (side 0 left, 1 right) and its current.
  [[nodiscard]] double motor_torque(int side, double duty, double relative_speed_radps, const DriveInput& in,
                                    double* current_a = nullptr) const;

  /// Applies a horizontal impulse (N s, + forward in the heading frame) at
  /// height `height_m` above the axle on the body: the generalised speeds
  /// jump by M^-1 J^T p (partial velocities of the point of application).
  void apply_impulse(PlantState& s, double impulse_ns, double height_m) const;

  [[nodiscard]] const PlantConfig& config() const { return cfg_; }
  [[nodiscard]] bool has_backlash() const { return backlash_half_ > 0.0; }
  [[nodiscard]] double wheel_radius() const { return r_; }
  [[nodiscard]] double wheel_radius_left() const { return rl_; }
  [[nodiscard]] double wheel_radius_right() const { return rr_; }
  [[nodiscard]] double baseline() const { return b_; }

 private:
  [[nodiscard]] PlantRates rates(const PlantState& s, const DriveInput& in, const Trig& t) const;
  [[nodiscard]] PlantState derivative(const PlantState& s, const DriveInput& in, const Trig& t) const;
  [[nodiscard]] double gear_torque(double delta, double delta_dot, std::size_t side, bool sliding) const;
  /// Electrical torque tau0 - damp_e w of motor i, held to the current limit.
  [[nodiscard]] double electrical(std::size_t i, double tau0, double damp_e, double w) const;
  /// Tyre slip: ends slides whose slip has come back through 0 and starts those
  /// whose rolling needs more than mu N/2 (at the step's start state). True
  /// when `rates` holds the rates of `s` as it leaves (a slide it started, or
  /// both wheels sliding, leaves them unset: false).
  bool update_contact(PlantState& s, const Drive& d, const Trig& t, PlantRates& rates) const;
  /// The accelerations and floor forces while a wheel slides (see above);
  /// f the rigid system's right-hand sides without the wheel torques.
  void slide_rates(int slide_l, int slide_r, double tl, double tr, const double f[3], double sn, double cs, double thd,
                   PlantRates& o) const;
  // Templates over the integrated state (PlantState, or its nine rigid-body
  // members when there is no backlash); defined and used in plant.cpp only.
  template <class S>
  /// `first`, when given, is rates_t at `s` (the first stage's, computed already).
  void rk4_impl(S& s, const Drive& drive, double h_s, Trig& trig, const PlantRates* first = nullptr) const;
  template <class S>
  [[nodiscard]] PlantRates rates_t(const S& s, const Drive& d, const Trig& t) const;
  template <class S>
  [[nodiscard]] S derivative_t(const S& s, const Drive& d, const Trig& t) const;
  template <class S>
  [[nodiscard]] S derivative_of(const S& s, const PlantRates& k, const Trig& t) const;
  [[nodiscard]] PlantState derivative(const PlantState& s, const Drive& d, const Trig& t) const;

  PlantConfig cfg_;
  double mb_, mw_, r_, rl_, rr_, b_, L_, g_, Ixx_, Iyy_, Izz_, Jl_, Jr_;
  std::array<double, 2> gain_{};      // tau_s / V_nom
  std::array<double, 2> damp_e_{};    // tau_s / omega_NL - b (back-EMF part)
  std::array<double, 2> visc_{};      // b
  std::array<double, 2> kt_{};        // K
  std::array<int, 2> pol_{};
  double coulomb_ = 0.0, deadband_ = 0.0;
  double backlash_half_ = 0.0;               // B / 2; 0 = rigid gearbox
  std::array<double, 2> jm_{}, kc_{}, cc_{};  // motor-side inertia, contact stiffness and damping
  std::array<double, 2> cc_slide_{};         // contact damping while the wheel slides
  std::array<double, 2> jrot_{}, jw_{};        // rotor J_r and wheel J_w per side
  std::array<double, 2> tmax_{};               // K I_limit per motor (0 = no limit)
  double kappa_ = 1.0;                         // 1 - 1/G
  std::array<double, 2> rot_{};                // rotor J_r in the rigid system (0 with play)
  double mu_ = 0.0;                            // tyre friction coefficient (0 = no slip)
  double slide_contact_omega_ = 0.0;           // with play: the contact's rate with a sliding wheel [1/s]
  double roll_contact_omega_ = 0.0;            // ... with a rolling one (its lightest mode, the turn)
  double inv_b_, inv_rl_, inv_rr_, mbL_, mbgL_, lean_, m11_, m12_, m13_rotor_, m23_, m33_, m22_lean_, m22_const_;
};

}  // namespace bb
