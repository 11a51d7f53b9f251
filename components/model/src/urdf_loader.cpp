// URDF -> Model: urdfdom parses, this file checks what urdfdom does not (physical inertias,
// limits, supported joint and geometry types, finite numbers) and flattens the link tree into
// bodies (links moved by actuated joints) and frames (every link), lumping the mass and
// collision geometry of fixed links into the body they are fixed to.
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "urdf_document.hpp"

namespace lola::model {
namespace {

std::string number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string quoted(const char* kind, const std::string& name) {
  return std::string(kind) + " '" + name + "'";
}

/// Collects urdfdom's error messages (console_bridge) while it parses, instead of letting
/// them go to stderr, so that they end up in the ModelError. console_bridge's handler is
/// process-global: models are loaded at start-up, not concurrently.
class UrdfdomLogCapture : public console_bridge::OutputHandler {
 public:
  UrdfdomLogCapture() { console_bridge::useOutputHandler(this); }
  ~UrdfdomLogCapture() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfdomLogCapture(const UrdfdomLogCapture&) = delete;
  UrdfdomLogCapture& operator=(const UrdfdomLogCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors_.push_back(text);
  }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  x.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return x;
}

bool is_finite(const urdf::Pose& pose) {
  return std::isfinite(pose.position.x) && std::isfinite(pose.position.y) &&
         std::isfinite(pose.position.z) && std::isfinite(pose.rotation.x) &&
         std::isfinite(pose.rotation.y) && std::isfinite(pose.rotation.z) &&
         std::isfinite(pose.rotation.w);
}

/// Adds a rigid part (mass, CoM and rotational inertia in the body frame) to a body's
/// inertia: masses add, the CoM is the weighted mean, inertias move to the common CoM by the
/// parallel-axis theorem.
void lump(BodyInertia& body, double mass, const Eigen::Vector3d& com,
          const Eigen::Matrix3d& rotational) {
  const double total = body.mass + mass;
  const Eigen::Vector3d new_com = (body.mass * body.com + mass * com) / total;
  const auto shift = [](double m, const Eigen::Vector3d& d) -> Eigen::Matrix3d {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  body.rotational = body.rotational + shift(body.mass, body.com - new_com) + rotational +
                    shift(mass, com - new_com);
  body.mass = total;
  body.com = new_com;
}

}  // namespace

int UrdfDocument::link_line(const std::string& name) const {
  const auto it = link_lines.find(name);
  return it == link_lines.end() ? 0 : it->second;
}

int UrdfDocument::joint_line(const std::string& name) const {
  const auto it = joint_lines.find(name);
  return it == joint_lines.end() ? 0 : it->second;
}

UrdfDocument UrdfDocument::read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError(path, 0, "", "cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

UrdfDocument UrdfDocument::parse(const std::string& xml, const std::string& source) {
  UrdfDocument document;
  document.source = source;

  TiXmlDocument xml_document;
  xml_document.Parse(xml.c_str());
  if (xml_document.Error())
    throw ModelError(source, xml_document.ErrorRow(), "",
                     std::string("malformed XML: ") + xml_document.ErrorDesc());
  const TiXmlElement* robot = xml_document.FirstChildElement("robot");
  if (!robot) throw ModelError(source, 0, "", "not a URDF: no <robot> element");
  std::vector<std::string> joints_in_document;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (!name) continue;  // urdfdom refuses it below, with its own message
    if (e->ValueStr() == "link") document.link_lines.emplace(name, e->Row());
    if (e->ValueStr() == "joint") {
      document.joint_lines.emplace(name, e->Row());
      joints_in_document.push_back(name);
    }
  }

  UrdfdomLogCapture log;
  document.urdf = urdf::parseURDF(xml);
  if (!document.urdf) {
    std::string problem = "malformed URDF";
    for (const std::string& error : log.errors())
      problem += ": " + error;
    // urdfdom names elements in brackets ("child link [x] of joint [l_knee] not found"): the
    // line is that of the first one that exists in the document.
    int line = 0;
    for (const std::string& error : log.errors()) {
      for (auto open = error.find('['); open != std::string::npos && !line;
           open = error.find('[', open + 1)) {
        const auto close = error.find(']', open);
        if (close == std::string::npos) break;
        const std::string name = error.substr(open + 1, close - open - 1);
        line = document.joint_line(name) ? document.joint_line(name) : document.link_line(name);
      }
      if (line) break;
    }
    throw ModelError(source, line, "", problem);
  }
  for (const std::string& name : joints_in_document) {
    const urdf::JointConstSharedPtr joint = document.urdf->getJoint(name);
    if (!joint) continue;
    (joint->type == urdf::Joint::FIXED ? document.fixed_joints : document.actuated_joints)
        .push_back(name);
  }
  return document;
}

std::optional<JointOrderProblem> check_joint_order(const UrdfDocument& document,
                                                   const std::vector<std::string>& order) {
  const auto contains = [](const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string& name = order[i];
    const int entry = static_cast<int>(i);
    if (contains(document.fixed_joints, name))
      return JointOrderProblem{entry, quoted("joint", name) + " is a fixed joint of " +
                                          document.source + ": only actuated joints are ordered"};
    if (!contains(document.actuated_joints, name))
      return JointOrderProblem{entry,
                               "unknown joint '" + name + "' (not in " + document.source + ")"};
    const auto first = std::find(order.begin(), order.end(), name);
    if (first != order.begin() + entry)
      return JointOrderProblem{entry, quoted("joint", name) + " is listed twice (also entry " +
                                          std::to_string(first - order.begin()) + ")"};
  }
  for (const std::string& name : document.actuated_joints) {
    if (!contains(order, name))
      return JointOrderProblem{
          kNoIndex, "actuated joint '" + name + "' of " + document.source + " is missing"};
  }
  return std::nullopt;
}

namespace {

/// The recursive part of ModelBuilder::build: walks the link tree depth first.
class TreeFlattener {
 public:
  TreeFlattener(const UrdfDocument& document, std::vector<Body>& bodies, std::vector<Joint>& joints,
                std::vector<Frame>& frames)
      : document_(document), bodies_(bodies), joints_(joints), frames_(frames) {}

