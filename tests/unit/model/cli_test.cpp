// The lola_model CLI: its JSON parses and matches the library, and its exit codes are those
// of every tool of the project (1 bad file, 2 bad command line).
#include <gtest/gtest.h>

#include <fstream>

#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"
#include "model_test_util.hpp"

namespace lola::model {
namespace {

using lola::test::Json;

lola::test::RunResult run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), LOLA_MODEL_CLI);
  return lola::test::run({args, {}}, std::chrono::seconds(20));
}

Eigen::VectorXd vector_of(const Json& array) {
  Eigen::VectorXd v(array.as_array().size());
  for (Eigen::Index i = 0; i < v.size(); ++i)
    v[i] = array[static_cast<std::size_t>(i)].as_number();
  return v;
}

Eigen::Isometry3d pose_of(const Json& pose) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = vector_of(pose["position"]);
  for (std::size_t i = 0; i < 3; ++i)
    x.linear().row(i) = vector_of(pose["rotation"][i]).transpose();
  return x;
}

class Cli : public ::testing::Test {
 protected:
  Cli() : robot_(load_robot(test::kLolaUrdf, test::kLolaYaml)), data_(robot_.model) {}

  Json json_of(const std::vector<std::string>& args) {
    const lola::test::RunResult result = run_cli(args);
    EXPECT_TRUE(result.status && result.status->success()) << result.err;
    return Json::parse(result.out);
  }

  /// The frame poses of the JSON's state against forward_kinematics() at its q and base.
  void expect_frames_match(const Json& state, const std::vector<std::string>& frames) {
    const Eigen::VectorXd q = vector_of(state["q"]);
    forward_kinematics(robot_.model, data_, pose_of(state["base"]), q);
    EXPECT_TRUE(vector_of(state["com"]).isApprox(data_.com, 1e-12));
    for (const std::string& name : frames) {
      const Json& pose = state["frames"][name];
      const Eigen::Isometry3d& expected = data_.frame_poses[robot_.model.frame_index(name)];
      EXPECT_TRUE(vector_of(pose["position"]).isApprox(expected.translation(), 1e-12)) << name;
      EXPECT_TRUE(pose_of(pose).linear().isApprox(expected.linear(), 1e-12)) << name;
      const Eigen::VectorXd wxyz = vector_of(pose["quaternion_wxyz"]);
      const Eigen::Quaterniond quaternion(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
      EXPECT_GE(quaternion.w(), 0.0) << name;
      EXPECT_NEAR(quaternion.norm(), 1.0, 1e-12) << name;
      EXPECT_TRUE(quaternion.toRotationMatrix().isApprox(expected.linear(), 1e-12)) << name;
    }
  }

  Robot robot_;
  Data data_;
};

TEST_F(Cli, JsonOfTheNominalPostureMatchesTheLibrary) {
  const std::vector<std::string> frames = {"l_sole", "r_fts", "imu", "camera", "l_hand"};
  std::vector<std::string> args = {"--json"};
  for (const std::string& f : frames)
    args.insert(args.end(), {"--frame", f});
  const Json json = json_of(args);

  EXPECT_EQ(json["robot"].as_string(), "lola");
  EXPECT_NEAR(json["total_mass"].as_number(), 60.0, 1e-9);
  const auto& joints = json["joints"].as_array();
  ASSERT_EQ(joints.size(), 24u);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    EXPECT_EQ(joints[j]["name"].as_string(), robot_.model.joints()[j].name);
    EXPECT_EQ(joints[j]["effort"].as_number(), robot_.model.joints()[j].limits.effort);
  }
  EXPECT_EQ(json["frames"].as_array().size(), robot_.model.frames().size());

  const auto& soles = robot_.description.sole_frames;
  const Eigen::Isometry3d base = stance_base_pose(
      robot_.model, data_, robot_.description.nominal_posture(), soles[kLeft], soles[kRight]);
  EXPECT_TRUE(vector_of(json["nominal"]["com"]).isApprox(data_.com, 1e-12));
  EXPECT_TRUE(pose_of(json["nominal"]["base"]).isApprox(base, 1e-12));

  const Json& state = json["state"];
  EXPECT_EQ(state["posture"].as_string(), "nominal");
  EXPECT_TRUE(vector_of(state["q"]).isApprox(robot_.description.nominal_posture(), 1e-15));
  expect_frames_match(state, frames);
}

TEST_F(Cli, JointValuesAndBasePose) {
  const Json one = json_of({"--json", "--q", "l_knee=1.1", "--q=r_elbow=-1", "--frame", "l_foot"});
  Eigen::VectorXd q = robot_.description.nominal_posture();
  q[robot_.model.joint_index("l_knee")] = 1.1;
  q[robot_.model.joint_index("r_elbow")] = -1.0;
  EXPECT_TRUE(vector_of(one["state"]["q"]).isApprox(q, 1e-15));
  expect_frames_match(one["state"], {"l_foot"});

  std::string all;
  for (int j = 0; j < 24; ++j)
    all += (j ? "," : "") + std::to_string(0.01 * j);
  const Json full = json_of({"--json", "--q", all, "--base", "0.1,0.2,0.3,0,0,0,1", "--frame",
                             "head", "--posture", "zero"});
  EXPECT_NEAR(vector_of(full["state"]["q"])[23], 0.23, 1e-15);
  const Eigen::Isometry3d base = pose_of(full["state"]["base"]);
  EXPECT_TRUE(base.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(base.linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  expect_frames_match(full["state"], {"head"});
}

TEST_F(Cli, TextSummary) {
  const lola::test::RunResult result = run_cli({"--frame", "l_sole"});
  ASSERT_TRUE(result.status && result.status->success()) << result.err;
  EXPECT_NE(result.out.find("24 joints"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("total mass 60.000 kg"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("frame l_sole: position"), std::string::npos) << result.out;
}

TEST(CliErrors, BadCommandLinesExitWithTwo) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--bogus"},
                                               {"--frame"},
                                               {"--frame", "l_heel"},
                                               {"--q", "l_knee=abc"},
                                               {"--q", "knee=0.5"},
                                               {"--q", "1,2,3"},
                                               {"--posture", "dance"},
                                               {"--base", "1,2,3"},
                                               {"--json=yes"}}) {
    const lola::test::RunResult result = run_cli(args);
    ASSERT_TRUE(result.status) << args[0];
    EXPECT_EQ(result.status->code, 2) << args[0] << ": " << result.err;
    EXPECT_NE(result.err.find("usage: lola_model"), std::string::npos) << args[0];
  }
  EXPECT_TRUE(run_cli({"--help"}).status->success());
}

TEST(CliErrors, BadFilesExitWithOneAndNameTheFile) {
  const lola::test::RunResult missing = run_cli({"--urdf", "/nonexistent/lola.urdf"});
  ASSERT_TRUE(missing.status);
  EXPECT_EQ(missing.status->code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/lola.urdf: cannot open the file"), std::string::npos)
      << missing.err;

  lola::test::TempDir dir("lola_model_cli_test");
  const std::string yaml = dir.path() + "/lola.yaml";
  std::ofstream(yaml) << "joint_order: [l_hip_yaw]\n";
  const lola::test::RunResult bad = run_cli({"--robot", yaml});
  ASSERT_TRUE(bad.status);
  EXPECT_EQ(bad.status->code, 1);
  EXPECT_NE(bad.err.find(yaml + ":1: postures: required key is missing"), std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace lola::model
