// lola.yaml -> RobotDescription, checked against the Model. The scalar sections go through
// lola_config's Reader; the name lists (joint order, postures, drive groups) are read here
// with yaml-cpp, keeping the node marks so that every error names the YAML line.
#include "lola/model/robot_description.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "urdf_document.hpp"

namespace lola::model {
namespace {

std::string number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

int line_of(const YAML::Node& node) {
  if (!node) return 0;  // an absent key has no position
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

struct SidePair {
  std::string left;
  std::string right;
  template <class V>
  void visit(V& v) {
    v.required("left", left, "frame name");
    v.required("right", right, "frame name");
  }
};

struct FrameNames {
  std::string imu;
  SidePair fts;
  SidePair sole;
  template <class V>
  void visit(V& v) {
    v.required("imu", imu, "frame of the IMU");
    v.section("fts", fts, "frames of the force/torque sensors");
    v.section("sole", sole, "sole frames");
  }
};

struct DriveGroupEntry {
  std::vector<std::string> joints;
  DriveParameters parameters;
  template <class V>
  void visit(V& v) {
    v.required("joints", joints, "joints of the group");
    parameters.visit(v);
  }
};

/// Reads one lola.yaml; `file_` names it in every error.
class DescriptionReader {
 public:
  DescriptionReader(YAML::Node root, std::string file)
      : root_(std::move(root)), file_(std::move(file)) {}

  void check_top_level_keys() const {
    static const char* const kKeys[] = {"joint_order", "postures", "frames", "sole",
                                        "contact",     "sensors",  "drives"};
    for (const auto& entry : root_) {
      const std::string key = entry.first.as<std::string>();
      if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
        fail(entry.first, key, "unknown key");
    }
    for (const char* key : {"joint_order", "postures", "frames", "drives"}) {
      if (!root_[key]) fail(root_, key, "required key is missing");
    }
  }

  std::vector<std::string> joint_order() const {
    const YAML::Node list = root_["joint_order"];
    if (!list.IsSequence()) fail(list, "joint_order", "expected a list of joint names");
    std::vector<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].IsScalar()) fail(list[i], entry_key("joint_order", i), "expected a joint name");
      names.push_back(list[i].Scalar());
    }
    return names;
  }

  [[noreturn]] void fail_joint_order(const JointOrderProblem& problem) const {
    const YAML::Node list = root_["joint_order"];
    if (problem.entry == kNoIndex) fail(list, "joint_order", problem.problem);
    fail(list[problem.entry], entry_key("joint_order", problem.entry), problem.problem);
  }