  /// Adds the subtree of the body whose own link is `link`, then closes the body: its
  /// subtree range and its (lumped) mass are final only once its fixed links are in.
  void add_body(const urdf::Link& link, BodyIndex body) {
    add_link(link, body, Eigen::Isometry3d::Identity());
    bodies_[body].subtree_end = static_cast<BodyIndex>(bodies_.size());
    check_body_mass(bodies_[body]);
  }

 private:
  /// Adds `link`, which sits at `placement` in body `body`, and everything below it.
  void add_link(const urdf::Link& link, BodyIndex body, const Eigen::Isometry3d& placement) {
    frames_.push_back(Frame{link.name, body, placement});
    if (link.inertial) add_inertial(link, body, placement);
    for (const urdf::CollisionSharedPtr& collision : link.collision_array)
      bodies_[body].collisions.push_back(collision_shape(link, *collision, placement));

    // Children in document order (urdfdom sorts them by name), for a reproducible body order.
    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return document_.joint_line(a->name) < document_.joint_line(b->name);
    });
    for (const urdf::JointSharedPtr& joint : children) {
      const urdf::LinkConstSharedPtr child = document_.urdf->getLink(joint->child_link_name);
      check_joint(*joint);
      const Eigen::Isometry3d origin = to_isometry(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        add_link(*child, body, placement * origin);
        continue;
      }
      Joint j;
      j.name = joint->name;
      j.parent = body;
      j.child = static_cast<BodyIndex>(bodies_.size());
      j.placement = placement * origin;
      j.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z).normalized();
      j.limits = JointLimits{joint->limits->lower, joint->limits->upper, joint->limits->velocity,
                             joint->limits->effort};
      Body b;
      b.name = child->name;
      b.parent = body;
      b.joint = static_cast<JointIndex>(joints_.size());  // depth-first order for now
      bodies_.push_back(b);
      joints_.push_back(j);
      add_body(*child, j.child);
    }
  }

