// The prediction model (eq. (3)-(6)): statics, signs, and every partial derivative against
// central finite differences on random states of the same branch.
#include <gtest/gtest.h>

#include <random>

#include "lola/mpc_stabilizer/prediction_model.hpp"
#include "mpc_test_support.hpp"

namespace lola::mpc_stabilizer {
namespace {

ModelInputs standing_inputs(double x0 = 0.0, double x1 = 0.0) {
  ModelInputs in;
  in.body = {0.0, 0.0, 0.0, 0.9, 0.0, 0.0};
  in.feet[0] = {x0, 0.0, 0.0, 0.0, 0.0, 0.0};
  in.feet[1] = {x1, 0.0, 0.0, 0.0, 0.0, 0.0};
  return in;
}

TEST(PredictionModel, AFiniteFootHoldsALeanThatAPointFootCannot) {
  ModelParameters p = test::test_model();
  p.stabilization_kp = p.stabilization_kd = 0.0;  // no T_s: only the contacts hold it
  const PredictionModel point(p);
  p.contact_half_span = 0.11;
  const PredictionModel finite(p);
  const Eigen::Vector4d lean(test::static_z(p), 0.005, 0.0, 0.0);
  EXPECT_GT(point.acceleration(lean, standing_inputs())[1], 0.0);  // falls further
  ContactState contacts;
  EXPECT_LT(finite.acceleration(lean, standing_inputs(), &contacts)[1], 0.0);  // rights itself
  EXPECT_EQ(contacts.points, 0b1111);  // heel and toe of both feet still on the ground
}

TEST(PredictionModel, StandsStillAtItsStaticCompression) {
  const ModelParameters p = test::test_model();
  const PredictionModel model(p);
  ContactState contacts;
  const Eigen::Vector2d qdd =
      model.acceleration(Eigen::Vector4d(test::static_z(p), 0.0, 0.0, 0.0), standing_inputs(), &contacts);
  EXPECT_NEAR(qdd[0], 0.0, 1e-9);
  EXPECT_NEAR(qdd[1], 0.0, 1e-9);
  EXPECT_TRUE(contacts.active[0] && contacts.active[1]);
  EXPECT_NEAR(contacts.total_force(), model.total_mass() * p.gravity, 1e-6);
}

TEST(PredictionModel, FallsFreelyWithoutContact) {
  const ModelParameters p = test::test_model();
  const PredictionModel model(p);
  const Eigen::Vector2d qdd = model.acceleration(Eigen::Vector4d(0.05, 0.0, 0.0, 0.0), standing_inputs());
  EXPECT_NEAR(qdd[0], -p.gravity, 1e-9);
  EXPECT_NEAR(qdd[1], 0.0, 1e-9);
}

TEST(PredictionModel, LeaningForwardTheStabilizationPushesBackUntilItSaturates) {
  ModelParameters p = test::test_model();
  const PredictionModel model(p);
  ContactState small, large;
  // A small lean: T_s = -K_p phi restores it (and beats gravity, K_p > M g h).
  const Eigen::Vector2d a = model.acceleration(Eigen::Vector4d(test::static_z(p), 0.01, 0.0, 0.0),
                                               standing_inputs(), &small);
  EXPECT_FALSE(small.saturated);
  EXPECT_LT(small.stabilization_torque, 0.0);
  EXPECT_LT(a[1], 0.0);
  // A large lean: T_s is limited to d_edge * sum(lambda) and gravity wins.
  const Eigen::Vector2d b = model.acceleration(Eigen::Vector4d(test::static_z(p), 0.2, 0.0, 0.0),
                                               standing_inputs(), &large);
  EXPECT_TRUE(large.saturated);
  EXPECT_NEAR(large.stabilization_torque, -p.stabilization_lever * large.total_force(), 1e-9);
  EXPECT_GT(b[1], 0.0);
}

TEST(PredictionModel, TwoFeetApartGiveRotationalStiffness) {
  ModelParameters p = test::test_model();
  p.stabilization_kp = p.stabilization_kd = 0.0;  // no T_s: only the contacts hold it
  const PredictionModel model(p);
  const Eigen::Vector2d apart = model.acceleration(Eigen::Vector4d(test::static_z(p), 0.01, 0.0, 0.0),
                                                   standing_inputs(0.1, -0.1));
  const Eigen::Vector2d together = model.acceleration(Eigen::Vector4d(test::static_z(p), 0.01, 0.0, 0.0),
                                                      standing_inputs(0.0, 0.0));
  EXPECT_LT(apart[1], 0.0);     // k_c d^2 beats M g h
  EXPECT_GT(together[1], 0.0);  // a point foot: it falls
}

struct Sample {
  Eigen::Vector4d state;
  ModelInputs in;
};

Sample random_sample(std::mt19937& rng, const ModelParameters& p) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Sample s;
  s.state = {test::static_z(p) + 0.002 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 0.5 * u(rng)};
  s.in.body = {0.05 * u(rng), 0.3 * u(rng), 2.0 * u(rng), 0.9 + 0.05 * u(rng), 0.1 * u(rng), 0.5 * u(rng)};
  for (auto& f : s.in.feet)
    f = {0.15 * u(rng), 0.5 * u(rng), 3.0 * u(rng), 0.003 * (1.0 + u(rng)), 0.05 * u(rng), 0.5 * u(rng)};
  s.in.external_torque = 20.0 * u(rng);
  return s;
}

bool same_branch(const ContactState& a, const ContactState& b) {
  return a.points == b.points && a.saturated == b.saturated;
}

// Central difference of qddot along one perturbation; false if the branch changes.
template <class Perturb>
bool central_difference(const PredictionModel& model, const Sample& s, const ContactState& branch,
                        double eps, Perturb perturb, Eigen::Vector2d& out) {
  Sample plus = s, minus = s;
  perturb(plus, eps);
  perturb(minus, -eps);
  ContactState cp, cm;
  const Eigen::Vector2d ap = model.acceleration(plus.state, plus.in, &cp);
  const Eigen::Vector2d am = model.acceleration(minus.state, minus.in, &cm);
  if (!same_branch(cp, branch) || !same_branch(cm, branch)) return false;
  out = (ap - am) / (2.0 * eps);
  return true;
}

void expect_close(const Eigen::Vector2d& analytic, const Eigen::Vector2d& numeric, const char* what) {
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff() / scale, 1e-6)
      << what << ": analytic " << analytic.transpose() << " numeric " << numeric.transpose();
}

