// The EKF of one direction (lola/observer/inclination_observer.hpp): its Jacobians against
// central finite differences, initialization and validity, rejection of non-finite input,
// the frame shift, and the filter against the prediction model as the truth (integrated ten
// times finer, the configured IMU noise): a push and a constant external torque.
#include "lola/observer/inclination_observer.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "lola/observer/biped_observer.hpp"
#include "observer_test_support.hpp"

namespace lola::observer {
namespace {

namespace mpc = lola::mpc_stabilizer;

mpc::ModelParameters sagittal() {
  return DirectionModels::defaults(0.11);
}

double static_z(const mpc::ModelParameters& p) {
  return -(p.body_mass + 2.0 * p.foot_mass) * p.gravity / (2.0 * p.contact_stiffness);
}

mpc::ModelInputs inputs(double x0, double x1, double zeta1 = 0.0) {
  mpc::ModelInputs in;
  in.body = {0.01, 0.05, 0.3, 0.9, -0.02, 0.4};
  in.feet[0] = {x0, 0.02, -0.1, 0.0, 0.0, 0.0};
  in.feet[1] = {x1, -0.03, 0.2, zeta1, 0.1, -1.0};
  return in;
}

// Central differences of the Euler step and of h_F, on states whose branch (active contacts,
// saturation) is the same at +-eps.
TEST(InclinationObserver, JacobiansMatchFiniteDifferences) {
  const InclinationObserver o(sagittal(), FilterConfig{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const mpc::ModelInputs in = inputs(0.05 * u(rng), 0.05 * u(rng), trial % 3 == 0 ? 0.002 : 0.0);
    State x;
    x << static_z(sagittal()) * (1.0 + 0.5 * u(rng)), 0.03 * u(rng), 0.02 * u(rng), 0.2 * u(rng),
        30.0 * u(rng);
    StateJacobian f;
    MeasurementRow row;
    o.transition(x, in, &f);
    o.force_measurement(x, in, &row);
    const double eps[5] = {1e-8, 1e-8, 1e-7, 1e-7, 1e-5};
    bool same_branch = true;
    StateJacobian fd;
    MeasurementRow rd;
    for (int j = 0; j < 5; ++j) {
      State xp = x, xm = x;
      xp[j] += eps[j];
      xm[j] -= eps[j];
      mpc::ContactState cp, cm, c0;
      mpc::ModelInputs a = in;
      a.external_torque = x[kDisturbance];
      o.model().acceleration(x.head<4>(), a, &c0);
      a.external_torque = xp[kDisturbance];
      o.model().acceleration(xp.head<4>(), a, &cp);
      a.external_torque = xm[kDisturbance];
      o.model().acceleration(xm.head<4>(), a, &cm);
      if (cp.active != c0.active || cm.active != c0.active || cp.saturated != c0.saturated ||
          cm.saturated != c0.saturated)
        same_branch = false;
      fd.col(j) = (o.transition(xp, in) - o.transition(xm, in)) / (2.0 * eps[j]);
      rd(j) = (o.force_measurement(xp, in) - o.force_measurement(xm, in)) / (2.0 * eps[j]);
    }
    if (!same_branch) continue;
    ++checked;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        EXPECT_NEAR(f(i, j), fd(i, j), 1e-6 * (1.0 + std::abs(fd(i, j))))
            << "F(" << i << "," << j << ")";
    for (int j = 0; j < 5; ++j)
      EXPECT_NEAR(row(j), rd(j), 1e-5 * (1.0 + std::abs(rd(j)))) << "H_F(" << j << ")";
  }
  EXPECT_GT(checked, 100);
}

TEST(InclinationObserver, InitializesAtTheStaticCompressionAndSettles) {
  FilterConfig config;
  config.settle_s = 0.005;
  InclinationObserver o(sagittal(), config);
  EXPECT_EQ(o.validity(), Validity::kUninitialized);
  EXPECT_FALSE(o.valid());
  const mpc::ModelParameters p = sagittal();
  mpc::ModelInputs in;
  in.body.zeta = 0.9;
  Measurement m;
  m.normal_force = (p.body_mass) * p.gravity;  // the sensors carry all but the feet
  EXPECT_EQ(o.step(m, in), Validity::kSettling);
  EXPECT_NEAR(o.state()[kZ], static_z(p), 1e-12);
  EXPECT_NEAR(o.force_measurement(o.state(), in), m.normal_force, 1e-9);
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(o.step(m, in), Validity::kSettling);
  EXPECT_EQ(o.step(m, in), Validity::kValid);
  EXPECT_TRUE(o.valid());
  // Standing still it stays where it is.
  for (int k = 0; k < 1000; ++k)
    o.step(m, in);
  EXPECT_NEAR(o.state()[kZ], static_z(p), 1e-7);
  EXPECT_NEAR(o.state()[kPhi], 0.0, 1e-9);
  EXPECT_NEAR(o.state()[kDisturbance], 0.0, 1e-3);
  o.reset();
  EXPECT_EQ(o.validity(), Validity::kReset);
  EXPECT_FALSE(o.initialized());
}

TEST(InclinationObserver, InitializesOnOneFootAndInTheAir) {
  InclinationObserver o(sagittal(), FilterConfig{});
  const mpc::ModelParameters p = sagittal();
  mpc::ModelInputs in;
  in.body.zeta = 0.9;
  in.feet[1].zeta = 0.03;  // in the air
  Measurement m;
  m.normal_force = p.body_mass * p.gravity;
  o.step(m, in);
  EXPECT_NEAR(o.state()[kZ], -(p.body_mass + 2 * p.foot_mass) * p.gravity / p.contact_stiffness,
              1e-12);
  EXPECT_NEAR(o.force_measurement(o.state(), in), m.normal_force, 1e-9);
  o.reset();
  m.normal_force = -2.0 * p.foot_mass * p.gravity;  // nothing carried: just touching
  o.step(m, in);
  EXPECT_NEAR(o.state()[kZ], 0.0, 1e-12);
}

TEST(InclinationObserver, RejectsNonFiniteInputAndStartsAgain) {
  FilterConfig config;
  config.settle_s = 0.0;
  InclinationObserver o(sagittal(), config);
  const mpc::ModelParameters p = sagittal();
  mpc::ModelInputs in;
  in.body.zeta = 0.9;
  Measurement m;
  m.normal_force = p.body_mass * p.gravity;
  m.inclination = 0.01;
  for (int k = 0; k < 10; ++k)
    o.step(m, in);
  ASSERT_TRUE(o.valid());
  for (int which = 0; which < 4; ++which) {
    for (int k = 0; k < 10; ++k)
      o.step(m, in);
    const State before = o.state();
    Measurement bad = m;
    mpc::ModelInputs bad_in = in;
    if (which == 0) bad.inclination = std::nan("");
    if (which == 1) bad.rate = std::numeric_limits<double>::infinity();
    if (which == 2) bad.normal_force = std::nan("");
    if (which == 3) bad_in.feet[1].xd = std::nan("");
    EXPECT_EQ(o.step(bad, bad_in), Validity::kNonFiniteInput) << which;
    EXPECT_FALSE(o.valid());
    EXPECT_TRUE(o.state().allFinite());
    EXPECT_TRUE(o.covariance().allFinite());
    EXPECT_EQ(o.state(), before);                // not used
    EXPECT_EQ(o.step(m, in), Validity::kValid);  // starts again from the next one
    EXPECT_NEAR(o.state()[kPhi], 0.01, 1e-12);
  }
  // A NaN the filter does not use (the IMU marked invalid) is no reason to stop.
  Measurement no_imu = m;
  no_imu.use_inclination = false;
  no_imu.inclination = std::nan("");
  EXPECT_EQ(o.step(no_imu, in), Validity::kNoInclination);
  EXPECT_TRUE(o.state().allFinite());
  EXPECT_EQ(o.step(m, in), Validity::kValid);
}

// The same physical state in a frame whose origin moved by dx: the contact forces (and the
// whole force measurement) are the same.
TEST(InclinationObserver, ShiftingTheOriginKeepsThePhysicalState) {
  InclinationObserver o(sagittal(), FilterConfig{});
  mpc::ModelInputs in = inputs(0.02, -0.03);
  Measurement m;
  m.inclination = 0.02;
  m.rate = 0.3;
  m.normal_force = 500.0;
  o.step(m, in);
  const State x = o.state();
  const double f = o.force_measurement(x, in);
  const double dx = 0.04;
  o.shift_origin(dx);
  mpc::ModelInputs shifted = in;
  shifted.body.x -= dx;
  for (auto& foot : shifted.feet)
    foot.x -= dx;
  // The contacts are kinematic: the same to rounding. The force measurement's inertia
  // term follows the model's dynamics, whose horizontal constraint is at the origin (the
  // paper's model neglects horizontal translation): nearly the same.
  const auto contact_forces = [&](const State& s, mpc::ModelInputs u) {
    mpc::ContactState cs;
    u.external_torque = s[kDisturbance];
    o.model().acceleration(s.head<4>(), u, &cs);
    return cs.total_force();
  };
  EXPECT_NEAR(contact_forces(o.state(), shifted), contact_forces(x, in), 1e-8);
  EXPECT_NEAR(o.force_measurement(o.state(), shifted), f, 1e-3);
  EXPECT_EQ(o.state()[kPhi], x[kPhi]);
}

// The test's lag measure on a push-like response delayed by a known number of samples.
TEST(LagBySamples, FindsAKnownDelay) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> truth, late, early;
  for (int k = 0; k < 1000; ++k) {
    const auto response = [](double t) {
      return t < 0.3 ? 0.0 : 0.02 * std::exp(-3.0 * (t - 0.3)) * std::sin(8.0 * (t - 0.3));
    };
    const double t = 1e-3 * k;
    truth.push_back(response(t));
    late.push_back(response(t - 0.003) + 1e-5 * n(rng));
    early.push_back(response(t + 0.0015) + 1e-5 * n(rng));
  }
  EXPECT_NEAR(test::lag_samples(late, truth, 100, 900, 20), 3.0, 0.1);
  EXPECT_NEAR(test::lag_samples(early, truth, 100, 900, 20), -1.5, 0.1);
  EXPECT_NEAR(test::lag_samples(truth, truth, 100, 900, 20), 0.0, 0.01);
}

struct Trace {
  std::vector<double> phi, phi_m, phi_hat, d_hat, z, z_hat;
};

// The model as the robot: stepping in place (the contact switches), a push torque, noise as
// config/robot's IMU (1e-3 rad, 1e-3 rad/s) and two sole sensors (0.5 N each).
Trace simulate(double push_torque, double constant_torque, unsigned seed) {
  const mpc::ModelParameters p = sagittal();
  FilterConfig config;
  InclinationObserver o(p, config);
  test::ModelTruth truth(p);
  test::Motion motion;
  truth.s << static_z(p), 0.0, 0.0, 0.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Trace r;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * 1e-3;
    const double torque = constant_torque + (t >= 2.0 && t < 2.1 ? push_torque : 0.0);
    Measurement m;
    m.inclination = truth.s[1] + 1e-3 * n(rng);
    m.rate = truth.s[3] + 1e-3 * n(rng);
    m.normal_force = truth.sole_forces(o, motion, t, torque) + std::sqrt(2.0) * 0.5 * n(rng);
    o.step(m, motion.at(t));
    r.phi.push_back(truth.s[1]);
    r.phi_m.push_back(m.inclination);
    r.phi_hat.push_back(o.state()[kPhi]);
    r.d_hat.push_back(o.state()[kDisturbance]);
    r.z.push_back(truth.s[0]);
    r.z_hat.push_back(o.state()[kZ]);
    truth.step(motion, t, torque);
  }
  return r;
}

TEST(InclinationObserver, DuringAPushTheEstimateBeatsTheMeasurementAndDoesNotLag) {
  const Trace r = simulate(60.0, 0.0, 5);
  const std::size_t from = 1900, to = 2600;  // the push at 2.0 s and the recovery
  double peak = 0.0;
  for (std::size_t i = from; i < to; ++i)
    peak = std::max(peak, std::abs(r.phi[i]));
  const double e_hat = test::rms(r.phi_hat, r.phi, from, to),
               e_m = test::rms(r.phi_m, r.phi, from, to);
  const double lag = test::lag_samples(r.phi_hat, r.phi, from, to, 20);
  std::printf(
      "model truth, push: peak |phi| %.4f rad; rms(phi_hat - phi) %.2e, rms(phi_m - phi) %.2e rad; "
      "lag %.2f ms; rms z error %.2e m\n",
      peak, e_hat, e_m, lag, test::rms(r.z_hat, r.z, from, to));
  EXPECT_GT(peak, 0.005);  // the push is visible
  EXPECT_LT(e_hat, 0.5 * e_m);
  EXPECT_LT(std::abs(lag), 2.0);
  EXPECT_LT(test::rms(r.z_hat, r.z, 500, 4000), 5e-5);
}

TEST(InclinationObserver, EstimatesAConstantExternalTorque) {
  const double torque = 15.0;
  const Trace r = simulate(0.0, torque, 7);
  double mean = 0.0, square = 0.0;
  for (std::size_t i = 1000; i < 4000; ++i) {
    mean += r.d_hat[i] / 3000.0;
    square += (r.d_hat[i] - torque) * (r.d_hat[i] - torque) / 3000.0;
  }
  std::printf(
      "constant torque %.1f N m while stepping: mean d_hat %.2f N m, rms error %.2f N m (1 to 4 "
      "s)\n",
      torque, mean, std::sqrt(square));
  EXPECT_NEAR(mean, torque, 0.5);
  EXPECT_LT(std::sqrt(square), 0.25 * torque);
}

}  // namespace
}  // namespace lola::observer
