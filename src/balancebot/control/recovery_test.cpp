// Large-angle recovery (control/recovery.hpp): the law, the fall prediction
// against an independent computation, and the closed loop on the planar plant.
#include "balancebot/control/recovery.hpp"

#include "balancebot/control/control_step.hpp"
#include "balancebot/control/planar_plant_testing.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

RecoveryConstants seed_constants() {
  const ControllerConfig cfg;
  return make_recovery_constants(cfg.control.recovery, planar_coefficients(cfg.robot, cfg.motors), cfg.control.limits.duty_max);
}

TEST(RecoveryLaw, FullRightingDutyFarFromUprightThenBrakesOntoTheApproachCurve) {
  const RecoveryConstants c = seed_constants();
  // At rest far from upright: full duty towards the lean (u > 0 rights a forward lean).
  EXPECT_DOUBLE_EQ(recovery_duty(c, 0.7, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(recovery_duty(c, -0.7, 0.0), -1.0);
  // On the approach curve theta_dot* = -sqrt(2 a |theta|): no duty.
  const double on_curve = -std::sqrt(2.0 * c.decel * 0.3);
  EXPECT_NEAR(recovery_duty(c, 0.3, on_curve), 0.0, 1e-12);
  EXPECT_NEAR(recovery_duty(c, -0.3, -on_curve), 0.0, 1e-12);
  // Swinging towards upright faster than the curve: braking (duty away from the lean).
  EXPECT_LT(recovery_duty(c, 0.3, on_curve - 0.5), 0.0);
  EXPECT_DOUBLE_EQ(recovery_duty(c, 0.3, on_curve - 0.5), c.gain * -0.5);
  EXPECT_DOUBLE_EQ(recovery_duty(c, 0.3, on_curve - 5.0), -1.0);
  EXPECT_EQ(recovery_duty(c, std::nan(""), 0.0), 0.0);
}

TEST(FallPrediction, FromRestAgreesWithTheIndependentBound) {
  // tools/recovery_bound.py (its own planar model, RK4 at 1 ms) finds 0.678 rad
  // for the seed robot with its rotors turning with the motors (0.876 rad with
  // them on the wheels): the largest tilt from which full duty held brings the
  // body through upright, and no duty sequence it searched does better.
  const RecoveryConstants c = seed_constants();
  EXPECT_FALSE(recovery_fall_predicted(c, 0.65, 0.0, 0.0, 12.0));
  EXPECT_FALSE(recovery_fall_predicted(c, -0.65, 0.0, 0.0, 12.0));
  EXPECT_TRUE(recovery_fall_predicted(c, 0.70, 0.0, 0.0, 12.0));
  EXPECT_TRUE(recovery_fall_predicted(c, -0.70, 0.0, 0.0, 12.0));
  // A weaker battery gives less torque (at 10 V the bound is 0.582 rad): 0.65 rad is then out of reach.
  EXPECT_TRUE(recovery_fall_predicted(c, 0.65, 0.0, 0.0, 10.0));
}

TEST(FallPrediction, ABodySwingingBackIsRecoverableAndOneFallingFastIsNot) {
  const RecoveryConstants c = seed_constants();
  // Past the from-rest bound but already swinging towards upright: caught.
  EXPECT_FALSE(recovery_fall_predicted(c, 1.0, -4.0, -4.0, 12.0));
  // Inside the from-rest bound but falling fast: not.
  EXPECT_TRUE(recovery_fall_predicted(c, 0.5, 6.0, 6.0, 12.0));
  // Wheels already spinning forward at no-load speed leave no torque to right the body.
  EXPECT_TRUE(recovery_fall_predicted(c, 0.7, 0.0, 42.0, 12.0));
  // Off, or non-finite input: no prediction.
  RecoveryConstants off = c;
  off.predict = false;
  EXPECT_FALSE(recovery_fall_predicted(off, 1.2, 0.0, 0.0, 12.0));
  EXPECT_FALSE(recovery_fall_predicted(c, std::nan(""), 0.0, 0.0, 12.0));
}

TEST(FallPrediction, AFallIsTheRolloutReachingTheFallAngleWithinTheHorizon) {
  // Falling at 3 rad/s from 1.2 rad the planar model passes 1.35 rad after
  // about 0.045 s and is at 1.51 rad at 0.08 s (tools/recovery_bound.py's
  // model, RK4 at 1 ms): a fall for a 0.08 s horizon; with the fall angle at
  // 1.55 rad, not yet when it ends.
  RecoveryConstants c = seed_constants();
  c.horizon_steps = 4;  // 4 x 20 ms
  EXPECT_TRUE(recovery_fall_predicted(c, 1.2, 3.0, 3.0, 12.0));
  RecoveryConstants later = c;
  later.fall_rad = 1.55;
  EXPECT_FALSE(recovery_fall_predicted(later, 1.2, 3.0, 3.0, 12.0));
}

TEST(RecoveryConfig, ReleaseAngleMustBeBelowTheEngageAngle) {
  ControllerConfig cfg;
  cfg.control.recovery.release_angle_rad = cfg.control.recovery.engage_angle_rad;
  EXPECT_THROW((void)make_control_constants(cfg), std::invalid_argument);
}

/// The control step on the planar plant, released armed at `tilt` at rest.
struct TiltLoop {
  ControllerConfig cfg;
  ControlConstants c;
  ControlState s;
  test_support::PlanarPlant plant;
  ControlReference ref;
  bool engaged = false;
  bool fell = false;
  int disarm_tick = -1;
  SafetyReason reason = SafetyReason::startup;

  TiltLoop(ControllerKind kind, bool recovery, double tilt)
      : cfg(make_cfg(kind, recovery)), c(make_control_constants(cfg)), s(make_control_state(c)), plant(cfg) {
    plant.x[kTheta] = tilt;
    force_armed(c, s);
  }
  static ControllerConfig make_cfg(ControllerKind kind, bool recovery) {
    ControllerConfig k;
    k.control.controller = kind;
    k.control.recovery.enabled = recovery;
    k.control.limits.tip_angle_rad = 1.45;  // only the fall decides
    return k;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      const ControlOutputs o = control_step(c, s, plant.sample(), ref);
      engaged = engaged || o.recovering;
      if (disarm_tick < 0 && !o.command.motors_enabled) {
        disarm_tick = i;
        reason = o.reason;
      }
      const double u = o.command.motors_enabled ? 0.5 * (o.command.duty_left + o.command.duty_right) : 0.0;
      plant.step(u, c.dt_s);
      if (std::abs(plant.x[kTheta]) > 1.45) {
        plant.x[kTheta] = std::copysign(1.45, plant.x[kTheta]);
        plant.x[kThetaDot] = 0.0;
        fell = true;
      }
    }
  }
};

TEST(RecoveryClosedLoop, BothControllersRecoverFromALargeTiltThatTheLqrAloneCannot) {
  // Without the recovery law the LQR's wheel terms take duty away from righting
  // the body as the wheels speed up: from 0.6 rad at rest it falls.
  TiltLoop bare(ControllerKind::lqr, false, 0.6);
  bare.run(300);
  EXPECT_TRUE(bare.fell);
  for (ControllerKind kind : {ControllerKind::lqr, ControllerKind::pid}) {
    TiltLoop loop(kind, true, 0.6);
    loop.run(1500);
    const char* name = kind == ControllerKind::lqr ? "lqr" : "pid";
    EXPECT_TRUE(loop.engaged) << name;
    EXPECT_FALSE(loop.fell) << name;
    EXPECT_EQ(loop.disarm_tick, -1) << name << ": " << to_string(loop.reason);
    EXPECT_FALSE(loop.s.recovering) << name << ": the linear controller has the channel back";
    EXPECT_LT(std::abs(loop.plant.x[kTheta]), 0.02) << name;
    // The cascade's lightly damped position mode (docs/control.md) leaves the
    // wheels swinging slowly (measured 2.1 rad/s at 15 s); the LQR stops them.
    EXPECT_LT(std::abs(loop.plant.x[kPhiDot]), kind == ControllerKind::pid ? 3.0 : 0.5) << name << ": the wheels have (nearly) stopped";
  }
}

TEST(RecoveryClosedLoop, ACertainFallDisarmsAtOnceNotAtTheTipAngle) {
  // 1.0 rad at rest is beyond the from-rest bound (0.678 rad): the first tick
  // disarms (tip_over), long before the body passes the tip angle.
  TiltLoop loop(ControllerKind::lqr, true, 1.0);
  loop.run(5);
  EXPECT_EQ(loop.disarm_tick, 0);
  EXPECT_EQ(loop.reason, SafetyReason::tip_over);
  // Inside the bound it keeps trying.
  TiltLoop inside(ControllerKind::lqr, true, 0.6);
  inside.run(5);
  EXPECT_EQ(inside.disarm_tick, -1);
}

}  // namespace
}  // namespace bb
