#include "lola/mpc_stabilizer/prediction_model.hpp"

#include <cmath>

#include "prediction_model_equations.hpp"

namespace lola::mpc_stabilizer {

Eigen::Vector2d PredictionModel::acceleration(const Eigen::Vector4d& s, const ModelInputs& in,
                                              ContactState* contacts) const {
  return evaluate<false>(s, in, nullptr, contacts);
}

Eigen::Vector2d PredictionModel::acceleration(const Eigen::Vector4d& s, const ModelInputs& in,
                                              ModelPartials& d, ContactState* contacts) const {
  return evaluate<true>(s, in, &d, contacts);
}

Eigen::Vector2d PredictionModel::com_error(const Eigen::Vector4d& st, const ModelInputs& in) const {
  const double phi = st[1], w = st[3];
  const double c = std::cos(phi), s = std::sin(phi);
  const MassMotion* motion[3] = {&in.body, &in.feet[0], &in.feet[1]};
  const double mass[3] = {p_.body_mass, p_.foot_mass, p_.foot_mass};
  double dx = 0.0, dv = 0.0;
  for (int j = 0; j < 3; ++j) {
    const MassMotion& m = *motion[j];
    // p_x = x c + zeta s; its rate xd c + zetad s + w (-x s + zeta c).
    dx += mass[j] * (m.x * c + m.zeta * s - m.x);
    dv += mass[j] * (m.xd * c + m.zetad * s + w * (-m.x * s + m.zeta * c) - m.xd);
  }
  return Eigen::Vector2d(dx, dv) / total_mass();
}

template Eigen::Vector2d PredictionModel::evaluate<true>(const Eigen::Vector4d&, const ModelInputs&,
                                                         ModelPartials*, ContactState*) const;
template Eigen::Vector2d PredictionModel::evaluate<false>(const Eigen::Vector4d&, const ModelInputs&,
                                                          ModelPartials*, ContactState*) const;

}  // namespace lola::mpc_stabilizer
