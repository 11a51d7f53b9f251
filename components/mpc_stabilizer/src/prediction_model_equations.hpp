// The prediction model's equations (PredictionModel::evaluate, prediction_model.hpp), inline:
// included by prediction_model.cpp and by the solver, whose Euler loop then inlines them (no
// call and no materialized ModelInputs per step; the same arithmetic either way).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "lola/mpc_stabilizer/prediction_model.hpp"

namespace lola::mpc_stabilizer {
namespace detail {

// Per mass, with c = cos(phi), s = sin(phi), w = phidot (derivation in the README):
//   a = -x s + zeta c, b = -x c - zeta s           (p_z - z and -p_x)
//   va = -xd s + zetad c, vb = -xd c - zetad s      (their rates at fixed phi)
//   alpha_x = xdd c + zetadd s + 2 w va + w^2 b     (p_x'' without the qddot terms)
//   alpha_z = -xdd s + zetadd c + 2 w vb - w^2 a    (p_z'' without the qddot terms)
// Jacobian of p w.r.t. q: [[0, a], [1, b]], so
//   M += m [[1, b], [b, x^2 + zeta^2]],  h += m [alpha_z + g, a alpha_x + b (alpha_z + g)].
// Summed over the masses these need only the mass moments S_v = sum m v (v = x, zeta and their
// rates), since a, b, va, vb are linear in them at fixed phi, and, with
//   a c - b s = zeta, a s + b c = -x, a va + b vb = x xd + zeta zetad, a b - b a = 0,
//   a alpha_x + b alpha_z = xdd zeta - zetadd x + 2 w (x xd + zeta zetad):
//   M01 = -c S_x - s S_zeta,  M11 = Theta + sum m (x^2 + zeta^2),
//   h_z = -s S_xdd + c S_zetadd + 2 w (-c S_xd - s S_zetad) - w^2 (-s S_x + c S_zeta) + M g,
//   h_phi = sum m (xdd zeta - zetadd x) + 2 w sum m (x xd + zeta zetad) + g M01.
// The sums do not depend on the state, so only these few terms wait for sin/cos: the
// prediction evaluates M and h this way (about half the arithmetic of summing per mass); the
// partials below still go mass by mass.
struct MassMoments {
  double x = 0.0, zeta = 0.0, xd = 0.0, zetad = 0.0, xdd = 0.0, zetadd = 0.0;
  double radius2 = 0.0;   // sum m (x^2 + zeta^2)
  double torque = 0.0;    // sum m (xdd zeta - zetadd x)
  double coriolis = 0.0;  // sum m (x xd + zeta zetad)
  void add(double m, const MassMotion& v) {
    const double mx = m * v.x, mz = m * v.zeta;
    x += mx;
    zeta += mz;
    xd += m * v.xd;
    zetad += m * v.zetad;
    xdd += m * v.xdd;
    zetadd += m * v.zetadd;
    radius2 += mx * v.x + mz * v.zeta;
    torque += m * (v.xdd * v.zeta - v.zetadd * v.x);
    coriolis += mx * v.xd + mz * v.zetad;
  }
};

struct MassTerms {
  double a, b, va, vb, ax, az;
};

inline MassTerms terms(const MassMotion& m, double c, double s, double w) {
  MassTerms t;
  t.a = -m.x * s + m.zeta * c;
  t.b = -m.x * c - m.zeta * s;
  t.va = -m.xd * s + m.zetad * c;
  t.vb = -m.xd * c - m.zetad * s;
  t.ax = m.xdd * c + m.zetadd * s + 2.0 * w * t.va + w * w * t.b;
  t.az = -m.xdd * s + m.zetadd * c + 2.0 * w * t.vb - w * w * t.a;
  return t;
}

}  // namespace detail

template <bool kPartials>
inline Eigen::Vector2d PredictionModel::evaluate(const Eigen::Vector4d& st, const ModelInputs& in,
                                                 ModelPartials* d, ContactState* contacts) const {
  const double phi = st[1], zd = st[2], w = st[3];
  const double c = std::cos(phi), s = std::sin(phi);
  const double g = p_.gravity;
  const MassMotion* motion[3] = {&in.body, &in.feet[0], &in.feet[1]};
  const double mass[3] = {p_.body_mass, p_.foot_mass, p_.foot_mass};

  // Mass matrix M = [[m00, m01], [m01, m11]] and h from the mass moments (header comment).
  detail::MassMoments S;
  for (int j = 0; j < 3; ++j)
    S.add(mass[j], *motion[j]);
  const double m00 = mass[0] + mass[1] + mass[2];
  const double m01 = -c * S.x - s * S.zeta;
  const double m11 = p_.body_inertia + S.radius2;
  const double hz = -s * S.xdd + c * S.zetadd + 2.0 * w * (-c * S.xd - s * S.zetad) -
                    w * w * (-s * S.x + c * S.zeta) + m00 * g;
  const double hp = S.torque + 2.0 * w * S.coriolis + g * m01;
  detail::MassTerms t[3];
  for (int i = 0; i < 2; ++i) {  // the feet's terms, for their contacts
    const MassMotion& f = *motion[1 + i];
    t[1 + i].a = -f.x * s + f.zeta * c;
    t[1 + i].b = -f.x * c - f.zeta * s;
    t[1 + i].va = -f.xd * s + f.zetad * c;
  }
  // Partials of r = lambda_p + T - h (2 rows) and of M: per variable.
  // State variables: 0 z, 1 phi, 2 zdot, 3 phidot. dM only w.r.t. phi and each x_j.
  Eigen::Matrix<double, 2, 4> dr_state = Eigen::Matrix<double, 2, 4>::Zero();
  Eigen::Matrix<double, 2, 3> dr_mass[3];
  double dm01_dphi = 0.0;
  for (int j = 0; kPartials && j < 3; ++j) {
    const MassMotion& mm = *motion[j];
    const double m = mass[j];
    t[j] = detail::terms(mm, c, s, w);
    const detail::MassTerms& tj = t[j];
    if constexpr (kPartials) {
      dm01_dphi += -m * tj.a;
      // d h / d phi: dh_z = -m alpha_x, dh_phi = -m g a.
      dr_state(0, 1) -= -m * tj.ax;
      dr_state(1, 1) -= -m * g * tj.a;
      // d h / d phidot: dh_z = m (2 vb - 2 w a), dh_phi = 2 m (a va + b vb).
      dr_state(0, 3) -= m * (2.0 * tj.vb - 2.0 * w * tj.a);
      dr_state(1, 3) -= 2.0 * m * (tj.a * tj.va + tj.b * tj.vb);
      // d h / d (x, xd, xdd) of this mass.
      dr_mass[j].setZero();
      dr_mass[j](0, 0) = -(m * w * w * s);
      dr_mass[j](1, 0) = -(m * (-s * tj.ax - c * (tj.az + g) - w * w * mm.zeta));
      dr_mass[j](0, 1) = -(-2.0 * m * w * c);
      dr_mass[j](1, 1) = -(2.0 * m * w * mm.x);
      dr_mass[j](0, 2) = -(-m * s);
      dr_mass[j](1, 2) = -(m * mm.zeta);
    }
  }

  // Contacts (eq. (3), (6)).
  const double k = p_.contact_stiffness, dc = p_.contact_damping;
  double r0 = -hz, r1 = -hp, total = 0.0;
  Eigen::Matrix<double, 1, 4> dtotal_state = Eigen::Matrix<double, 1, 4>::Zero();
  Eigen::Matrix<double, 1, 3> dtotal_mass[3];
  for (auto& v : dtotal_mass)
    v.setZero();
  ContactState cs;
  const bool two = p_.contact_half_span > 0.0;
  for (int i = 0; i < 2; ++i) {
    const detail::MassTerms& tf = t[1 + i];
    for (int j = 0; j < (two ? 2 : 1); ++j) {
      // The contact point at x_i + delta: a and b shift, their rates do not.
      const double delta = two ? (j == 0 ? -p_.contact_half_span : p_.contact_half_span) : 0.0;
      const double a = tf.a - delta * s, b = tf.b - delta * c;
      const double dz = st[0] + a;
      const double dzd = zd + tf.va + w * b;
      const double force = -k * (dz - p_.contact_rest_length) - dc * dzd;
      if (force <= 0.0) continue;
      cs.active[i] = true;
      cs.points = static_cast<uint8_t>(cs.points | (1u << (2 * i + j)));
      cs.force[i] += force;
      total += force;
      r0 += force;
      r1 += force * b;
      if constexpr (kPartials) {
        // d lambda / d[z, phi, zdot, phidot] and / d(x, xd, xdd) of this foot.
        const Eigen::Matrix<double, 1, 4> dl(-k, -k * b - dc * (tf.vb - w * a), -dc, -dc * b);
        const Eigen::Matrix<double, 1, 3> dlm(k * s + dc * w * c, dc * s, 0.0);
        dr_state.row(0) += dl;
        dr_state.row(1) += b * dl;
        dr_state(1, 1) += force * (-a);  // d b / d phi = -a
        dr_mass[1 + i].row(0) += dlm;
        dr_mass[1 + i].row(1) += b * dlm;
        dr_mass[1 + i](1, 0) += force * (-c);  // d b / d x = -c
        dtotal_state += dl;
        dtotal_mass[1 + i] += dlm;
      }
    }
  }

  // Local stabilization torque, saturated at the finite foot's limit.
  const double raw = -p_.stabilization_kp * phi - p_.stabilization_kd * w;
  const double limit = p_.stabilization_lever * total;
  double torque = raw;
  if (std::abs(raw) > limit) {
    const double sign = raw > 0.0 ? 1.0 : -1.0;
    torque = sign * limit;
    cs.saturated = true;
    if constexpr (kPartials) {
      dr_state.row(1) += sign * p_.stabilization_lever * dtotal_state;
      for (int j = 0; j < 3; ++j)
        dr_mass[j].row(1) += sign * p_.stabilization_lever * dtotal_mass[j];
    }
  } else if constexpr (kPartials) {
    dr_state(1, 1) += -p_.stabilization_kp;
    dr_state(1, 3) += -p_.stabilization_kd;
  }
  cs.stabilization_torque = torque;
  r1 += torque + in.external_torque;

  const double det = m00 * m11 - m01 * m01;
  const double i00 = m11 / det, i01 = -m01 / det, i11 = m00 / det;
  const Eigen::Vector2d qdd(i00 * r0 + i01 * r1, i01 * r0 + i11 * r1);
  if (contacts) *contacts = cs;
  if constexpr (kPartials) {
    Eigen::Matrix2d inv;
    inv << i00, i01, i01, i11;
    // d qdd = M^-1 (dr - dM qdd).
    Eigen::Matrix<double, 2, 4> rhs = dr_state;
    rhs(0, 1) -= dm01_dphi * qdd[1];
    rhs(1, 1) -= dm01_dphi * qdd[0];
    d->state = inv * rhs;
    for (int j = 0; j < 3; ++j) {
      Eigen::Matrix<double, 2, 3> r = dr_mass[j];
      // dM / dx_j = m_j [[0, -c], [-c, 2 x_j]].
      const double m = mass[j];
      r(0, 0) -= -m * c * qdd[1];
      r(1, 0) -= -m * c * qdd[0] + 2.0 * m * motion[j]->x * qdd[1];
      d->mass[j] = inv * r;
    }
    d->torque = inv.col(1);
  }
  return qdd;
}

}  // namespace lola::mpc_stabilizer