  [[noreturn]] void fail_link(const std::string& link, const std::string& problem) const {
    throw ModelError(document_.source, document_.link_line(link), quoted("link", link), problem);
  }
  [[noreturn]] void fail_joint(const std::string& joint, const std::string& problem) const {
    throw ModelError(document_.source, document_.joint_line(joint), quoted("joint", joint),
                     problem);
  }

  void add_inertial(const urdf::Link& link, BodyIndex body, const Eigen::Isometry3d& placement) {
    const urdf::Inertial& in = *link.inertial;
    if (!(std::isfinite(in.mass) && in.mass > 0.0))
      fail_link(link.name, "mass " + number(in.mass) +
                               " kg is not positive (omit <inertial> for a massless frame)");
    if (!is_finite(in.origin)) fail_link(link.name, "inertial origin is not finite");
    Eigen::Matrix3d inertia;
    inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!inertia.allFinite()) fail_link(link.name, "inertia is not finite");
    // Principal moments, ascending. A rigid body's are positive and each is at most the sum of
    // the other two (I_xx + I_yy = sum of m (x^2 + y^2 + 2 z^2) >= I_zz, and so on).
    const Eigen::Vector3d moments =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
            .eigenvalues();
    const std::string listed = "(principal moments " + number(moments[0]) + ", " +
                               number(moments[1]) + ", " + number(moments[2]) + " kg m^2)";
    if (!(moments[0] > 0.0)) fail_link(link.name, "inertia is not positive definite " + listed);
    if (moments[0] + moments[1] < moments[2] * (1.0 - 1e-9))
      fail_link(link.name, "inertia violates the triangle inequality " + listed);

    const Eigen::Isometry3d inertial_in_body = placement * to_isometry(in.origin);
    const Eigen::Matrix3d& r = inertial_in_body.linear();
    lump(bodies_[body].inertia, in.mass, inertial_in_body.translation(),
         r * inertia * r.transpose());
  }

  CollisionShape collision_shape(const urdf::Link& link, const urdf::Collision& collision,
                                 const Eigen::Isometry3d& placement) const {
    if (!collision.geometry) fail_link(link.name, "<collision> without geometry");
    if (!is_finite(collision.origin)) fail_link(link.name, "collision origin is not finite");
    CollisionShape shape;
    shape.placement = placement * to_isometry(collision.origin);
    const urdf::Geometry& geometry = *collision.geometry;
    switch (geometry.type) {
      case urdf::Geometry::BOX: {
        const urdf::Vector3& d = static_cast<const urdf::Box&>(geometry).dim;
        shape.type = CollisionShape::Type::kBox;
        shape.box_size = Eigen::Vector3d(d.x, d.y, d.z);
        if (!(shape.box_size.minCoeff() > 0.0) || !shape.box_size.allFinite())
          fail_link(link.name, "collision box size must be positive");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(geometry);
        shape.type = CollisionShape::Type::kCylinder;
        shape.radius = c.radius;
        shape.length = c.length;
        if (!(c.radius > 0.0 && c.length > 0.0 && std::isfinite(c.radius) &&
              std::isfinite(c.length)))
          fail_link(link.name, "collision cylinder radius and length must be positive");
        break;
      }
      case urdf::Geometry::SPHERE: {
        shape.type = CollisionShape::Type::kSphere;
        shape.radius = static_cast<const urdf::Sphere&>(geometry).radius;
        if (!(shape.radius > 0.0 && std::isfinite(shape.radius)))
          fail_link(link.name, "collision sphere radius must be positive");
        break;
      }
      case urdf::Geometry::MESH:
        fail_link(link.name, "mesh collision geometry is not supported (box, cylinder, sphere)");
    }
    return shape;
  }

  void check_joint(const urdf::Joint& joint) const {
    if (!is_finite(joint.parent_to_joint_origin_transform))
      fail_joint(joint.name, "origin is not finite");
    if (joint.mimic) fail_joint(joint.name, "<mimic> is not supported");
    if (joint.type == urdf::Joint::FIXED) return;
    if (joint.type != urdf::Joint::REVOLUTE)
      fail_joint(joint.name,
                 "type is not supported: only revolute (with limits) and fixed joints are");
    const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) fail_joint(joint.name, "axis is zero");
    if (!joint.limits) fail_joint(joint.name, "a revolute joint needs a <limit>");
    const urdf::JointLimits& l = *joint.limits;
    if (!(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower < l.upper))
      fail_joint(joint.name, "limit lower " + number(l.lower) + " must be below upper " +
                                 number(l.upper) + " [rad]");
    if (!(std::isfinite(l.velocity) && l.velocity > 0.0))
      fail_joint(joint.name, "limit velocity must be positive [rad/s]");
    if (!(std::isfinite(l.effort) && l.effort > 0.0))
      fail_joint(joint.name, "limit effort must be positive [N m]");
  }

  void check_body_mass(const Body& body) const {
    if (body.inertia.mass > 0.0) return;
    fail_link(body.name, body.joint == kNoIndex
                             ? "the root link (floating base) has no mass: give it an <inertial>"
                             : "is moved by joint '" + joints_[body.joint].name +
                                   "' but has no mass: give it an <inertial>");
  }

  const UrdfDocument& document_;
  std::vector<Body>& bodies_;
  std::vector<Joint>& joints_;
  std::vector<Frame>& frames_;
};

}  // namespace

