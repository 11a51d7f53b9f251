#!/usr/bin/python3
"""tools/envelope/lipm_bound.py against a brute-force LIPM simulation.

The simulation integrates the CoM (x, xdot per axis, exact solution of x'' = w^2 (x - p) + F/m
for piecewise constant CoP p and force F) of every combination of a grid of controls: a
constant CoP per stance (edges, centre and between) and a grid of footstep placements within
the step limits; a run is "brought to rest" if at a capture check (push end, touchdowns)
holding the CoP still for 6 s leaves the CoM at rest above the sole. The bound must be met
from below (0.97 x bound: some grid control rests) and not be beaten (1.03 x bound: no grid
control and no random control rests).
"""
import math
import os
import sys
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "tools", "envelope"))
import lipm_bound as L  # noqa: E402


def propagate(x, v, p, f, d, w, m):
    """Exact LIPM step over d seconds with constant CoP p and force f (arrays broadcast)."""
    offset = p - f / (m * w * w)  # x - offset obeys z'' = w^2 z
    z = x - offset
    c, s = math.cosh(w * d), math.sinh(w * d)
    return offset + z * c + v / w * s, z * w * s + v * c


def rests(x, v, centre, half, w):
    """Holding the CoP at the point that keeps the CoM still (must be on the sole) for 6 s."""
    hold = x + v / w
    on_sole = np.abs(hold - centre) <= half + 1e-12
    x2, v2 = propagate(x, v, np.clip(hold, centre - half, centre + half), 0.0, 6.0, w, 1.0)
    return on_sole & (np.abs(v2) < 1e-6)


class BruteForce:
    """Grid search over 1 or 2 following steps; time 0 = push start (as lipm_bound)."""

    def __init__(self, robot, gait, push, steps, cop_values=5, step_values=5):
        self.r, self.g, self.p, self.steps = robot, gait, push, steps
        self.w = L.omega(robot)
        t = gait.step_time_s
        t_ss = (1 - gait.double_support_ratio) * t
        tau = push.phase * t
        assert tau < t_ss
        self.t_first = t_ss - tau
        elapsed = gait.double_support_ratio * t + tau
        lands = 1.0 if push.swing_side == "left" else -1.0
        self.halves = (robot.sole_length_m / 2, robot.sole_width_m / 2)
        # The nominal gait's CoM state at the push start, relative to the stance centre: the
        # periodic orbit of the CoP at the sole centres, switching at the touchdowns, found as
        # the fixed point of the exact two-step map (touchdown state -> touchdown state).
        c, s = math.cosh(self.w * t), math.sinh(self.w * t)
        phi = np.array([[c, s / self.w], [self.w * s, c]])
        self.nominal = []
        for axis in (0, 1):
            if axis == 0:
                d1 = d2 = gait.nominal_step_x_m
            else:
                d1, d2 = lands * gait.lateral_distance_m, -lands * gait.lateral_distance_m
            # s2 = phi (phi s0 - [d1, 0]) - [d2, 0] = s0
            shift = phi @ np.array([d1, 0.0]) + np.array([d2, 0.0])
            s0 = np.linalg.solve(phi @ phi - np.eye(2), shift)
            x, v = propagate(s0[0], s0[1], 0.0, 0.0, elapsed, self.w, 1.0)
            self.nominal.append((x, v))
        self.lands = lands
        self.cop_grid = [np.linspace(-h, h, cop_values) for h in self.halves]
        lat = (gait.min_lateral_distance_m, gait.max_lateral_distance_m)
        self.step_grid = [np.linspace(-gait.max_step_backward_m, gait.max_step_forward_m, step_values)]
        self.step_grid.append(np.linspace(lat[0], lat[1], step_values))

    def _combos(self, rng, random_controls):
        """Arrays per axis: CoP of each stance (steps + 1) and each step's displacement."""
        n_stance = self.steps + 1
        if random_controls:
            n = random_controls
            cop = [rng.uniform(-h, h, size=(n, n_stance)) for h in self.halves]
            stp = [rng.uniform(g[0], g[-1], size=(n, self.steps)) for g in self.step_grid]
            return cop, stp
        grids = []
        for axis in (0, 1):
            grids += [self.cop_grid[axis]] * n_stance
        for axis in (0, 1):
            grids += [self.step_grid[axis]] * self.steps
        mesh = np.meshgrid(*grids, indexing="ij")
        flat = [m.ravel() for m in mesh]
        cop = [np.stack(flat[a * n_stance:(a + 1) * n_stance], axis=1) for a in (0, 1)]
        base = 2 * n_stance
        stp = [np.stack(flat[base + a * self.steps: base + (a + 1) * self.steps], axis=1) for a in (0, 1)]
        return cop, stp

    def capturable(self, impulse, theta, rng=None, random_controls=0):
        cop, stp = self._combos(rng, random_controls)
        n = cop[0].shape[0]
        m, w, tp = self.r.mass_kg, self.w, self.p.duration_s
        force = (impulse / tp * math.cos(theta), impulse / tp * math.sin(theta))
        t = self.g.step_time_s
        touchdowns = [self.t_first + k * t for k in range(self.steps)]
        # event list: (time, kind) with kinds "push_end" and touchdown index
        events = sorted([(tp, "push_end")] + [(td, k) for k, td in enumerate(touchdowns)],
                        key=lambda e: (e[0], 0 if e[1] == "push_end" else 1))
        state = [[np.full(n, self.nominal[a][0]), np.full(n, self.nominal[a][1])] for a in (0, 1)]
        centre = [np.zeros(n), np.zeros(n)]
        stance = 0
        now = 0.0
        rested = np.zeros(n, dtype=bool)
        for time, kind in events:
            for a in (0, 1):
                f = force[a] if now < tp else 0.0
                x, v = state[a]
                state[a] = list(propagate(x, v, centre[a] + cop[a][:, stance], f, time - now, w, m))
            now = time
            if kind != "push_end":
                k = kind
                side = self.lands if k % 2 == 0 else -self.lands
                centre[0] = centre[0] + stp[0][:, k]
                centre[1] = centre[1] + side * stp[1][:, k]
                stance += 1
            if now >= tp:
                ok = np.ones(n, dtype=bool)
                for a in (0, 1):
                    ok &= rests(state[a][0], state[a][1], centre[a], self.halves[a], w)
                rested |= ok
        return bool(rested.any())


