"""The LIPM capturability bound of a push (deploy/README.md, "The LIPM bound", derives it).

The largest horizontal impulse J [N s], in a direction theta (from +x towards +y), from which
a linear inverted pendulum of the robot's CoM height can still be brought to rest with fixed
step timing: the push starts `phase` x T after a liftoff of a periodic LIPM gait, lasts
`push_duration_s` with a constant force, the CoP may be anywhere on the stance sole (an axis-
aligned rectangle), the support changes instantaneously at each touchdown (every T, the first
one T_ss - phase T after the push start), and each new sole centre is placed within the step
limits relative to the stance sole (x in [-back, forward], y towards the swing side in
[min_lateral, max_lateral]). "At rest": after the push has ended, the DCM xi = x + xdot/omega
lies inside the stance sole (then CoP = xi holds it and the CoM converges to it).

The per-axis reachable sets of the DCM are intervals and the push adds a known shift, so the
bound is exact for this model, without search; lipm_bound_test.py checks it against a
brute-force LIPM simulation. Standard library only (the compose launcher imports it).
"""

import math
from dataclasses import dataclass, field


@dataclass
class Robot:
    mass_kg: float = 60.0
    com_height_m: float = 0.935
    gravity: float = 9.81
    sole_length_m: float = 0.22   # x extent of the sole rectangle, centred on the sole frame
    sole_width_m: float = 0.10    # y extent


@dataclass
class Gait:
    step_time_s: float = 0.8             # touchdown to touchdown
    double_support_ratio: float = 0.2    # share of the step with both feet down
    nominal_step_x_m: float = 0.0        # nominal step length (walking: velocity x step time)
    lateral_distance_m: float = 0.18     # nominal sole centre distance sideways
    max_step_forward_m: float = 0.45
    max_step_backward_m: float = 0.20
    min_lateral_distance_m: float = 0.14
    max_lateral_distance_m: float = 0.32


@dataclass
class Push:
    phase: float = 0.1               # push start after the liftoff, in step times
    duration_s: float = 0.2
    swing_side: str = "left"         # the foot in the air at the liftoff the phase counts from


@dataclass
class _Axis:
    half: float                      # half the sole extent on this axis
    e0: float                        # nominal DCM - stance sole centre at the push start
    steps: list = field(default_factory=list)  # (min, max) displacement of each following step


def omega(robot):
    return math.sqrt(robot.gravity / robot.com_height_m)


def _schedule(gait, push):
    """(time since the current stance began, time to the first touchdown after the push start,
    the side of the foot that lands there) at the push start."""
    t = gait.step_time_s
    t_ss = (1.0 - gait.double_support_ratio) * t
    tau = push.phase * t
    if tau < t_ss:  # the swing foot is in the air: it lands next
        return gait.double_support_ratio * t + tau, t_ss - tau, push.swing_side
    # already landed (double support): the other foot lands next
    other = "right" if push.swing_side == "left" else "left"
    return tau - t_ss, t_ss + t - tau, other


def _axes(robot, gait, push, max_steps):
    w = omega(robot)
    b = math.exp(w * gait.step_time_s)
    elapsed, _, lands = _schedule(gait, push)
    # Nominal periodic LIPM gait, CoP at the sole centres, support switch at touchdowns: the DCM
    # relative to the stance centre at a touchdown, e, obeys e' = e b - delta (delta: the next
    # step). Constant delta (x): e = delta / (b - 1); alternating +-d (y): e = delta_next / (1 + b).
    ex = gait.nominal_step_x_m / (b - 1.0) * math.exp(w * elapsed)
    sign = 1.0 if lands == "left" else -1.0   # the landing foot's side: +y for the left foot
    ey = sign * gait.lateral_distance_m / (1.0 + b) * math.exp(w * elapsed)
    x = _Axis(robot.sole_length_m / 2.0, ex,
              [(-gait.max_step_backward_m, gait.max_step_forward_m)] * max_steps)
    ysteps = []
    for k in range(max_steps):
        s = sign if k % 2 == 0 else -sign
        lo, hi = gait.min_lateral_distance_m, gait.max_lateral_distance_m
        ysteps.append((lo, hi) if s > 0 else (-hi, -lo))
    y = _Axis(robot.sole_width_m / 2.0, ey, ysteps)
    return x, y


