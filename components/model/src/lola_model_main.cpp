// lola_model: prints the robot model (joints in bus order with limits and drive figures,
// total mass, CoM in the nominal posture, frames) and the pose of chosen frames and the CoM
// for a given configuration, as text or as JSON, so that the kinematics can be checked
// against independent tools (e.g. a URDF loaded in Pinocchio or RViz at the same q).
//
// Exit codes: 0 done, 1 bad robot file (the message names file, line, element), 2 bad command
// line (usage on stderr).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"

namespace {

using lola::model::Data;
using lola::model::FrameIndex;
using lola::model::Model;
using lola::model::Robot;

constexpr const char* kUsage =
    "usage: lola_model [--urdf FILE] [--robot FILE] [--posture NAME] [--q NAME=VALUE]...\n"
    "                  [--q V1,...,VN] [--base stance|X,Y,Z,QW,QX,QY,QZ] [--frame NAME]...\n"
    "                  [--json] [--help]\n"
    "\n"
    "Prints the robot model: joints in bus order with limits and drives, total mass, CoM in\n"
    "the nominal posture, frames. With --posture, --q, --base or --frame it also prints the\n"
    "configuration, its CoM and the world pose of each --frame (position [m], quaternion\n"
    "w x y z with w >= 0, rotation matrix by rows: p_world = R p_frame + position).\n"
    "\n"
    "  --urdf FILE        robot URDF (default: the source tree's config/robot/lola.urdf)\n"
    "  --robot FILE       robot description YAML (default: config/robot/lola.yaml)\n"
    "  --posture NAME     a posture of the YAML, or 'zero' (default: nominal)\n"
    "  --q NAME=VALUE     set one joint [rad], on top of the posture (repeatable)\n"
    "  --q V1,...,VN      all joints [rad], in the YAML's joint_order\n"
    "  --base stance      base pose with the soles on z = 0, their midpoint at the origin\n"
    "                     (default)\n"
    "  --base X,Y,Z,QW,QX,QY,QZ  base pose in the world: position [m], quaternion\n"
    "  --frame NAME       a frame (URDF link) whose pose to print (repeatable)\n"
    "  --json             JSON on stdout instead of text\n";

struct Options {
  std::string urdf = LOLA_DEFAULT_URDF;
  std::string robot = LOLA_DEFAULT_ROBOT;
  std::string posture = "nominal";
  std::vector<std::string> q;  // the --q arguments, in order
  std::string base = "stance";
  std::vector<std::string> frames;
  bool json = false;
  bool query = false;  // a configuration was asked for
};

/// A bad command line: usage and exit 2.
struct UsageError {
  std::string message;
};

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  return errno == 0 && *end == '\0' && std::isfinite(value);
}

std::vector<double> parse_numbers(const std::string& text, const std::string& flag) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    double value = 0.0;
    if (!parse_number(item, value)) throw UsageError{flag + ": '" + item + "' is not a number"};
    values.push_back(value);
  }
  return values;
}

Options parse_options(int argc, char** argv, bool& help) {
  Options options;
  help = false;
  for (int i = 1; i < argc; ++i) {
    std::string flag = argv[i];
    std::string value;
    bool has_value = false;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_value = true;
    }
    if (flag == "--help" || flag == "-h") {
      help = true;
      continue;
    }
    if (flag == "--json") {
      if (has_value) throw UsageError{"--json takes no value"};
      options.json = true;
      continue;
    }
    const bool takes_value = flag == "--urdf" || flag == "--robot" || flag == "--posture" ||
                             flag == "--q" || flag == "--base" || flag == "--frame";
    if (!takes_value) throw UsageError{"unknown flag '" + flag + "'"};
    if (!has_value) {
      if (i + 1 >= argc) throw UsageError{flag + " needs a value"};
      value = argv[++i];
    }
    if (flag == "--urdf") options.urdf = value;
    if (flag == "--robot") options.robot = value;
    if (flag == "--posture") options.posture = value;
    if (flag == "--q") options.q.push_back(value);
    if (flag == "--base") options.base = value;
    if (flag == "--frame") options.frames.push_back(value);
    if (flag != "--urdf" && flag != "--robot") options.query = true;
  }
  return options;
}

/// The configuration the command line asks for.
struct Configuration {
  std::string posture;
  Eigen::VectorXd q;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::vector<FrameIndex> frames;
};