  void read(const Model& model, RobotDescription& description) const {
    description.source = file_;
    read_postures(model, description);
    read_frames(model, description);
    read_section("sole", description.sole);
    if (!(description.sole.toe_length < description.sole.length))
      fail(root_["sole"]["toe_length"], "sole.toe_length", "must be shorter than sole.length");
    read_section("contact", description.contact);
    read_section("sensors", description.noise);
    read_drives(model, description);
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const {
    throw ModelError(file_, line_of(node), key, problem);
  }

  static std::string entry_key(const std::string& list, std::size_t i) {
    return list + "[" + std::to_string(i) + "]";
  }

  template <class Section>
  void read_section(const char* key, Section& section) const {
    const YAML::Node node = root_[key];
    if (!node) return;  // the defaults (LOLA's figures)
    config::Reader reader(node, file_, key);
    section.visit(reader);
    reader.finish();
  }

  JointIndex joint_named(const Model& model, const YAML::Node& node, const std::string& key) const {
    if (const auto joint = model.find_joint(node.Scalar())) return *joint;
    fail(node, key, "unknown joint '" + node.Scalar() + "' (not in joint_order)");
  }

  void read_postures(const Model& model, RobotDescription& description) const {
    const YAML::Node postures = root_["postures"];
    if (!postures.IsMap()) fail(postures, "postures", "expected a mapping of named postures");
    for (const auto& posture : postures) {
      const std::string name = posture.first.as<std::string>();
      const std::string key = "postures." + name;
      if (!posture.second.IsMap())
        fail(posture.second, key, "expected a mapping of joint names to angles [rad]");
      Posture p{name, Eigen::VectorXd::Zero(model.joint_count())};  // unlisted joints: 0
      for (const auto& entry : posture.second) {
        const std::string joint_key = key + "." + entry.first.Scalar();
        const JointIndex j = joint_named(model, entry.first, joint_key);
        double value = 0.0;
        try {
          value = entry.second.as<double>();
        } catch (const YAML::Exception&) {
          fail(entry.second, joint_key, "expected an angle [rad]");
        }
        const JointLimits& limits = model.joints()[j].limits;
        if (!(value >= limits.lower && value <= limits.upper))
          fail(entry.second, joint_key,
               "angle " + number(value) + " rad is outside the joint's limits [" +
                   number(limits.lower) + ", " + number(limits.upper) + "] of " + model.source());
        p.q[j] = value;
      }
      description.postures.push_back(std::move(p));
    }
    const auto nominal = std::find_if(description.postures.begin(), description.postures.end(),
                                      [](const Posture& p) { return p.name == "nominal"; });
    if (nominal == description.postures.end())
      fail(postures, "postures", "the posture 'nominal' (standing) is required");
  }

  void read_frames(const Model& model, RobotDescription& description) const {
    FrameNames names;
    read_section("frames", names);
    const YAML::Node node = root_["frames"];
    const auto resolve = [&](const std::string& name, const YAML::Node& at,
                             const std::string& key) {
      if (const auto frame = model.find_frame(name)) return *frame;
      fail(at, key, "unknown frame '" + name + "' (not a link of " + model.source() + ")");
    };
    description.imu_frame = resolve(names.imu, node["imu"], "frames.imu");
    description.fts_frames[kLeft] = resolve(names.fts.left, node["fts"]["left"], "frames.fts.left");
    description.fts_frames[kRight] =
        resolve(names.fts.right, node["fts"]["right"], "frames.fts.right");
    description.sole_frames[kLeft] =
        resolve(names.sole.left, node["sole"]["left"], "frames.sole.left");
    description.sole_frames[kRight] =
        resolve(names.sole.right, node["sole"]["right"], "frames.sole.right");
  }

  void read_drives(const Model& model, RobotDescription& description) const {
    const YAML::Node drives = root_["drives"];
    if (!drives.IsMap()) fail(drives, "drives", "expected a mapping of drive groups");
    constexpr int kUnassigned = -1;
    description.drives.assign(model.joint_count(), JointDrive{kUnassigned, {}, 0.0, 0.0});
    for (const auto& group : drives) {
      const std::string name = group.first.as<std::string>();
      const std::string key = "drives." + name;
      DriveGroupEntry entry;
      config::Reader reader(group.second, file_, key);
      entry.visit(reader);
      reader.finish();

      DriveGroup drive_group{name, {}, entry.parameters};
      const int group_index = static_cast<int>(description.drive_groups.size());
      const YAML::Node joints = group.second["joints"];
      for (std::size_t i = 0; i < joints.size(); ++i) {
        const std::string joint_key = key + ".joints[" + std::to_string(i) + "]";
        const JointIndex j = joint_named(model, joints[i], joint_key);
        JointDrive& drive = description.drives[j];
        if (drive.group != kUnassigned)
          fail(joints[i], joint_key,
               "joint '" + joints[i].Scalar() + "' is already in drive group '" +
                   description.drive_groups[drive.group].name + "'");
        const JointLimits& limits = model.joints()[j].limits;
        drive = JointDrive{group_index, entry.parameters, limits.effort, limits.velocity};
        drive_group.joints.push_back(j);
      }
      description.drive_groups.push_back(std::move(drive_group));
    }
    for (JointIndex j = 0; j < model.joint_count(); ++j) {
      if (description.drives[j].group == kUnassigned)
        fail(drives, "drives", "joint '" + model.joints()[j].name + "' is in no drive group");
    }
  }

  YAML::Node root_;
  std::string file_;
};

}  // namespace

const Posture& RobotDescription::posture(std::string_view name) const {
  for (const Posture& p : postures) {
    if (p.name == name) return p;
  }
  std::string known;
  for (const Posture& p : postures)
    known += (known.empty() ? "" : ", ") + p.name;
  throw std::out_of_range("no posture '" + std::string(name) + "' in " + source +
                          " (known: " + known + ")");
}

Robot load_robot(const std::string& urdf_path, const std::string& description_path) {
  try {
    const DescriptionReader reader(config::read_yaml_file(description_path), description_path);
    reader.check_top_level_keys();
    const std::vector<std::string> joint_order = reader.joint_order();
    const UrdfDocument document = UrdfDocument::read_file(urdf_path);
    if (const auto problem = check_joint_order(document, joint_order))
      reader.fail_joint_order(*problem);
    Robot robot{ModelBuilder::build(document, joint_order), RobotDescription{}};
    reader.read(robot.model, robot.description);
    return robot;
  } catch (const ModelError&) {
    throw;
  } catch (const config::ConfigError& e) {
    throw ModelError(e);  // the YAML reader's errors, as the model's type
  } catch (
      const YAML::Exception& e) {  // YAML the checks above did not expect, e.g. a list as a key
    throw ModelError(description_path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                     "unexpected YAML: " + e.msg);
  }
}

}  // namespace lola::model