Model ModelBuilder::build(const UrdfDocument& document,
                          const std::vector<std::string>& joint_order) {
  Model model;
  model.name_ = document.urdf->getName();
  model.source_ = document.source;

  const urdf::LinkConstSharedPtr root = document.urdf->getRoot();
  Body base;
  base.name = root->name;
  model.bodies_.push_back(base);
  std::vector<Joint> tree_joints;  // depth-first order; body.joint indexes into it for now
  TreeFlattener(document, model.bodies_, tree_joints, model.frames_).add_body(*root, kBaseBody);

  // Joint indices in the requested order (or the document's).
  const std::vector<std::string>& order =
      joint_order.empty() ? document.actuated_joints : joint_order;
  std::vector<JointIndex> index_of_tree_joint(tree_joints.size());
  for (std::size_t t = 0; t < tree_joints.size(); ++t) {
    index_of_tree_joint[t] = static_cast<JointIndex>(
        std::find(order.begin(), order.end(), tree_joints[t].name) - order.begin());
  }
  model.joints_.resize(tree_joints.size());
  for (std::size_t t = 0; t < tree_joints.size(); ++t)
    model.joints_[index_of_tree_joint[t]] = tree_joints[t];
  for (Body& body : model.bodies_) {
    if (body.joint != kNoIndex) body.joint = index_of_tree_joint[body.joint];
  }

  model.subtree_masses_.resize(model.bodies_.size());
  for (std::size_t b = 0; b < model.bodies_.size(); ++b) {
    double mass = 0.0;
    for (BodyIndex k = static_cast<BodyIndex>(b); k < model.bodies_[b].subtree_end; ++k)
      mass += model.bodies_[k].inertia.mass;
    model.subtree_masses_[b] = mass;
  }
  model.total_mass_ = model.subtree_masses_[kBaseBody];
  return model;
}

namespace {

Model build_in_order(const UrdfDocument& document, const std::vector<std::string>& joint_order) {
  if (!joint_order.empty()) {
    if (const auto problem = check_joint_order(document, joint_order)) {
      const std::string element = problem->entry == kNoIndex
                                      ? "joint_order"
                                      : "joint_order[" + std::to_string(problem->entry) + "]";
      throw ModelError(document.source, 0, element, problem->problem);
    }
  }
  return ModelBuilder::build(document, joint_order);
}

}  // namespace

Model Model::from_urdf_file(const std::string& path, const std::vector<std::string>& joint_order) {
  return build_in_order(UrdfDocument::read_file(path), joint_order);
}

Model Model::from_urdf_string(const std::string& xml, const std::string& source_name,
                              const std::vector<std::string>& joint_order) {
  return build_in_order(UrdfDocument::parse(xml, source_name), joint_order);
}

}  // namespace lola::model
