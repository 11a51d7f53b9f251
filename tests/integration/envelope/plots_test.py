#!/usr/bin/python3
"""tools/plot_push.py, plot_horizon.py, plot_modification.py and plot_envelope.py on
synthetic run directories (record.csv, stabilizer.csv, metrics.json, scenario.yaml): exit 0
and a PNG; the prediction integration of plot_modification (explicit Euler, T frame -> world)."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
TOOLS = os.path.join(ROOT, "tools")
sys.path.insert(0, TOOLS)
import plot_modification  # noqa: E402

COLUMNS = (["tick", "time_s", "modification_tick", "incl_true_x", "incl_true_y", "push_x", "push_y",
            "com_offset_x", "com_offset_y", "com_velocity_offset_x", "com_velocity_offset_y"]
           + [f"foot_offset_{s}_{a}" for s in "lr" for a in "xyz"])


def make_run(path, horizon, fell, with_stabilizer=True):
    os.makedirs(path)
    with open(os.path.join(path, "record.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for k in range(3000):
            t = k * 0.001
            push = 50.0 if 1000 <= k < 1200 else 0.0
            dx = 0.01 * math.sin(t) if k > 1000 else 0.0
            values = {"tick": k, "time_s": t, "modification_tick": k, "incl_true_x": 0.01 * math.sin(3 * t),
                      "incl_true_y": (0.5 * (t - 1.5) if fell and t > 1.5 else 0.02 * math.sin(2 * t)),
                      "push_x": push, "push_y": -push / 2, "com_offset_x": dx, "com_offset_y": -dx,
                      "com_velocity_offset_x": 0.01 * math.cos(t), "com_velocity_offset_y": 0.0,
                      "foot_offset_l_x": dx / 2, "foot_offset_r_y": dx / 3}
            f.write(",".join(repr(float(values.get(c, 0.0))) if c not in ("tick", "modification_tick")
                             else str(values[c]) for c in COLUMNS) + "\n")
    with open(os.path.join(path, "stabilizer.csv"), "w") as f:
        f.write("tick,apply_tick,mode,step_index,frame_yaw,step_offset_x,step_offset_y,foot_rotation_x,"
                "foot_rotation_y,foot_height,cost_x,cost_y,iterations_x,iterations_y,solve_time_ms,u_step_s,u_x,u_y\n")
        if with_stabilizer:
            for k in range(1000, 2500, 20):
                u = ";".join(repr(0.1 * math.sin(0.1 * i)) for i in range(50))
                f.write(f"{k - 4},{k},2,3,0,0,0,0,0,0,1,1,3,3,1.5,0.016,{u},{u}\n")
    with open(os.path.join(path, "metrics.json"), "w") as f:
        json.dump({"fell": fell, "fall_time_s": 2.0 if fell else None,
                   "pushes": [{"start_s": 1.0, "duration_s": 0.2, "force_N": [50, -25, 0]}]}, f)
    with open(os.path.join(path, "scenario.yaml"), "w") as f:
        f.write(f"duration_s: 3.0\nstabilizer: {{mode: off, horizon_s: {horizon}}}\n")


def run_tool(name, *args):
    done = subprocess.run(["/usr/bin/python3", os.path.join(TOOLS, name), *args], capture_output=True, text=True)
    return done


class PlotsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory(prefix="lola-plots-")
        cls.runs = []
        for horizon, fell in ((0.72, True), (0.8, False), (0.96, False)):
            path = os.path.join(cls.dir.name, f"run_{int(horizon * 100):03d}")
            make_run(path, horizon, fell)
            cls.runs.append(path)
        cls.empty = os.path.join(cls.dir.name, "no_stabilizer")
        make_run(cls.empty, 0.8, False, with_stabilizer=False)

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def assert_png(self, done, png):
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertTrue(os.path.getsize(png) > 1000, png)

    def test_push(self):
        png = os.path.join(self.dir.name, "fig4.png")
        self.assert_png(run_tool("plot_push.py", self.runs[1], self.runs[0], "--labels", "mpc,off", "--out", png), png)

    def test_push_labels_must_match(self):
        done = run_tool("plot_push.py", self.runs[0], "--labels", "a,b", "--out", os.path.join(self.dir.name, "x.png"))
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("labels", done.stderr)

    def test_horizon(self):
        png = os.path.join(self.dir.name, "fig7.png")
        self.assert_png(run_tool("plot_horizon.py", *self.runs, "--out", png), png)

    def test_modification(self):
        png = os.path.join(self.dir.name, "fig5_6.png")
        self.assert_png(run_tool("plot_modification.py", self.runs[1], "--out", png), png)
        png = os.path.join(self.dir.name, "fig5_6_empty.png")
        self.assert_png(run_tool("plot_modification.py", self.empty, "--out", png), png)

    def test_missing_record_is_an_error(self):
        done = run_tool("plot_modification.py", self.dir.name, "--out", os.path.join(self.dir.name, "y.png"))
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("record.csv", done.stderr)

    def test_prediction_is_explicit_euler_from_the_executed_state(self):
        h, n = 0.01, 10
        row = {"frame_yaw": 0.0, "h": h, "u_x": [1.0] * n, "u_y": [0.0] * n}
        path = plot_modification.predict(row, (0.5, 0.0), (0.2, 0.0))
        self.assertEqual(len(path), n + 1)
        self.assertAlmostEqual(path[0][1], 0.5)
        t_end, x_end, y_end = path[-1]
        self.assertAlmostEqual(t_end, n * h)
        self.assertAlmostEqual(x_end, 0.5 + 0.2 * n * h + h * h * n * (n - 1) / 2)
        self.assertAlmostEqual(y_end, 0.0)
        # the T frame turned by 90 deg: sagittal u is world +y
        row["frame_yaw"] = math.pi / 2
        t_end, x_end, y_end = plot_modification.predict(row, (0.0, 0.0), (0.0, 0.0))[-1]
        self.assertAlmostEqual(x_end, 0.0)
        self.assertAlmostEqual(y_end, h * h * n * (n - 1) / 2)

    def test_envelope(self):
        path = os.path.join(self.dir.name, "envelope.json")
        results = [{"stabilizer_mode": m, "direction_deg": d, "max_impulse_Ns": v, "stabilizer_ran": "no stabilizer output"}
                   for m, s in (("off", 1.0), ("mpc", 1.5)) for d, v in ((0, 10 * s), (90, 5 * s), (180, 8 * s), (270, 4 * s))]
        with open(path, "w") as f:
            json.dump({"gait": "step_in_place", "backend": "graph", "stabilizer_modes": ["off", "mpc"],
                       "push": {"duration_s": 0.2, "phase": 0.1},
                       "lipm": {"swing_side": "left", "curve": [[a, 20.0 + 10 * math.cos(math.radians(a))]
                                                                 for a in range(0, 361, 5)]},
                       "results": results}, f)
        png = os.path.join(self.dir.name, "envelope.png")
        self.assert_png(run_tool("plot_envelope.py", path, "--out", png), png)


if __name__ == "__main__":
    unittest.main()
