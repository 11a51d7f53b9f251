#!/usr/bin/python3
"""compose envelope's search (deploy/launcher/envelope.py, _bisect) on made-up robots: each run
is answered by a function of the force instead of a simulation, so the rules are checked
exactly. A survival needs no fall and an upright end (final |inclination| below
--recovered-deg); a failure below the bisection's limit (a larger push easier than a smaller
one, as measured for mpc at 90 deg) lowers the limit; the limit is met to the tolerance; with
several push steps (--push-steps) a force is survived only if it is at each of them.
"""
import argparse
import os
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "deploy", "launcher"))
import envelope  # noqa: E402

DURATION_S = 0.2


def search(outcome, check_below=4, tolerance=1.0, bound=20.0, starts=(4.331,)):
    """The envelope of one direction for a robot whose run at force F gives outcome(F) =
    (fell, final inclination deg), or outcome(F, push start) with several starts."""
    args = argparse.Namespace(duration_s=DURATION_S, tolerance_Ns=tolerance, start_force_N=None,
                              recovered_deg=10.0, check_below=check_below, backend="closed_loop")
    tried = []

    def fake_run(ctx, name, mode, push):
        force = (push["force_N"][0] ** 2 + push["force_N"][1] ** 2) ** 0.5
        tried.append((force, push["start_s"]))
        fell, final = outcome(force, push["start_s"]) if len(starts) > 1 else outcome(force)
        return {"metrics": {"fell": fell, "max_abs_inclination_deg": {"x": final, "y": 0.0}},
                "stabilizer": "mpc (1 outputs)", "dir": os.path.join(ctx["out"], name), "wall_s": 0.0,
                "final": final}

    real_run, real_final = envelope._run, envelope.final_inclination_deg
    finals = {}
    envelope._run = lambda ctx, name, mode, push: finals.setdefault(name, fake_run(ctx, name, mode, push))
    envelope.final_inclination_deg = lambda run_dir, backend: finals[os.path.basename(run_dir)]["final"]
    try:
        with tempfile.TemporaryDirectory() as out:
            result = envelope._bisect({"args": args, "out": out}, "mpc", 90.0, bound, list(starts))
    finally:
        envelope._run, envelope.final_inclination_deg = real_run, real_final
    return result, tried


class Bisection(unittest.TestCase):
    def test_a_monotone_robot_is_found_to_the_tolerance(self):
        r, _ = search(lambda f: (f > 73.0, 1.0))
        self.assertLessEqual(r["max_force_N"], 73.0)
        self.assertLessEqual((r["lowest_fall_force_N"] - r["max_force_N"]) * DURATION_S, 1.0 + 1e-9)
        self.assertTrue(r["monotone"])

    def test_a_robot_still_leaning_at_the_end_has_not_survived(self):
        # No fall up to 100 N, but above 60 N it is still 30 deg over when the run ends.
        r, _ = search(lambda f: (f > 100.0, 30.0 if f > 60.0 else 2.0))
        self.assertLessEqual(r["max_force_N"], 60.0)
        self.assertGreater(r["max_force_N"], 60.0 - 1.0 / DURATION_S)
        leaning = [run for run in r["runs"] if not run["fell"] and run["final_inclination_deg"] >= 10.0]
        self.assertTrue(leaning and not any(run["survived"] for run in leaning))

    def test_a_failure_below_the_limit_lowers_it(self):
        # Survives up to 70 N and again from 90 to 95 N: the limit is 70 N, not ~95 N.
        def outcome(f):
            return (75.0 < f < 90.0 or f > 95.0, 1.0)
        # bound 18.5 N s: the search starts at 46 N and doubles into the island (92 N)
        r, tried = search(outcome, bound=18.5)
        self.assertLessEqual(r["max_force_N"], 75.0)
        self.assertGreater(r["max_force_N"], 75.0 - 1.0 / DURATION_S)
        self.assertFalse(r["monotone"])  # the island above the limit is reported
        self.assertTrue(any(75.0 < f < 90.0 for f, _ in tried))
        # Without the checks below, the bisection lands in the island.
        plain, _ = search(outcome, check_below=0, bound=18.5)
        self.assertGreater(plain["max_force_N"], 89.0)

    def test_a_robot_that_survives_no_push_is_not_pushed_with_0_N(self):
        r, tried = search(lambda f: (f > 0.5, 1.0))
        self.assertEqual(r["max_force_N"], 0.0)
        self.assertTrue(all(f > 0.0 for f, _ in tried), tried)

    def test_with_several_push_steps_the_weakest_one_sets_the_limit(self):
        # Survives up to 70 N pushed at the first step, only up to 60 N at the second.
        r, tried = search(lambda f, start: (f > (70.0 if start < 5.0 else 60.0), 1.0), starts=(4.331, 5.931))
        self.assertLessEqual(r["max_force_N"], 60.0)
        self.assertGreater(r["max_force_N"], 60.0 - 1.0 / DURATION_S)
        self.assertTrue(r["monotone"])
        self.assertEqual({start for _, start in tried}, {4.331, 5.931})
        # a force that failed at the first step is not tried at the second
        self.assertFalse(any(f > 70.0 and start > 5.0 for f, start in tried))
        for run in r["runs"]:
            self.assertIn("push_start_s", run)
        # the first step alone gives the higher limit
        first, _ = search(lambda f: (f > 70.0, 1.0))
        self.assertGreater(first["max_force_N"], 69.0 - 1.0 / DURATION_S)

    def test_what_ran_is_summarized_per_mode(self):
        self.assertEqual(envelope.summarize_ran(["mpc (376 outputs)", "mpc (301 outputs)", "mpc (456 outputs)"]),
                         "mpc (301-456 outputs)")
        self.assertEqual(envelope.summarize_ran(["heuristic (376 outputs)"]), "heuristic (376 outputs)")
        self.assertEqual(envelope.summarize_ran(["no stabilizer output"]), "no stabilizer output")
        self.assertEqual(envelope.summarize_ran(["heuristic (3 outputs), mpc (40 outputs)", "mpc (41 outputs)"]),
                         "heuristic (3 outputs); mpc (40-41 outputs)")


if __name__ == "__main__":
    unittest.main()
