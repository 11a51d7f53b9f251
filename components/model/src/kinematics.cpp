// Recursive kinematics over the depth-first body order (parents before children): one forward
// pass for poses and CoMs, one backward pass for the subtree CoMs. Nothing here allocates: the
// results go into Data and into the caller's Jacobian matrices.
#include "lola/model/kinematics.hpp"

#include <stdexcept>
#include <string>

namespace lola::model {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

void check_data(const Model& model, const Data& data) {
  if (data.body_poses.size() != model.bodies().size() ||
      data.frame_poses.size() != model.frames().size() ||
      data.joint_axes.size() != static_cast<std::size_t>(model.joint_count()))
    throw std::invalid_argument("lola::model::Data was made for another model");
}

void check_frame(const Model& model, FrameIndex frame) {
  if (frame < 0 || frame >= static_cast<FrameIndex>(model.frames().size()))
    throw std::out_of_range("frame index out of range");
}

void check_jacobian(const Model& model, const Eigen::Ref<Eigen::MatrixXd>& jacobian,
                    Eigen::Index rows) {
  if (jacobian.rows() != rows || jacobian.cols() != model.velocity_count())
    throw std::invalid_argument("the Jacobian must be " + std::to_string(rows) + " x " +
                                std::to_string(model.velocity_count()));
}

}  // namespace

Data::Data(const Model& model)
    : body_poses(model.bodies().size(), Eigen::Isometry3d::Identity()),
      frame_poses(model.frames().size(), Eigen::Isometry3d::Identity()),
      joint_axes(model.joint_count(), Eigen::Vector3d::Zero()),
      joint_origins(model.joint_count(), Eigen::Vector3d::Zero()),
      body_coms(model.bodies().size(), Eigen::Vector3d::Zero()),
      subtree_coms(model.bodies().size(), Eigen::Vector3d::Zero()) {}

void forward_kinematics(const Model& model, Data& data, const Eigen::Isometry3d& base_pose,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  check_data(model, data);
  if (q.size() != model.joint_count())
    throw std::invalid_argument("q has " + std::to_string(q.size()) + " entries, the model " +
                                std::to_string(model.joint_count()) + " joints");
  const std::vector<Body>& bodies = model.bodies();
  const std::vector<Joint>& joints = model.joints();

  data.body_poses[kBaseBody] = base_pose;
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const Body& body = bodies[b];
    const Joint& joint = joints[body.joint];
    const Eigen::Isometry3d joint_frame = data.body_poses[body.parent] * joint.placement;
    data.joint_origins[body.joint] = joint_frame.translation();
    data.joint_axes[body.joint] = joint_frame.linear() * joint.axis;
    data.body_poses[b] = joint_frame * Eigen::AngleAxisd(q[body.joint], joint.axis);
  }
  for (std::size_t f = 0; f < model.frames().size(); ++f) {
    const Frame& frame = model.frames()[f];
    data.frame_poses[f] = data.body_poses[frame.body] * frame.placement;
  }

  // Subtree CoMs: first moments sum from the leaves up (children have larger indices than
  // their parent), then divide by the subtree masses.
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    data.body_coms[b] = data.body_poses[b] * bodies[b].inertia.com;
    data.subtree_coms[b] = bodies[b].inertia.mass * data.body_coms[b];
  }
  for (std::size_t b = bodies.size() - 1; b > 0; --b)
    data.subtree_coms[bodies[b].parent] += data.subtree_coms[b];
  for (std::size_t b = 0; b < bodies.size(); ++b)
    data.subtree_coms[b] /= model.subtree_mass(static_cast<BodyIndex>(b));
  data.com = data.subtree_coms[kBaseBody];
}

