// Bad robot files are refused at load time with a ModelError naming the file, the element and
// its line: each case edits one thing in a copy of the LOLA files.
#include <gtest/gtest.h>

#include <fstream>

#include "lola/model/robot_description.hpp"
#include "lola/test/files.hpp"
#include "model_test_util.hpp"

namespace lola::model {
namespace {

/// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

/// `text` with its first `from` replaced by `to` (the test fails if `from` is absent).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the file";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class LoadingErrors : public ::testing::Test {
 protected:
  LoadingErrors()
      : dir_("lola_model_test"),
        urdf_(test::read_text(test::kLolaUrdf)),
        yaml_(test::read_text(test::kLolaYaml)),
        urdf_path_(dir_.path() + "/lola.urdf"),
        yaml_path_(dir_.path() + "/lola.yaml") {}

  /// What load_robot() says about the files; "(no error)" if it accepts them.
  std::string error(const std::string& urdf, const std::string& yaml) {
    std::ofstream(urdf_path_) << urdf;
    std::ofstream(yaml_path_) << yaml;
    try {
      load_robot(urdf_path_, yaml_path_);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string urdf_error(const std::string& urdf) { return error(urdf, yaml_); }
  std::string yaml_error(const std::string& yaml) { return error(urdf_, yaml); }

  /// "FILE:LINE: " of the line of `needle` in `text`.
  std::string at(const std::string& path, const std::string& text, const std::string& needle) {
    return path + ":" + std::to_string(line_of(text, needle)) + ": ";
  }

  lola::test::TempDir dir_;
  std::string urdf_;
  std::string yaml_;
  std::string urdf_path_;
  std::string yaml_path_;
};

TEST_F(LoadingErrors, TheLolaFilesLoad) {
  EXPECT_EQ(error(urdf_, yaml_), "(no error)");
}

TEST_F(LoadingErrors, MissingFiles) {
  std::ofstream(yaml_path_) << yaml_;
  std::ofstream(urdf_path_) << urdf_;
  const std::string missing = dir_.path() + "/missing";
  try {
    load_robot(missing + ".urdf", yaml_path_);
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ".urdf: cannot open the file");
  }
  try {
    load_robot(urdf_path_, missing + ".yaml");
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ".yaml: cannot open the file");
  }
}

TEST_F(LoadingErrors, MalformedXml) {
  const std::string bad = replaced(urdf_, "<link name=\"l_shank\">", "<link name=\"l_shank\"");
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(urdf_path_ + ":", 0), 0u) << message;
  EXPECT_NE(message.find("malformed XML"), std::string::npos) << message;
}

TEST_F(LoadingErrors, MalformedUrdfNamesTheElement) {
  // urdfdom refuses a joint whose child link does not exist; the line is the joint's.
  const std::string bad = replaced(urdf_, "<child link=\"l_shank\"/>", "<child link=\"l_shin\"/>");
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(at(urdf_path_, bad, "<joint name=\"l_knee\"") + "malformed URDF", 0), 0u)
      << message;
  EXPECT_NE(message.find("child link [l_shin] of joint [l_knee] not found"), std::string::npos)
      << message;
}

TEST_F(LoadingErrors, InertiaNotPositiveDefinite) {
  const std::string bad = replaced(urdf_, "izz=\"0.0169\"", "izz=\"-0.0169\"");  // l_thigh's
  EXPECT_EQ(urdf_error(bad).rfind(at(urdf_path_, bad, "<link name=\"l_thigh\">") +
                                      "link 'l_thigh': inertia is not positive definite",
                                  0),
            0u)
      << urdf_error(bad);
}

TEST_F(LoadingErrors, InertiaViolatesTheTriangleInequality) {
  const std::string bad = replaced(urdf_, "izz=\"0.0169\"", "izz=\"0.2\"");  // 0.053 + 0.053 < 0.2
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(at(urdf_path_, bad, "<link name=\"l_thigh\">") +
                              "link 'l_thigh': inertia violates the triangle inequality",
                          0),
            0u)
      << message;
}

TEST_F(LoadingErrors, MassNotPositive) {
  const std::string bad = replaced(urdf_, "<mass value=\"2.6\"/>", "<mass value=\"0\"/>");
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(at(urdf_path_, bad, "<link name=\"l_shank\">") +
                              "link 'l_shank': mass 0 kg is not positive",
                          0),
            0u)
      << message;
}

TEST_F(LoadingErrors, MovingLinkWithoutMass) {
  const std::string link = "<link name=\"r_ankle_link\">";
  const auto begin = urdf_.find(link);
  ASSERT_NE(begin, std::string::npos);
  const auto end = urdf_.find("</link>", begin) + std::string("</link>").size();
  const std::string bad =
      urdf_.substr(0, begin) + "<link name=\"r_ankle_link\"/>" + urdf_.substr(end);
  const std::string message = urdf_error(bad);
  EXPECT_EQ(
      message.rfind(at(urdf_path_, bad, "<link name=\"r_ankle_link\"/>") +
                        "link 'r_ankle_link': is moved by joint 'r_ankle_pitch' but has no mass",
                    0),
      0u)
      << message;
}

TEST_F(LoadingErrors, UnsupportedJointType) {
  const std::string bad = replaced(urdf_, "<joint name=\"head_pan\" type=\"revolute\">",
                                   "<joint name=\"head_pan\" type=\"continuous\">");
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(at(urdf_path_, bad, "<joint name=\"head_pan\"") +
                              "joint 'head_pan': type is not supported",
                          0),
            0u)
      << message;
}

TEST_F(LoadingErrors, BadJointLimits) {
  const std::string bad =
      replaced(urdf_, "<limit lower=\"0\" upper=\"2.2\"", "<limit lower=\"2.2\" upper=\"0\"");
  const std::string message = urdf_error(bad);
  EXPECT_EQ(message.rfind(
                at(urdf_path_, bad, "<joint name=\"l_knee\"") + "joint 'l_knee': limit lower", 0),
            0u)
      << message;
}