class PredictionModelPartials : public ::testing::TestWithParam<double> {};

// One contact per foot (the paper) and a finite foot (two contacts per foot).
INSTANTIATE_TEST_SUITE_P(ContactSpan, PredictionModelPartials, ::testing::Values(0.0, 0.11));

TEST_P(PredictionModelPartials, MatchCentralFiniteDifferences) {
  ModelParameters p = test::test_model();
  p.contact_half_span = GetParam();
  const PredictionModel model(p);
  std::mt19937 rng(5);
  int checked = 0, saturated = 0, single = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Sample s = random_sample(rng, p);
    ModelPartials d;
    ContactState branch;
    model.acceleration(s.state, s.in, d, &branch);
    if (branch.saturated) ++saturated;
    if (branch.active[0] != branch.active[1]) ++single;
    Eigen::Vector2d fd;
    for (int i = 0; i < 4; ++i) {
      const double eps = i < 2 ? 1e-7 : 1e-6;
      if (central_difference(model, s, branch, eps, [i](Sample& x, double e) { x.state[i] += e; }, fd)) {
        expect_close(d.state.col(i), fd, "state");
        ++checked;
      }
    }
    for (int j = 0; j < 3; ++j) {
      for (int c = 0; c < 3; ++c) {
        const auto perturb = [j, c](Sample& x, double e) {
          MassMotion& m = j == 0 ? x.in.body : x.in.feet[static_cast<std::size_t>(j - 1)];
          (c == 0 ? m.x : c == 1 ? m.xd : m.xdd) += e;
        };
        if (central_difference(model, s, branch, 1e-7, perturb, fd)) {
          expect_close(d.mass[static_cast<std::size_t>(j)].col(c), fd, "mass");
          ++checked;
        }
      }
    }
    if (central_difference(model, s, branch, 1e-4, [](Sample& x, double e) { x.in.external_torque += e; }, fd))
      expect_close(d.torque, fd, "torque");
  }
  EXPECT_GT(checked, 300 * 13 * 9 / 10);  // nearly every partial was checked
  EXPECT_GT(saturated, 10);               // both branches of T_s were exercised
  EXPECT_GT(single, 10);                  // and single contacts
}

}  // namespace
}  // namespace lola::mpc_stabilizer