Configuration configuration(const Robot& robot, Data& data, const Options& options) {
  const Model& model = robot.model;
  Configuration c;
  c.posture = options.posture;
  if (options.posture == "zero") {
    c.q = Eigen::VectorXd::Zero(model.joint_count());
  } else {
    try {
      c.q = robot.description.posture(options.posture).q;
    } catch (const std::out_of_range& e) {
      throw UsageError{std::string("--posture: ") + e.what() + " or 'zero'"};
    }
  }
  for (const std::string& arg : options.q) {
    if (const auto eq = arg.find('='); eq != std::string::npos) {
      const std::string name = arg.substr(0, eq);
      const auto joint = model.find_joint(name);
      if (!joint) throw UsageError{"--q: unknown joint '" + name + "'"};
      if (!parse_number(arg.substr(eq + 1), c.q[*joint]))
        throw UsageError{"--q " + name + ": '" + arg.substr(eq + 1) + "' is not a number"};
      continue;
    }
    const std::vector<double> values = parse_numbers(arg, "--q");
    if (static_cast<int>(values.size()) != model.joint_count())
      throw UsageError{"--q: " + std::to_string(values.size()) + " values given, the model has " +
                       std::to_string(model.joint_count()) + " joints"};
    c.q = Eigen::Map<const Eigen::VectorXd>(values.data(), model.joint_count());
  }
  for (int j = 0; j < model.joint_count(); ++j) {
    const auto& limits = model.joints()[j].limits;
    if (c.q[j] < limits.lower || c.q[j] > limits.upper)
      std::cerr << "lola_model: note: " << model.joints()[j].name << " = " << c.q[j]
                << " rad is outside its limits [" << limits.lower << ", " << limits.upper << "]\n";
  }
  if (options.base == "stance") {
    const auto& soles = robot.description.sole_frames;
    c.base = lola::model::stance_base_pose(model, data, c.q, soles[lola::model::kLeft],
                                           soles[lola::model::kRight]);
  } else {
    const std::vector<double> v = parse_numbers(options.base, "--base");
    if (v.size() != 7) throw UsageError{"--base: expected 'stance' or X,Y,Z,QW,QX,QY,QZ"};
    const Eigen::Quaterniond rotation(v[3], v[4], v[5], v[6]);
    if (rotation.norm() < 1e-9) throw UsageError{"--base: the quaternion is zero"};
    c.base.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    c.base.linear() = rotation.normalized().toRotationMatrix();
  }
  for (const std::string& name : options.frames) {
    const auto frame = model.find_frame(name);
    if (!frame) throw UsageError{"--frame: unknown frame '" + name + "'"};
    c.frames.push_back(*frame);
  }
  lola::model::forward_kinematics(model, data, c.base, c.q);
  return c;
}

/// Per joint: natural frequency [rad/s] and damping ratio of its drive on the inertia it
/// moves (plus the armature), at the configuration last evaluated in `data`.
struct DriveResponse {
  double natural_frequency = 0.0;
  double damping_ratio = 0.0;
};
DriveResponse drive_response(const Robot& robot, const Data& data, int joint) {
  const auto& p = robot.description.drives[joint].parameters;
  const double inertia = lola::model::joint_outboard_inertia(robot.model, data, joint) + p.armature;
  return {std::sqrt(p.kp / inertia), p.kd / (2.0 * std::sqrt(p.kp * inertia))};
}

// ---- output ----

/// Shortest decimal text that reads back as the same double.
std::string json_number(double x) {
  if (x == 0.0) x = 0.0;  // -0 as 0
  char text[32];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(text, sizeof text, "%.*g", precision, x);
    if (std::strtod(text, nullptr) == x) break;
  }
  return text;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

template <class Vector>
std::string json_array(const Vector& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out += (i ? ", " : "") + json_number(v[i]);
  return out + "]";
}

Eigen::Quaterniond canonical_quaternion(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

std::string json_pose(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q = canonical_quaternion(pose.linear());
  const Eigen::Matrix3d& r = pose.linear();
  std::string rows;
  for (int i = 0; i < 3; ++i)
    rows += (i ? ", " : "") + json_array(Eigen::Vector3d(r.row(i)));
  return "{\"position\": " + json_array(pose.translation()) +
         ", \"quaternion_wxyz\": " + json_array(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())) +
         ", \"rotation\": [" + rows + "]}";
}

