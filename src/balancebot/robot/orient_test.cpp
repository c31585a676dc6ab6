/// hw-check --orient: the rotation from three poses for the ROB 550 mounting,
/// its 180-degree twin and an upside-down board; small, skewed and
/// inconsistent poses refused with the reason; the whole step driven through a
/// pipe against the fake MPU; the board file written whole or not at all.
#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/robot/orient.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace bb {
namespace {

constexpr double kG = mpu_reg::kStandardGravity;
constexpr double kRad = 3.14159265358979323846 / 180.0;

Eigen::Matrix3d mat(double a, double b, double c, double d, double e, double f, double g, double h, double i) {
  Eigen::Matrix3d m;
  m << a, b, c, d, e, f, g, h, i;
  return m;
}

const Eigen::Matrix3d kRob550 = mat(0, -1, 0, 1, 0, 0, 0, 0, 1);
const Eigen::Matrix3d kRob550Twin = mat(0, 1, 0, -1, 0, 0, 0, 0, 1);
const Eigen::Matrix3d kUpsideDown = mat(0, 1, 0, 1, 0, 0, 0, 0, -1);  // chip z down

struct Poses {
  OrientPose up, fwd, right;
};

/// The three poses a robot with IMU rotation `r` (body = r chip) gives: a
/// forward lean of `fwd_deg` about body y, a lean of `right_deg` about body x
/// (onto the right wheel), each gyro turn the tilt itself.
Poses poses_for(const Eigen::Matrix3d& r, double fwd_deg = 25.0, double right_deg = 25.0) {
  const Eigen::Matrix3d rt = r.transpose();
  const Eigen::Vector3d up(0, 0, kG);
  auto att = [](double deg, const Eigen::Vector3d& axis) { return Eigen::AngleAxisd(deg * kRad, axis).toRotationMatrix(); };
  Poses p;
  p.up.accel_mps2 = rt * up;
  p.fwd.accel_mps2 = rt * (att(fwd_deg, Eigen::Vector3d::UnitY()).transpose() * up);
  p.fwd.gyro_turn_rad = rt * Eigen::Vector3d(0, fwd_deg * kRad, 0);
  p.right.accel_mps2 = rt * (att(right_deg, Eigen::Vector3d::UnitX()).transpose() * up);
  p.right.gyro_turn_rad = rt * Eigen::Vector3d(right_deg * kRad, 0, 0);
  return p;
}

OrientDerivation derive(const Poses& p) { return derive_imu_rotation(p.up, p.fwd, p.right); }

TEST(Orient, DerivesTheRob550Mounting) {
  const OrientDerivation d = derive(poses_for(kRob550));
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_TRUE(d.rotation.isApprox(kRob550)) << d.rotation;
  EXPECT_NEAR(d.forward_tilt_deg, 25.0, 1e-6);
  EXPECT_NEAR(d.axes_deg, 90.0, 1e-6);
  EXPECT_NE(d.message.find("imu.rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]"), std::string::npos) << d.message;
}

TEST(Orient, DerivesTheTwinAndAnUpsideDownBoard) {
  for (const Eigen::Matrix3d& r : {kRob550Twin, kUpsideDown, Eigen::Matrix3d(Eigen::Matrix3d::Identity())}) {
    const OrientDerivation d = derive(poses_for(r, 22.0, 28.0));
    ASSERT_TRUE(d.ok) << d.message;
    EXPECT_TRUE(d.rotation.isApprox(r)) << "got\n" << d.rotation << "\nwant\n" << r;
    EXPECT_NEAR(d.rotation.determinant(), 1.0, 1e-12);
  }
}

TEST(Orient, SnapsAnImperfectPoseToTheChipAxes) {
  // Held 6 degrees off upright, tilts of 18 and 33 degrees, noisy gravity.
  const Eigen::Matrix3d off = Eigen::AngleAxisd(6.0 * kRad, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Poses p = poses_for(kRob550 * off, 18.0, 33.0);
  p.up.accel_mps2 += Eigen::Vector3d(0.05, -0.04, 0.08);
  p.right.accel_mps2 *= 1.03;
  const OrientDerivation d = derive(p);
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_TRUE(d.rotation.isApprox(kRob550)) << d.rotation;
  EXPECT_GT(d.off_axis_deg, 3.0);
}

TEST(Orient, RefusesATooSmallTilt) {
  const OrientDerivation d = derive(poses_for(kRob550, 4.0, 25.0));
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("the forward tilt was 4.0 deg, too small"), std::string::npos) << d.message;
  const OrientDerivation big = derive(poses_for(kRob550, 25.0, 75.0));
  EXPECT_FALSE(big.ok);
  EXPECT_NE(big.message.find("right-wheel tilt was 75.0 deg"), std::string::npos) << big.message;
}

TEST(Orient, RefusesTiltsThatDisagree) {
  // Tilted onto the left wheel instead of the right: body y comes out reversed.
  const OrientDerivation d = derive(poses_for(kRob550, 25.0, -25.0));
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("the tilts disagree"), std::string::npos) << d.message;
}

TEST(Orient, RefusesSkewedTilts) {
  // The "right" tilt done forward again: the two axes are nowhere near 90 degrees apart.
  Poses p = poses_for(kRob550);
  p.right = p.fwd;
  const OrientDerivation d = derive(p);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("deg apart, not about 90"), std::string::npos) << d.message;
}

