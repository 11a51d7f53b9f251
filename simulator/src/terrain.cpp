#include "terrain.hpp"

#include <algorithm>
#include <stdexcept>

namespace lola::sim {

Terrain::Terrain(const TerrainConfig& config) : config_(config) {
  if (config.type == "flat") {
    type_ = Type::kFlat;
  } else if (config.type == "step") {
    type_ = Type::kStep;
  } else if (config.type == "soft") {
    type_ = Type::kSoft;
    if (!(config.soft_end > config.soft_begin))
      throw std::invalid_argument("terrain: soft_end must be greater than soft_begin");
  } else {
    throw std::invalid_argument("terrain: unknown type '" + config.type + "'");
  }
}

double Terrain::height(double x, double /*y*/) const {
  return type_ == Type::kStep && x >= config_.step_distance ? config_.step_height : 0.0;
}

double Terrain::max_height() const {
  return type_ == Type::kStep ? std::max(0.0, config_.step_height) : 0.0;
}

double Terrain::stiffness_scale(double x, double /*y*/) const {
  const bool soft = type_ == Type::kSoft && x >= config_.soft_begin && x <= config_.soft_end;
  return soft ? config_.soft_stiffness_scale : 1.0;
}

bool Terrain::contact(const Eigen::Vector3d& p, GroundContact& contact) const {
  contact.depth = height(p.x(), p.y()) - p.z();
  contact.normal = Eigen::Vector3d::UnitZ();
  contact.stiffness_scale = stiffness_scale(p.x(), p.y());
  if (type_ == Type::kStep && config_.step_height != 0.0) {
    // Inside the raised side's block (z between the two floors): the riser may be nearer.
    const bool step_up = config_.step_height > 0.0;
    const double upper = std::max(0.0, config_.step_height);
    const double lower = std::min(0.0, config_.step_height);
    const double into_raised_side =
        step_up ? p.x() - config_.step_distance : config_.step_distance - p.x();
    if (into_raised_side >= 0.0 && p.z() < upper && p.z() > lower &&
        into_raised_side < upper - p.z()) {
      contact.depth = into_raised_side;
      contact.normal = Eigen::Vector3d(step_up ? -1.0 : 1.0, 0.0, 0.0);
    }
  }
  return contact.depth > 0.0;
}

}  // namespace lola::sim