TEST_F(LoadingErrors, JointOfTheUrdfMissingFromTheOrder) {
  const std::string bad = replaced(yaml_, "  - r_toe             # 13\n", "");
  const std::string message = yaml_error(bad);
  EXPECT_EQ(message.rfind(yaml_path_ + ":", 0), 0u) << message;
  EXPECT_NE(message.find(": joint_order: actuated joint 'r_toe' of " + urdf_path_ + " is missing"),
            std::string::npos)
      << message;
}

TEST_F(LoadingErrors, UnknownJointInTheOrder) {
  const std::string bad = replaced(yaml_, "  - l_toe ", "  - l_toes");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "- l_toes") +
                                 "joint_order[6]: unknown joint 'l_toes' (not in " + urdf_path_ +
                                 ")");
}

TEST_F(LoadingErrors, JointListedTwiceInTheOrder) {
  const std::string bad = replaced(yaml_, "  - r_toe ", "  - l_toe ");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "- l_toe             # 13") +
                                 "joint_order[13]: joint 'l_toe' is listed twice (also entry 6)");
}

TEST_F(LoadingErrors, FixedJointInTheOrder) {
  const std::string bad = replaced(yaml_, "  - r_toe ", "  - r_sole_mount ");
  EXPECT_EQ(yaml_error(bad).rfind(at(yaml_path_, bad, "- r_sole_mount") +
                                      "joint_order[13]: joint 'r_sole_mount' is a fixed joint",
                                  0),
            0u);
}

TEST_F(LoadingErrors, UnknownJointInAPosture) {
  const std::string bad = replaced(yaml_, "    l_knee: 0.70", "    l_kneee: 0.70");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "l_kneee") +
                                 "postures.nominal.l_kneee: unknown joint 'l_kneee' (not in "
                                 "joint_order)");
}

TEST_F(LoadingErrors, PostureOutsideTheLimits) {
  const std::string bad = replaced(yaml_, "    l_knee: 0.70", "    l_knee: -0.70");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "l_knee: -0.70") +
                                 "postures.nominal.l_knee: angle -0.7 rad is outside the joint's "
                                 "limits [0, 2.2] of " +
                                 urdf_path_);
}

TEST_F(LoadingErrors, NominalPostureIsRequired) {
  const std::string bad = replaced(yaml_, "  nominal:", "  standing:");
  EXPECT_NE(yaml_error(bad).find("postures: the posture 'nominal' (standing) is required"),
            std::string::npos);
}

TEST_F(LoadingErrors, UnknownFrame) {
  const std::string bad = replaced(yaml_, "fts: {left: l_fts,", "fts: {left: l_ft,");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "l_ft,") +
                                 "frames.fts.left: unknown frame 'l_ft' (not a link of " +
                                 urdf_path_ + ")");
}

TEST_F(LoadingErrors, UnknownJointInADriveGroup) {
  const std::string bad = replaced(yaml_, "joints: [l_knee, r_knee]", "joints: [l_knee, r_kne]");
  EXPECT_EQ(yaml_error(bad),
            at(yaml_path_, bad, "r_kne]") +
                "drives.knee.joints[1]: unknown joint 'r_kne' (not in joint_order)");
}

TEST_F(LoadingErrors, JointWithoutDriveGroup) {
  const std::string bad = replaced(yaml_, "joints: [l_knee, r_knee]", "joints: [l_knee]");
  EXPECT_NE(yaml_error(bad).find("drives: joint 'r_knee' is in no drive group"), std::string::npos)
      << yaml_error(bad);
}

TEST_F(LoadingErrors, JointInTwoDriveGroups) {
  // The knee group comes first in the file: the toe group's entry is the second one.
  const std::string bad =
      replaced(yaml_, "joints: [l_knee, r_knee]", "joints: [l_knee, r_knee, l_toe]");
  EXPECT_EQ(yaml_error(bad), at(yaml_path_, bad, "joints: [l_toe, r_toe]") +
                                 "drives.toe.joints[0]: joint 'l_toe' is already in drive group "
                                 "'knee'");
}

TEST_F(LoadingErrors, ValuesAndKeysGoThroughTheConfigChecks) {
  const std::string bad_value = replaced(yaml_, "stiffness: 3.0e5", "stiffness: soft");
  EXPECT_EQ(yaml_error(bad_value), at(yaml_path_, bad_value, "stiffness: soft") +
                                       "contact.stiffness: expected a number, got 'soft'");
  const std::string missing_gain = replaced(yaml_, "    kp: 600\n", "");
  EXPECT_NE(yaml_error(missing_gain).find("drives.toe.kp: required key is missing"),
            std::string::npos)
      << yaml_error(missing_gain);
  const std::string unknown_key = replaced(yaml_, "contact:\n", "contacts:\n");
  EXPECT_EQ(yaml_error(unknown_key),
            at(yaml_path_, unknown_key, "contacts:") + "contacts: unknown key");
}

TEST(ModelFromUrdf, JointOrderErrorsNameTheEntry) {
  try {
    Model::from_urdf_string(test::kArmUrdf, "arm.urdf", {"shoulder"});
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              "arm.urdf: joint_order: actuated joint 'elbow' of arm.urdf is missing");
  }
  try {
    Model::from_urdf_string(test::kArmUrdf, "arm.urdf", {"shoulder", "elbow", "wrist"});
    ADD_FAILURE() << "no error";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              "arm.urdf: joint_order[2]: unknown joint 'wrist' (not in arm.urdf)");
  }
}

}  // namespace
}  // namespace lola::model