void print_json(const Robot& robot, const Options& options, const Eigen::Isometry3d& nominal_base,
                const Eigen::Vector3d& nominal_com, const std::vector<DriveResponse>& responses,
                const Configuration& c, const Data& data) {
  const Model& model = robot.model;
  std::ostream& out = std::cout;
  out << "{\n  \"robot\": " << json_string(model.name())
      << ",\n  \"urdf\": " << json_string(options.urdf)
      << ",\n  \"description\": " << json_string(options.robot)
      << ",\n  \"total_mass\": " << json_number(model.total_mass()) << ",\n  \"joints\": [\n";
  for (int j = 0; j < model.joint_count(); ++j) {
    const auto& joint = model.joints()[j];
    const auto& drive = robot.description.drives[j];
    out << "    {\"index\": " << j << ", \"name\": " << json_string(joint.name)
        << ", \"axis\": " << json_array(joint.axis)
        << ", \"lower\": " << json_number(joint.limits.lower)
        << ", \"upper\": " << json_number(joint.limits.upper)
        << ", \"velocity\": " << json_number(joint.limits.velocity)
        << ", \"effort\": " << json_number(joint.limits.effort)
        << ", \"drive_group\": " << json_string(robot.description.drive_groups[drive.group].name)
        << ", \"kp\": " << json_number(drive.parameters.kp)
        << ", \"kd\": " << json_number(drive.parameters.kd)
        << ", \"natural_frequency\": " << json_number(responses[j].natural_frequency)
        << ", \"damping_ratio\": " << json_number(responses[j].damping_ratio) << "}"
        << (j + 1 < model.joint_count() ? "," : "") << "\n";
  }
  out << "  ],\n  \"frames\": [";
  for (std::size_t f = 0; f < model.frames().size(); ++f)
    out << (f ? ", " : "") << json_string(model.frames()[f].name);
  out << "],\n  \"nominal\": {\"base\": " << json_pose(nominal_base)
      << ", \"com\": " << json_array(nominal_com) << "},\n";
  out << "  \"state\": {\n    \"posture\": " << json_string(c.posture)
      << ",\n    \"q\": " << json_array(c.q) << ",\n    \"base\": " << json_pose(c.base)
      << ",\n    \"com\": " << json_array(data.com) << ",\n    \"frames\": {";
  for (std::size_t i = 0; i < c.frames.size(); ++i)
    out << (i ? "," : "") << "\n      " << json_string(model.frames()[c.frames[i]].name) << ": "
        << json_pose(data.frame_poses[c.frames[i]]);
  out << (c.frames.empty() ? "}" : "\n    }") << "\n  }\n}\n";
}

std::string fixed(double x, int decimals) {
  if (std::abs(x) < 0.5 * std::pow(10.0, -decimals)) x = 0.0;  // no "-0.0000"
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, x);
  return text;
}

std::string vector_text(const Eigen::Vector3d& v, int decimals = 4) {
  return "(" + fixed(v.x(), decimals) + ", " + fixed(v.y(), decimals) + ", " +
         fixed(v.z(), decimals) + ")";
}

std::string quaternion_text(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q = canonical_quaternion(rotation);
  return "quaternion w x y z (" + fixed(q.w(), 6) + ", " + fixed(q.x(), 6) + ", " +
         fixed(q.y(), 6) + ", " + fixed(q.z(), 6) + ")";
}