def _checks(robot, gait, push, axis, max_steps):
    """[(time, lo, hi, gain)]: at each capture check time after the push, the interval of the
    DCM relative to the stance centre reachable without the push, and the DCM shift per N s of
    push impulse on this axis."""
    w = omega(robot)
    _, t_first, _ = _schedule(gait, push)
    tp = push.duration_s
    events = [t_first + k * gait.step_time_s for k in range(max_steps)]
    lo = hi = axis.e0
    t = 0.0
    out = []

    def gain(c):  # DCM shift at time c per unit impulse of a constant force over [0, tp]
        return (math.exp(w * c) - math.exp(w * (c - min(c, tp)))) / (robot.mass_kg * w * w * tp)

    def advance(lo, hi, d):
        k = math.exp(w * d)
        return axis.half + (lo - axis.half) * k, -axis.half + (hi + axis.half) * k

    pushed_end_checked = False
    for k, touchdown in enumerate(events):
        if not pushed_end_checked and tp <= touchdown:  # the push ends within this stance
            lo, hi = advance(lo, hi, tp - t)
            t = tp
            out.append((t, lo, hi, gain(t)))
            pushed_end_checked = True
        lo, hi = advance(lo, hi, touchdown - t)
        t = touchdown
        step_lo, step_hi = axis.steps[k]
        lo, hi = lo - step_hi, hi - step_lo
        if t >= tp:
            out.append((t, lo, hi, gain(t)))
        if w * t > 600.0:  # exp() overflow; the intervals have long converged
            break
    return out, axis.half


def _impulse_interval(lo, hi, half, gain, d):
    """The impulses J (any sign) with [lo, hi] + gain J d meeting [-half, half]."""
    if lo > hi:
        return None
    s = gain * d
    if abs(s) < 1e-15:
        return (-math.inf, math.inf) if (lo <= half and hi >= -half) else None
    a, b = (-half - hi) / s, (half - lo) / s
    return (min(a, b), max(a, b))


def max_impulse(theta_rad, robot=None, gait=None, push=None, max_steps=30):
    """The bound [N s] for a push in direction theta_rad (0: +x, pi/2: +y); 0 if even the
    unpushed gait cannot be brought to rest."""
    robot, gait, push = robot or Robot(), gait or Gait(), push or Push()
    x, y = _axes(robot, gait, push, max_steps)
    cx, half_x = _checks(robot, gait, push, x, max_steps)
    cy, half_y = _checks(robot, gait, push, y, max_steps)
    dx, dy = math.cos(theta_rad), math.sin(theta_rad)
    intervals = []
    for (t, lox, hix, gx), (_, loy, hiy, gy) in zip(cx, cy):
        ix = _impulse_interval(lox, hix, half_x, gx, dx)
        iy = _impulse_interval(loy, hiy, half_y, gy, dy)
        if ix is None or iy is None:
            continue
        lo, hi = max(ix[0], iy[0]), min(ix[1], iy[1])
        if lo <= hi:
            intervals.append((lo, hi))
    # the connected part of the capturable impulses that contains J = 0
    intervals.sort()
    merged = []
    for lo, hi in intervals:
        if merged and lo <= merged[-1][1] + 1e-12:
            merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
        else:
            merged.append((lo, hi))
    for lo, hi in merged:
        if lo <= 0.0 <= hi:
            return hi
    return 0.0


def describe(robot, gait, push):
    """The model's figures, for envelope.json."""
    _, t_first, lands = _schedule(gait, push)
    return {"mass_kg": robot.mass_kg, "com_height_m": robot.com_height_m, "gravity": robot.gravity,
            "omega_per_s": omega(robot), "sole_m": [robot.sole_length_m, robot.sole_width_m],
            "step_time_s": gait.step_time_s, "double_support_ratio": gait.double_support_ratio,
            "nominal_step_x_m": gait.nominal_step_x_m, "lateral_distance_m": gait.lateral_distance_m,
            "step_x_m": [-gait.max_step_backward_m, gait.max_step_forward_m],
            "lateral_distance_range_m": [gait.min_lateral_distance_m, gait.max_lateral_distance_m],
            "phase": push.phase, "push_duration_s": push.duration_s, "swing_side": push.swing_side,
            "first_touchdown_after_push_start_s": t_first, "first_landing_foot": lands}