TEST(Orient, RefusesAGyroThatTurnedTheOtherWay) {
  Poses p = poses_for(kRob550);
  p.fwd.gyro_turn_rad = -p.fwd.gyro_turn_rad;
  OrientDerivation d = derive(p);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("they disagree"), std::string::npos) << d.message;
  p = poses_for(kRob550);
  p.right.gyro_turn_rad *= 0.2;  // tilted before the prompt
  d = derive(p);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("the gyro saw 5 deg of the 25 deg right-wheel tilt"), std::string::npos) << d.message;
}

TEST(Orient, RefusesAnUprightPoseThatWasNotStill) {
  Poses p = poses_for(kRob550);
  p.up.accel_mps2 *= 1.4;
  const OrientDerivation d = derive(p);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.message.find("upright pose"), std::string::npos) << d.message;
}

/// A pipe holding `text` as the user's key presses.
struct Keys {
  int fd[2] = {-1, -1};
  explicit Keys(const std::string& text) {
    EXPECT_EQ(::pipe(fd), 0);
    EXPECT_EQ(::write(fd[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ::close(fd[1]);
  }
  ~Keys() { ::close(fd[0]); }
};

/// The driver on a fake MPU (identity rotation), polled on a 5 ms timer, no INT line.
struct FakeImu {
  static Mpu9250::Options polled() {
    Mpu9250::Options mo;
    mo.data_ready_interrupt = false;
    mo.reset_wait_s = 0.015;  // the chip answers 11 ms after H_RESET (FakeMpu::kStartUp)
    return mo;
  }
  ImuBoardParams chip;
  FakeMpu fake{mpu_reg::kWhoAmI9250};
  Mpu9250 mpu{fake, chip, polled()};
  TimerDataReady ready{0.005};
};

OrientOptions quick() {
  OrientOptions o;
  o.hold_s = 0.1;
  return o;
}

TEST(Orient, StepThroughAPipeAgainstTheFakeMpu) {
  FakeImu imu;
  Keys keys("\n\n\n");
  std::ostringstream prompts;
  const OrientDerivation d = run_orient(imu.mpu, imu.ready, keys.fd[0], prompts,
                                        scripted_orient_user(imu.fake, kRob550Twin, 25.0, 25.0, 0.1), quick());
  ASSERT_TRUE(d.ok) << d.message << "\n" << prompts.str();
  EXPECT_TRUE(d.rotation.isApprox(kRob550Twin)) << d.rotation;
  EXPECT_NE(prompts.str().find("Pose 3 of 3: bring it upright, then tilt it onto its right wheel"), std::string::npos);
  EXPECT_NEAR(d.forward_tilt_deg, 25.0, 1.0);
}

TEST(Orient, StepRefusesASmallScriptedTiltAndEndedInput) {
  FakeImu imu;
  std::ostringstream prompts;
  {
    Keys keys("\n\n\n");
    const OrientDerivation d = run_orient(imu.mpu, imu.ready, keys.fd[0], prompts,
                                          scripted_orient_user(imu.fake, kUpsideDown, 5.0, 25.0, 0.1), quick());
    EXPECT_FALSE(d.ok);
    EXPECT_NE(d.message.find("forward tilt was 5.0 deg"), std::string::npos) << d.message;
  }
  {
    Keys keys("\n");  // only the first pose confirmed
    try {
      (void)run_orient(imu.mpu, imu.ready, keys.fd[0], prompts, scripted_orient_user(imu.fake, kUpsideDown), quick());
      ADD_FAILURE() << "no error for the ended input";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("ended before pose 2 was confirmed"), std::string::npos) << e.what();
    }
  }
}

TEST(Orient, BoardFileGetsOnlyTheRotationReplaced) {
  const std::string in = builtin_board_yaml("bbblue-5x");
  const std::string out = board_yaml_with_rotation(in, kUpsideDown, "new.yaml");
  EXPECT_TRUE(load_board_text(out, "new.yaml").imu.rotation.isApprox(kUpsideDown));
  EXPECT_NE(out.find("\n  rotation: [[0, 1, 0], [1, 0, 0], [0, 0, -1]]\n"), std::string::npos) << out;
  EXPECT_NE(out.find("hw-check --orient"), std::string::npos);
  EXPECT_EQ(out.find("ROB 550 mounting"), std::string::npos) << "the old rotation's comment stays";
  // Every other line as it was.
  std::istringstream a(in), b(out);
  std::vector<std::string> la, lb;
  for (std::string l; std::getline(a, l);)
    if (l.find("rotation") == std::string::npos && l.rfind("  #", 0) != 0) la.push_back(l);
  for (std::string l; std::getline(b, l);)
    if (l.find("rotation") == std::string::npos && l.rfind("  #", 0) != 0) lb.push_back(l);
  EXPECT_EQ(la, lb);
  EXPECT_THROW((void)board_yaml_with_rotation("name: x\n", kRob550, "x.yaml"), std::runtime_error);
}

TEST(Orient, BoardFileIsNotOverwrittenUnlessAsked) {
  const ScopedTempDir tmp("bb-orient-");
  const std::filesystem::path& dir = tmp.path();
  const std::string path = (dir / "board.yaml").string();
  write_file_replacing(path, "first\n", false);
  EXPECT_THROW(write_file_replacing(path, "second\n", false), std::runtime_error);
  std::ifstream f1(path);
  std::string s;
  std::getline(f1, s);
  EXPECT_EQ(s, "first");
  write_file_replacing(path, "second\n", true);
  std::ifstream f2(path);
  std::getline(f2, s);
  EXPECT_EQ(s, "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1) << "a temporary file was left behind";
  EXPECT_THROW(write_file_replacing((dir / "no/such/dir/b.yaml").string(), "x", false), std::runtime_error);
}

}  // namespace
}  // namespace bb