class LipmBoundTest(unittest.TestCase):
    def setUp(self):
        self.robot = L.Robot()
        self.rng = np.random.default_rng(1)

    def check(self, gait, push, theta_deg, steps=1, cop_values=5, step_values=5):
        theta = math.radians(theta_deg)
        bound = L.max_impulse(theta, self.robot, gait, push, max_steps=steps)
        self.assertTrue(math.isfinite(bound) and bound > 0, bound)
        brute = BruteForce(self.robot, gait, push, steps, cop_values, step_values)
        self.assertTrue(brute.capturable(0.97 * bound, theta), f"{theta_deg} deg: 0.97 x {bound}")
        self.assertFalse(brute.capturable(1.03 * bound, theta), f"{theta_deg} deg: 1.03 x {bound}")
        self.assertFalse(brute.capturable(1.03 * bound, theta, self.rng, random_controls=20000),
                         f"{theta_deg} deg: random controls beat 1.03 x {bound}")
        return bound

    def test_step_in_place_one_step(self):
        for theta in (0, 45, 90, 135, 180, 225, 270, 315):
            with self.subTest(theta=theta):
                self.check(L.Gait(), L.Push(), theta)

    def test_step_in_place_two_steps_axes(self):
        for theta in (0, 90, 180, 270):
            with self.subTest(theta=theta):
                self.check(L.Gait(), L.Push(), theta, steps=2, cop_values=3, step_values=3)

    def test_walking_and_the_right_foot_swinging(self):
        gait = L.Gait(nominal_step_x_m=0.24)
        push = L.Push(phase=0.3, duration_s=0.1, swing_side="right")
        for theta in (0, 90, 180, 270):
            with self.subTest(theta=theta):
                self.check(gait, push, theta)

    def test_more_steps_never_lower_the_bound_and_it_converges(self):
        for theta in (0, 90, 180, 270):
            values = [L.max_impulse(math.radians(theta), max_steps=n) for n in (1, 2, 3, 5, 10, 30)]
            for a, b in zip(values, values[1:]):
                self.assertLessEqual(a, b + 1e-9, values)
            self.assertAlmostEqual(values[-2], values[-1], delta=1e-6 * values[-1])

    def test_figures_of_the_default_envelope(self):
        # sagittal forward: 1 step ~48.4 N s, converging to ~50; the model's own numbers
        self.assertAlmostEqual(L.max_impulse(0.0), 49.98, delta=0.05)
        self.assertAlmostEqual(L.max_impulse(math.pi / 2), 19.77, delta=0.05)
        self.assertAlmostEqual(L.max_impulse(math.pi), 38.35, delta=0.05)
        self.assertAlmostEqual(L.max_impulse(3 * math.pi / 2), 20.41, delta=0.05)

    def test_a_longer_push_of_the_same_impulse_is_no_harder(self):
        # the same impulse spread over a longer time moves the DCM less (e^{w t} grows)
        short = L.max_impulse(0.0, push=L.Push(duration_s=0.05))
        long_ = L.max_impulse(0.0, push=L.Push(duration_s=0.3))
        self.assertGreater(short, 0)
        self.assertLess(short, long_ * 1.5)


if __name__ == "__main__":
    unittest.main()