void frame_jacobian(const Model& model, const Data& data, FrameIndex frame,
                    Eigen::Ref<Eigen::MatrixXd> jacobian) {
  check_data(model, data);
  check_frame(model, frame);
  check_jacobian(model, jacobian, 6);
  const Eigen::Vector3d p = data.frame_poses[frame].translation();
  jacobian.setZero();
  jacobian.block<3, 3>(0, 0).setIdentity();
  jacobian.block<3, 3>(0, 3) = -skew(p - data.body_poses[kBaseBody].translation());
  jacobian.block<3, 3>(3, 3).setIdentity();
  for (BodyIndex b = model.frames()[frame].body; b != kBaseBody; b = model.bodies()[b].parent) {
    const JointIndex j = model.bodies()[b].joint;
    const Eigen::Vector3d& a = data.joint_axes[j];
    jacobian.block<3, 1>(0, kBaseDofs + j) = a.cross(p - data.joint_origins[j]);
    jacobian.block<3, 1>(3, kBaseDofs + j) = a;
  }
}

void com_jacobian(const Model& model, const Data& data, Eigen::Ref<Eigen::MatrixXd> jacobian) {
  check_data(model, data);
  check_jacobian(model, jacobian, 3);
  jacobian.block<3, 3>(0, 0).setIdentity();
  jacobian.block<3, 3>(0, 3) = -skew(data.com - data.body_poses[kBaseBody].translation());
  // Joint j moves the subtree of its child body: d(M c)/dq_j = m_sub a_j x (c_sub - o_j).
  for (std::size_t b = 1; b < model.bodies().size(); ++b) {
    const JointIndex j = model.bodies()[b].joint;
    const double share = model.subtree_mass(static_cast<BodyIndex>(b)) / model.total_mass();
    jacobian.col(kBaseDofs + j) =
        share * data.joint_axes[j].cross(data.subtree_coms[b] - data.joint_origins[j]);
  }
}

MassProperties subtree_mass_properties(const Model& model, const Data& data, FrameIndex frame) {
  check_data(model, data);
  check_frame(model, frame);
  const BodyIndex body = model.frames()[frame].body;
  return MassProperties{model.subtree_mass(body), data.subtree_coms[body]};
}

double joint_outboard_inertia(const Model& model, const Data& data, JointIndex joint) {
  check_data(model, data);
  if (joint < 0 || joint >= model.joint_count())
    throw std::out_of_range("joint index out of range");
  const Eigen::Vector3d& a = data.joint_axes[joint];
  const Eigen::Vector3d& o = data.joint_origins[joint];
  const BodyIndex first = model.joints()[joint].child;
  double inertia = 0.0;
  for (BodyIndex b = first; b < model.bodies()[first].subtree_end; ++b) {
    const BodyInertia& body = model.bodies()[b].inertia;
    const Eigen::Matrix3d& r = data.body_poses[b].linear();
    const Eigen::Vector3d a_body = r.transpose() * a;  // the axis in body axes
    inertia += a_body.dot(body.rotational * a_body) +
               body.mass * a.cross(data.body_coms[b] - o).squaredNorm();
  }
  return inertia;
}

Eigen::Isometry3d stance_base_pose(const Model& model, Data& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q, FrameIndex left_sole,
                                   FrameIndex right_sole) {
  check_frame(model, left_sole);
  check_frame(model, right_sole);
  forward_kinematics(model, data, Eigen::Isometry3d::Identity(), q);
  const Eigen::Isometry3d& left = data.frame_poses[left_sole];  // in the base frame
  const Eigen::Isometry3d& right = data.frame_poses[right_sole];
  Eigen::Isometry3d midpoint = Eigen::Isometry3d::Identity();  // X_B,mid
  midpoint.translation() = 0.5 * (left.translation() + right.translation());
  midpoint.linear() = Eigen::Quaterniond(left.linear())
                          .slerp(0.5, Eigen::Quaterniond(right.linear()))
                          .toRotationMatrix();
  const Eigen::Isometry3d base_pose = midpoint.inverse(Eigen::Isometry);  // X_W,mid = I
  forward_kinematics(model, data, base_pose, q);
  return base_pose;
}

}  // namespace lola::model
