// Internal to lola_model: a parsed URDF with the source lines of its elements, and the builder
// that turns it into a Model. Separate from Model::from_urdf_*() so that load_robot() can check
// lola.yaml's joint order against the URDF (and report the YAML's lines) before building.
#pragma once

#include <urdf_model/model.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lola/model/model.hpp"

namespace lola::model {

/// A URDF parsed by urdfdom. urdfdom keeps no source positions, so the <link> and <joint>
/// elements' lines are indexed separately with TinyXML (urdfdom's own XML parser) for the
/// error messages.
struct UrdfDocument {
  std::string source;  // file name in error messages
  std::shared_ptr<const urdf::ModelInterface> urdf;
  std::map<std::string, int> link_lines;     // link name -> line of its <link> element
  std::map<std::string, int> joint_lines;    // joint name -> line of its <joint> element
  std::vector<std::string> actuated_joints;  // non-fixed joints, in document order
  std::vector<std::string> fixed_joints;     // fixed joints, in document order

  /// Throw ModelError for a missing file or text that is not a URDF urdfdom accepts.
  static UrdfDocument read_file(const std::string& path);
  static UrdfDocument parse(const std::string& xml, const std::string& source);

  int link_line(const std::string& name) const;   // 0 if unknown
  int joint_line(const std::string& name) const;  // 0 if unknown
};

/// Why a joint order does not fit a URDF: `entry` is the offending index into the order, or
/// kNoIndex when an actuated joint is missing from it.
struct JointOrderProblem {
  int entry = kNoIndex;
  std::string problem;
};
/// nullopt when `order` lists every actuated joint of `document` exactly once and nothing else.
std::optional<JointOrderProblem> check_joint_order(const UrdfDocument& document,
                                                   const std::vector<std::string>& order);

/// Builds the Model of a parsed URDF (the order must already pass check_joint_order()).
class ModelBuilder {
 public:
  static Model build(const UrdfDocument& document, const std::vector<std::string>& joint_order);
};

}  // namespace lola::model