void print_text(const Robot& robot, const Options& options, const Eigen::Vector3d& nominal_com,
                const std::vector<DriveResponse>& responses, const Configuration& c,
                const Data& data) {
  const Model& model = robot.model;
  std::printf("robot '%s': %d joints, %zu bodies, %zu frames, total mass %.3f kg\n",
              model.name().c_str(), model.joint_count(), model.bodies().size(),
              model.frames().size(), model.total_mass());
  std::printf("  urdf   %s\n  robot  %s\n\n", options.urdf.c_str(), options.robot.c_str());
  std::printf(
      "joints in bus order: URDF limits; drive gains from the robot YAML, natural frequency and\n"
      "damping ratio on the inertia each joint moves (+ armature) in the nominal posture\n");
  std::printf("%3s  %-18s %-6s %7s %7s %8s %8s  %-10s %9s %7s %8s %6s\n", "#", "name", "axis",
              "lower", "upper", "vel", "effort", "drive", "kp", "kd", "w_n", "zeta");
  std::printf("%3s  %-18s %-6s %7s %7s %8s %8s  %-10s %9s %7s %8s %6s\n", "", "", "", "[rad]",
              "[rad]", "[rad/s]", "[N m]", "", "[Nm/rad]", "[Nms]", "[rad/s]", "");
  for (int j = 0; j < model.joint_count(); ++j) {
    const auto& joint = model.joints()[j];
    const auto& drive = robot.description.drives[j];
    const Eigen::Vector3d& a = joint.axis;
    const char* axis = a.isApprox(Eigen::Vector3d::UnitX())   ? "x"
                       : a.isApprox(Eigen::Vector3d::UnitY()) ? "y"
                       : a.isApprox(Eigen::Vector3d::UnitZ()) ? "z"
                                                              : "other";
    std::printf("%3d  %-18s %-6s %7.3f %7.3f %8.1f %8.1f  %-10s %9.0f %7.1f %8.0f %6.2f\n", j,
                joint.name.c_str(), axis, joint.limits.lower, joint.limits.upper,
                joint.limits.velocity, joint.limits.effort,
                robot.description.drive_groups[drive.group].name.c_str(), drive.parameters.kp,
                drive.parameters.kd, responses[j].natural_frequency, responses[j].damping_ratio);
  }
  std::printf("\nCoM, nominal posture standing (soles on z = 0, midpoint at the origin): %s m\n",
              vector_text(nominal_com).c_str());
  std::printf("\nframes:");
  std::size_t column = 8;
  for (const auto& frame : model.frames()) {
    if (column + frame.name.size() + 1 > 96) {
      std::printf("\n       ");
      column = 7;
    }
    std::printf(" %s", frame.name.c_str());
    column += frame.name.size() + 1;
  }
  std::printf("\n");
  if (!options.query) return;

  std::printf("\nconfiguration: posture '%s'%s\n", c.posture.c_str(),
              options.q.empty() ? "" : " with --q");
  std::printf("  q [rad]:");
  for (int j = 0; j < model.joint_count(); ++j)
    std::printf("%s %s=%s", j % 6 == 0 ? "\n   " : "", model.joints()[j].name.c_str(),
                fixed(c.q[j], 4).c_str());
  std::printf("\n  base: position %s m, %s\n", vector_text(c.base.translation(), 6).c_str(),
              quaternion_text(c.base.linear()).c_str());
  std::printf("  CoM: %s m\n", vector_text(data.com, 6).c_str());
  for (const FrameIndex f : c.frames) {
    const Eigen::Isometry3d& pose = data.frame_poses[f];
    std::printf("  frame %s: position %s m, %s\n", model.frames()[f].name.c_str(),
                vector_text(pose.translation(), 6).c_str(), quaternion_text(pose.linear()).c_str());
    for (int i = 0; i < 3; ++i)
      std::printf("    R row %d: %s\n", i,
                  vector_text(Eigen::Vector3d(pose.linear().row(i)), 6).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  try {
    bool help = false;
    options = parse_options(argc, argv, help);
    if (help) {
      std::cout << kUsage;
      return 0;
    }
  } catch (const UsageError& e) {
    std::cerr << "lola_model: " << e.message << "\n" << kUsage;
    return 2;
  }

  std::optional<Robot> loaded;
  try {
    loaded.emplace(lola::model::load_robot(options.urdf, options.robot));
  } catch (const lola::model::ModelError& e) {
    std::cerr << "lola_model: " << e.what() << "\n";
    return 1;
  }
  const Robot& robot = *loaded;

  Data data(robot.model);
  const auto& soles = robot.description.sole_frames;
  const Eigen::Isometry3d nominal_base =
      lola::model::stance_base_pose(robot.model, data, robot.description.nominal_posture(),
                                    soles[lola::model::kLeft], soles[lola::model::kRight]);
  const Eigen::Vector3d nominal_com = data.com;
  std::vector<DriveResponse> responses;
  for (int j = 0; j < robot.model.joint_count(); ++j)
    responses.push_back(drive_response(robot, data, j));

  Configuration c;
  try {
    c = configuration(robot, data, options);
  } catch (const UsageError& e) {
    std::cerr << "lola_model: " << e.message << "\n" << kUsage;
    return 2;
  }
  if (options.json)
    print_json(robot, options, nominal_base, nominal_com, responses, c, data);
  else
    print_text(robot, options, nominal_com, responses, c, data);
  return 0;
}
