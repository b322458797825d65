#!/usr/bin/python3
"""Tests for tools/plot/rvs_plot.py on synthetic runs (no C++ build needed).

Each test writes a small telemetry.csv + summary.json of known shapes into a temporary folder, runs
the script as `rvs plot` would, and checks the PNGs (present, valid, of the figure's size, not
blank) or the error message and exit code. Run by CTest as plot_test; by hand:
    python3 tests/tools/plot_test.py -v
"""

import importlib.util
import json
import math
import os
import re
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "tools", "plot", "rvs_plot.py")
TELEMETRY_CPP = os.path.join(ROOT, "engine", "sim", "observers", "telemetry_recorder.cpp")
DEBIAN_PYTHON = "/usr/bin/python3"


def _reexec_with_matplotlib():
    """The pixel checks need matplotlib: run under Debian's python3 when this one lacks it."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
        return True
    except ImportError:
        pass
    if (os.environ.get("RVS_PLOT_TEST_REEXEC") != "1" and os.path.exists(DEBIAN_PYTHON)
            and os.path.realpath(sys.executable) != os.path.realpath(DEBIAN_PYTHON)):
        os.environ["RVS_PLOT_TEST_REEXEC"] = "1"
        os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON, os.path.abspath(__file__)] + sys.argv[1:])
    return False


HAVE_MATPLOTLIB = _reexec_with_matplotlib()
if HAVE_MATPLOTLIB:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image
    import numpy as np

# The header `rvs run` writes (column_table() in engine/sim/observers/telemetry_recorder.cpp), as it
# was once; the test reads the source when it is there so that a renamed column shows up here.
FALLBACK_COLUMNS = (
    "t_s world_x_m world_y_m world_z_m world_vx_mps world_vy_mps world_vz_mps qw qx qy qz "
    "body_rate_x_radps body_rate_y_radps body_rate_z_radps true_p_x_m true_p_y_m true_p_z_m "
    "true_v_x_mps true_v_y_mps true_v_z_mps true_g_x_mps2 true_g_y_mps2 true_g_z_mps2 true_r_x true_r_y "
    "true_r_z true_p_obs_x_m true_p_obs_y_m true_p_obs_z_m est_p_x_m est_p_y_m est_p_z_m est_v_x_mps "
    "est_v_y_mps est_v_z_mps est_g_x_mps2 est_g_y_mps2 est_g_z_mps2 est_r_x est_r_y est_r_z "
    "est_p_obs_x_m est_p_obs_y_m est_p_obs_z_m est_cov_trace cmd_rate_x_radps cmd_rate_y_radps "
    "cmd_rate_z_radps cmd_thrust_mps2 motor_0_N motor_1_N motor_2_N motor_3_N true_position_error_m "
    "true_direction_error_rad clearance_m min_clearance_m impc_iterations impc_qp_iterations impc_cost "
    "obstacle_tracked").split()

# Columns the figures read; each must be in the engine's header (a rename breaks a figure quietly).
USED_COLUMNS = [
    "t_s", "world_x_m", "world_y_m", "world_z_m", "qw", "qx", "qy", "qz", "body_rate_x_radps",
    "true_p_x_m", "true_v_x_mps", "true_g_x_mps2", "true_r_x", "true_p_obs_x_m", "est_p_x_m",
    "est_v_x_mps", "est_g_x_mps2", "est_r_x", "est_p_obs_x_m", "cmd_rate_x_radps", "cmd_rate_y_radps",
    "cmd_rate_z_radps", "cmd_thrust_mps2", "true_position_error_m", "true_direction_error_rad",
    "clearance_m", "impc_iterations", "impc_qp_iterations", "obstacle_tracked", "obstacle_seen",
    "avoidance_engaged",
]

P_H = (2.0, -0.25, 0.0)  # hover goal in B (m), set at t = 0.3 s
DT = 0.01
ROWS = 300


def engine_columns():
    """The column names of the engine's table, in order (the only string literals in it)."""
    try:
        with open(TELEMETRY_CPP, encoding="utf-8") as f:
            src = f.read()
    except OSError:
        return None
    m = re.search(r"column_table\(\)\s*\{(.*?)return table;", src, re.S)
    return re.findall(r'"([^"]+)"', m.group(1)) if m else None


def synthetic_row(i, with_obstacle=True, seen=True):
    """One row of known shapes: a damped approach to p_h, an obstacle flying in over 1.5-2.2 s
    (tracked then unless not seen: the estimate stays parked at (100, 0, 0) like the engine's)."""
    t = i * DT
    decay = math.exp(-t)
    goal = t >= 0.3
    p = (P_H[0] + 0.5 * decay * math.cos(4 * t), P_H[1] + 0.2 * decay * math.sin(3 * t), 0.3 * decay * math.sin(5 * t))
    v = (-0.5 * decay * 4 * math.sin(4 * t), 0.2 * decay * 3 * math.cos(3 * t), 0.3 * decay * 5 * math.cos(5 * t))
    tilt = 0.3 * decay * math.sin(4 * t)
    g = (9.81 * math.sin(tilt), 0.0, 9.81 * math.cos(tilt))
    r = (math.sin(0.2 * decay), math.cos(0.2 * decay), 0.0)
    ready = t >= 0.05
    est = [x + 0.01 * math.sin(17 * t + k) for k, x in enumerate(p + v + g + r)] if ready else [0.0] * 12
    in_flight = with_obstacle and 1.5 <= t
    tracked = with_obstacle and seen and 1.5 <= t <= 2.2
    p_obs = (4.0 - 7.0 * (t - 1.5), 0.3, -0.1) if in_flight else (100.0, 0.0, 0.0)
    est_obs = tuple(x + 0.02 * math.sin(29 * t) for x in p_obs) if tracked else (100.0, 0.0, 0.0)
    dist = math.sqrt(sum(x * x for x in p_obs))
    yaw = 0.1 * math.sin(t)
    err = math.sqrt(sum((a - b) ** 2 for a, b in zip(p, P_H))) if goal else 0.0
    cmd = [max(-3.5, min(3.5, 4.0 * decay * math.sin(6 * t + k))) for k in range(3)]
    thrust = max(5.0, min(12.0, 9.81 + 4.0 * decay * math.sin(5 * t)))
    row = {
        "t_s": t, "world_x_m": 0.3 * math.sin(t), "world_y_m": 0.2 * (1 - math.cos(t)), "world_z_m": -1.5 + 0.1 * t,
        "world_vx_mps": 0.3 * math.cos(t), "world_vy_mps": 0.2 * math.sin(t), "world_vz_mps": 0.1,
        "qw": math.cos(yaw / 2), "qx": 0.0, "qy": 0.0, "qz": math.sin(yaw / 2),
        "body_rate_x_radps": 0.9 * cmd[0], "body_rate_y_radps": 0.9 * cmd[1], "body_rate_z_radps": 0.1 * math.cos(t),
        "est_cov_trace": 1.0 + decay, "cmd_rate_x_radps": cmd[0], "cmd_rate_y_radps": cmd[1],
        "cmd_rate_z_radps": cmd[2] / 2, "cmd_thrust_mps2": thrust,
        "motor_0_N": 2.2, "motor_1_N": 2.2, "motor_2_N": 2.2, "motor_3_N": 2.2,
        "true_position_error_m": err, "true_direction_error_rad": 0.2 * decay if goal else 0.0,
        "clearance_m": min(2.3 - 0.1 * t, dist - 0.2) if i else 1e9, "min_clearance_m": 0.5,
        "impc_iterations": 3 if goal else 0, "impc_qp_iterations": int(5 + 10 * decay) if goal else 0,
        "impc_cost": 10 * decay, "obstacle_tracked": 1.0 if tracked else 0.0,
        "obstacle_seen": 1.0 if tracked else 0.0,
        # Avoid task: the avoidance iMPC flies from the goal through the dodge, the hover recovery
        # after it; a hover task has one controller and writes 0.
        "avoidance_engaged": 1.0 if goal and with_obstacle and t <= 2.2 else 0.0,
    }
    for name, vals in (("true_p", p), ("true_v", v), ("true_g", g), ("true_r", r), ("true_p_obs", p_obs),
                       ("est_p", est[0:3]), ("est_v", est[3:6]), ("est_g", est[6:9]), ("est_r", est[9:12]),
                       ("est_p_obs", est_obs)):
        unit = {"true_p": "_m", "true_v": "_mps", "true_g": "_mps2", "true_r": "", "true_p_obs": "_m"}
        suffix = unit[name.replace("est_", "true_")]
        for a, x in zip("xyz", vals):
            row["%s_%s%s" % (name, a, suffix)] = x
    for a, x in zip("xyz", P_H):
        row["p_h_%s_m" % a] = x if goal else 0.0  # the engine writes 0 until the goal is set
    return row


def write_run(folder, columns=None, summary="default", rows=ROWS, with_obstacle=True, edit_lines=None, seen=True):
    """telemetry.csv and summary.json in folder. edit_lines(lines) may garble the CSV text."""
    columns = columns or engine_columns() or FALLBACK_COLUMNS
    lines = [",".join(columns)]
    for i in range(rows):
        row = synthetic_row(i, with_obstacle, seen)
        lines.append(",".join("%.6g" % row.get(c, 0.0) for c in columns))
    if edit_lines:
        edit_lines(lines)
    with open(os.path.join(folder, "telemetry.csv"), "w") as f:
        f.write("\n".join(lines) + ("\n" if not getattr(edit_lines, "no_final_newline", False) else ""))
    if summary == "default":
        summary = {
            "scenario": "synthetic", "seed": 1, "task": "avoid", "passed": True, "complete": True,
            "min_clearance_m": 0.5, "impc_solve_us": {"median": 240.0, "p99": 350.0, "max": 600.0},
            "events": [{"t": 1.5, "kind": "throw", "duration": 0.7}, {"t": 0.8, "kind": "push", "t_end": 1.1},
                       {"index": 3, "kind": "spin", "name": "stab", "t": 2.6, "t_end": 2.6}],
            "limits": {"u_min": [-3.5, -3.5, -1.75, 5.0], "u_max": [3.5, 3.5, 1.75, 12.0], "safe_distance_m": 2.0},
            "targets": [[2.5, -0.25, -1.5], [2.5, 0.25, -1.5]],
        }
    if summary is not None:
        with open(os.path.join(folder, "summary.json"), "w") as f:
            f.write(summary if isinstance(summary, str) else json.dumps(summary, indent=2))


def run_script(*args):
    p = subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True, timeout=240)
    return p.returncode, p.stdout, p.stderr


def png_size(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise AssertionError("%s: not a PNG (signature %r)" % (path, data[:8]))
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR":
        raise AssertionError("%s: first chunk is %r, not IHDR" % (path, kind))
    width, height = struct.unpack(">II", data[16:24])
    crc = struct.unpack(">I", data[16 + length:20 + length])[0]
    if zlib.crc32(data[12:16 + length]) != crc:
        raise AssertionError("%s: IHDR CRC mismatch" % path)
    if not data.rstrip(b"\x00").endswith(b"IEND\xaeB`\x82"):
        raise AssertionError("%s: no IEND chunk (truncated?)" % path)
    return width, height


def load_module():
    spec = importlib.util.spec_from_file_location("rvs_plot", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@unittest.skipUnless(HAVE_MATPLOTLIB, "matplotlib/numpy not available (Debian python3-matplotlib)")
class PlotTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.module = load_module()

    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="rvs_plot_test_")
        self.dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def assert_good_png(self, path, name):
        w, h = png_size(path)
        size = self.module.SIZES[name]
        self.assertEqual((w, h), (round(size[0] * self.module.DPI), round(size[1] * self.module.DPI)), path)
        img = matplotlib.image.imread(path)[..., :3]
        self.assertGreater(float(img.var()), 1e-3, "%s looks blank" % path)
        ink = np.mean(np.any(img < 0.9, axis=-1))
        self.assertGreater(ink, 0.01, "%s has almost nothing drawn" % path)
        # Something coloured (a data line), not only black text and grey grid.
        rgb = img.reshape(-1, 3)
        self.assertGreater(np.mean(rgb.max(axis=1) - rgb.min(axis=1) > 0.25), 0.001, "%s has no colour" % path)

    def test_all_figures_from_a_full_run(self):
        write_run(self.dir)
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertNotIn("Traceback", err)
        self.assertNotIn("Warning", err)  # numpy / matplotlib warnings mean an unhandled corner
        written = out.split()
        names = list(self.module.FIGURES)
        self.assertEqual(written, [os.path.join(self.dir, "plots", n + ".png") for n in names])
        for name, path in zip(names, written):
            self.assert_good_png(path, name)

    def test_sweep_folder_gives_success_rates(self):
        # rvs sweep --out DIR: JSON lines only; speed decides success in this synthetic sweep.
        with open(os.path.join(self.dir, "runs-1-of-1.jsonl"), "w") as f:
            for k in range(60):
                speed = 4 + 8 * k / 59
                f.write(json.dumps({"index": k, "seed": k + 1, "passed": speed < 8, "error": False,
                                    "parameters": {"speed_mps": speed, "azimuth_deg": -90 + 3 * k}}) + "\n")
            f.write('{"index": 60, "se')  # a shard cut mid-line
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertIn("not JSON", err)
        self.assertEqual(out.split(), [os.path.join(self.dir, "plots", "success.png")])
        self.assert_good_png(out.split()[0], "success")
        self.assertEqual(self.module.wilson(5, 10)[0], 0.5)
        self.assertAlmostEqual(self.module.wilson(90, 100)[1], 0.8256, places=4)

    def test_a_sweep_that_varies_one_cause_per_run(self):
        # scripts/sweeps/paper_plant.lua: "_cause" picks which parameter a run draws; each panel bins
        # the runs that drew it, and the rate of each kind of expectation is drawn beside success.
        expectations = lambda hit, back: [
            {"text": "the throw 'ball' would have hit a drone that stayed put (undisturbed miss <= 0 m)", "passed": True},
            {"text": "no collision", "passed": not hit},
            {"text": "recovered (position error < 0.3 m) within 4.8 s of event 1 (throw 'ball' at 4 s)", "passed": back}]
        records = []
        with open(os.path.join(self.dir, "runs-1-of-1.jsonl"), "w") as f:
            for k in range(100):
                cause = 1 + k % 5
                value = (k // 5) / 19
                r = {"index": k, "seed": k + 1, "error": False, "threat": True, "passed": value > 0.5,
                     "expectations": expectations(value < 0.3, value > 0.5),
                     "parameters": {"_cause": cause, "_speed_mps": 7.4, "cause_%d" % cause: value}}
                records.append(r)
                f.write(json.dumps(r) + "\n")
        self.assertEqual(self.module.plotted_parameters(records), ["cause_%d" % c for c in range(1, 6)])
        self.assertEqual(self.module.expectation_labels(records), ["no collision", "recovered"])
        self.assertEqual(self.module._expectation_rate(records[:10], "no collision"), 100.0 * sum(
            1 for r in records[:10] if r["expectations"][1]["passed"]) / 10)
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        path = out.split()[0]
        w, h = png_size(path)
        width, height = self.module.SIZES["success"]
        self.assertEqual((w, h), (round(width * self.module.DPI), round(2 * height * self.module.DPI)),
                         "five parameters: two rows of at most four panels")

    def test_a_sweep_bin_at_0_or_100_percent_has_no_negative_error_bar(self):
        # 0 of 9 and 12 of 12 are such bins: their Wilson bound is off the rate by -3e-17 and -1e-16.
        self.assertLess(self.module.wilson(0, 9)[0] - self.module.wilson(0, 9)[1], 0.0)
        with open(os.path.join(self.dir, "runs-1-of-1.jsonl"), "w") as f:
            for k in range(72):  # eight bins of nine runs: four with none passed, four with all
                f.write(json.dumps({"index": k, "seed": k + 1, "passed": k >= 36, "error": False,
                                    "parameters": {"speed_mps": k}}) + "\n")
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertNotIn("Traceback", err)

    def test_a_sweep_counts_only_throws_that_would_have_hit(self):
        records = [{"passed": True, "error": False, "threat": False, "parameters": {"speed_mps": 5}},
                   {"passed": False, "error": False, "threat": True, "parameters": {"speed_mps": 5}},
                   {"passed": True, "error": False, "threat": None, "parameters": {"speed_mps": 5}},
                   {"passed": False, "error": True, "parameters": {"speed_mps": 5}}]
        kept, missed = self.module.dodge_records(records)
        self.assertEqual(missed, 1)
        self.assertEqual([r["passed"] for r in kept], [False, True])

    def test_out_folder_and_only(self):
        write_run(self.dir)
        out_dir = os.path.join(self.dir, "elsewhere", "figs")
        rc, out, err = run_script(self.dir, "--out", out_dir, "--only", "errors,inputs")
        self.assertEqual(rc, 0, err)
        self.assertEqual(out.split(), [os.path.join(out_dir, "errors.png"), os.path.join(out_dir, "inputs.png")])
        self.assertFalse(os.path.exists(os.path.join(self.dir, "plots")))

    def test_unknown_figure_is_a_usage_error(self):
        write_run(self.dir)
        rc, _, err = run_script(self.dir, "--only", "errors,nope")
        self.assertEqual(rc, 2)
        self.assertIn("nope", err)

    def test_missing_optional_columns(self):
        dropped = {"est_p_obs_x_m", "est_p_obs_y_m", "est_p_obs_z_m", "cmd_rate_z_radps", "true_direction_error_rad",
                   "impc_iterations", "impc_qp_iterations", "qw", "est_r_x", "body_rate_x_radps"}
        columns = [c for c in (engine_columns() or FALLBACK_COLUMNS) if c not in dropped]
        write_run(self.dir, columns=columns)
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertNotIn("Traceback", err)
        self.assertNotIn("Warning", err)
        for name in ("errors", "obstacle", "inputs", "state", "trajectory"):
            path = os.path.join(self.dir, "plots", name + ".png")
            self.assertIn(path, out.split())
            self.assert_good_png(path, name)

    def test_only_time_column(self):
        write_run(self.dir, columns=["t_s"], summary=None)
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertEqual(out.split(), [])
        self.assertIn("errors: skipped", err)
        self.assertNotIn("Traceback", err)
        self.assertNotIn("Warning", err)

    def test_hover_run_without_obstacle(self):
        summary = {"scenario": "hover", "impc_solve_us": {"median": 100.0, "p99": 150.0, "max": 200.0}}
        write_run(self.dir, with_obstacle=False, summary=summary)
        rc, out, err = run_script(self.dir, "--only", "obstacle,errors")
        self.assertEqual(rc, 0, err)
        self.assertNotIn(os.path.join(self.dir, "plots", "obstacle.png"), out.split())
        self.assertIn("obstacle: skipped (no obstacle in this run)", err)
        run = self.module.load_run(self.dir)
        self.assertEqual(run.task_kind(), "hover")
        lo, hi, _, note = run.limits()
        self.assertEqual((lo[0], hi[3]), (-3.5, 12.0))
        self.assertIn("paper_hover()", note)

    def test_no_summary(self):
        write_run(self.dir, summary=None)
        rc, out, err = run_script(self.dir, "--only", "errors,obstacle,inputs,solve_time")
        self.assertEqual(rc, 0, err)
        self.assertIn("summary.json: not found", err)
        self.assertEqual(len(out.split()), 4)
        run = self.module.load_run(self.dir)
        self.assertEqual(run.events(), ([], 'summary.json has no "events": nothing shaded'))
        lo, hi, label, note = run.limits()
        self.assertEqual((lo[0], hi[0], lo[3], hi[3]), (-7.0, 7.0, 2.0, 16.0))  # paper_avoid(): a ball flew
        self.assertIn("fallback", label)
        self.assertEqual(run.safe_distance()[0], 2.0)

    def test_summary_fields(self):
        write_run(self.dir)
        run = self.module.load_run(self.dir)
        events, why = run.events()
        self.assertEqual([(t, k) for t, k, _ in events], [(1.5, "throw"), (0.8, "push"), (2.6, "spin")])
        np.testing.assert_allclose([d for _, _, d in events], [0.7, 0.3, 0.0])  # duration or t_end - t
        self.assertIsNone(why)
        self.assertEqual(run.limits()[2], "bounds")
        self.assertEqual(self.module.summary_targets(run.summary), [[2.5, -0.25, -1.5], [2.5, 0.25, -1.5]])

    def test_hover_goal_is_recovered(self):
        # From the p_h columns, and fitted from true_p and the error where a run has none.
        for columns, source in ((None, "telemetry"), (FALLBACK_COLUMNS, "fit")):
            write_run(self.dir, columns=columns)
            run = self.module.load_run(self.dir)
            goal, label = run.hover_goal()
            self.assertIsNotNone(goal, label)
            self.assertTrue(np.all(np.isnan(goal[:30])), source)  # before the goal is set at 0.3 s
            np.testing.assert_allclose(goal[-1], P_H, atol=1e-4, err_msg=source)

    def test_relative_velocity_of_a_straight_flight(self):
        t = np.arange(0, 1, 0.01)
        p = np.column_stack([4 - 7 * t, np.full_like(t, 0.3), np.zeros_like(t)])
        p[:20] = np.nan
        rel = self.module.relative_velocity(t, p, np.zeros_like(p))
        self.assertTrue(np.all(np.isnan(rel[:20, 0])))
        np.testing.assert_allclose(rel[20:], np.tile([-7.0, 0.0, 0.0], (80, 1)), atol=1e-9)
        # A drone yawing at w about z sees a still ball rotate in B: dp/dt = -w x p, relative v = 0.
        w = 0.5
        still = np.column_stack([2 * np.cos(-w * t), 2 * np.sin(-w * t), np.zeros_like(t)])
        rel = self.module.relative_velocity(t, still, np.tile([0.0, 0.0, w], (len(t), 1)))
        self.assertLess(np.abs(rel[1:-1]).max(), 1e-3)

    def test_garbled_value_names_file_and_line(self):
        def garble(lines):
            lines[56] = lines[56].replace(",", ",abc", 1)  # file line 57
        write_run(self.dir, edit_lines=garble)
        rc, out, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertEqual(out, "")
        self.assertIn(os.path.join(self.dir, "telemetry.csv") + ":57:", err)
        self.assertIn("not a number", err)
        self.assertNotIn("Traceback", err)

    def test_wrong_field_count_names_file_and_line(self):
        def garble(lines):
            lines[100] += ",1,2"  # file line 101
        write_run(self.dir, edit_lines=garble)
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertIn("telemetry.csv:101:", err)
        self.assertNotIn("Traceback", err)

    def test_empty_cells_are_values_that_do_not_exist_yet(self):
        # rvs leaves a cell empty where there is no value: no ball yet, no clearance measured yet.
        header = (engine_columns() or FALLBACK_COLUMNS)
        blank = [header.index(c) for c in ("clearance_m", "min_clearance_m", "true_p_obs_x_m", "true_p_obs_y_m",
                                           "true_p_obs_z_m") if c in header]

        def empty_cells(lines):
            for n in range(1, 150):  # t < 1.5 s: before the obstacle flies in
                cells = lines[n].split(",")
                for i in blank:
                    cells[i] = ""
                lines[n] = ",".join(cells)
        write_run(self.dir, edit_lines=empty_cells)
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 0, err)
        self.assertNotIn("not a number", err)

    def test_binary_garbage(self):
        write_run(self.dir)
        with open(os.path.join(self.dir, "telemetry.csv"), "wb") as f:
            f.write(b"\x89\xff\x00garbage\n\x01\x02")
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertIn("telemetry.csv", err)
        self.assertNotIn("Traceback", err)

    def test_header_without_time(self):
        write_run(self.dir, columns=["world_x_m", "world_y_m"])
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertIn("telemetry.csv:1:", err)
        self.assertIn("t_s", err)

    def test_empty_and_header_only(self):
        for text, line in (("", ":1:"), ("t_s,world_x_m\n", ":2:")):
            write_run(self.dir)
            with open(os.path.join(self.dir, "telemetry.csv"), "w") as f:
                f.write(text)
            rc, _, err = run_script(self.dir)
            self.assertEqual(rc, 2, text)
            self.assertIn("telemetry.csv" + line, err)

    def test_missing_telemetry(self):
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertIn(os.path.join(self.dir, "telemetry.csv"), err)
        self.assertNotIn("Traceback", err)
        rc, _, err = run_script(os.path.join(self.dir, "no-such-run"))
        self.assertEqual(rc, 2)
        self.assertIn("no-such-run", err)

    def test_last_line_cut_short_is_dropped(self):
        def cut(lines):
            lines[-1] = lines[-1][: len(lines[-1]) // 2]
        cut.no_final_newline = True
        write_run(self.dir, edit_lines=cut)
        rc, out, err = run_script(self.dir, "--only", "errors")
        self.assertEqual(rc, 0, err)
        self.assertIn("telemetry.csv:%d: last line cut short" % (ROWS + 1), err)
        self.assertEqual(len(out.split()), 1)

    def test_garbled_summary_names_file_and_line(self):
        write_run(self.dir, summary='{\n  "scenario": "x",\n  "seed": ,\n}\n')
        rc, _, err = run_script(self.dir)
        self.assertEqual(rc, 2)
        self.assertIn("summary.json:3:", err)
        self.assertNotIn("Traceback", err)

    def test_odd_summary_values_are_ignored(self):
        summary = {"events": [{"kind": "push"}, "x", {"t": 1.0, "kind": "wind", "duration": "long"}],
                   "limits": {"u_min": [1, 2]}, "targets": "none", "impc_solve_us": {"median": "fast"}}
        write_run(self.dir, summary=summary)
        rc, out, err = run_script(self.dir, "--only", "errors,inputs,solve_time,trajectory")
        self.assertEqual(rc, 0, err)
        self.assertIn("events[0] has no numeric t", err)
        self.assertIn("'limits' lacks u_min/u_max", err)
        self.assertNotIn("Traceback", err)

    def test_unwritable_output(self):
        write_run(self.dir)
        blocker = os.path.join(self.dir, "plots")
        with open(blocker, "w") as f:
            f.write("a file where the folder should be")
        rc, out, err = run_script(self.dir, "--only", "errors")
        self.assertEqual(rc, 5)
        self.assertIn("cannot write", err)
        self.assertNotIn("Traceback", err)

    # ---- solve time: a log axis, one series per controller, the paper's average for each -----

    def solve_figure(self, summary_edit=None, columns=None, rows_edit=None):
        """fig_solve_time of a synthetic avoid run whose summary splits the solves by controller."""
        write_run(self.dir, columns=columns)
        with open(os.path.join(self.dir, "summary.json")) as f:
            summary = json.load(f)
        summary["impc_solve_us"] = {"solves": 250, "median": 70.0, "p99": 9000.0, "max": 14000.0, "by_controller": {
            "avoidance": {"solves": 100, "median": 640.0, "p99": 9100.0, "max": 14000.0},
            "recovery": {"solves": 150, "median": 59.0, "p99": 3600.0, "max": 5200.0}}}
        if summary_edit:
            summary_edit(summary)
        with open(os.path.join(self.dir, "summary.json"), "w") as f:
            json.dump(summary, f)
        run = self.module.load_run(self.dir)
        if rows_edit:
            rows_edit(run)
        fig = self.module.fig_solve_time(run)
        self.addCleanup(matplotlib.pyplot.close, fig)
        return run, fig

    @staticmethod
    def legend_texts(ax):
        return [t.get_text() for t in ax.get_legend().get_texts()]

    def test_solve_time_bars_are_on_a_log_axis_per_controller(self):
        _, fig = self.solve_figure()
        bars, effort = fig.axes[0], fig.axes[1]
        self.assertEqual(bars.get_yscale(), "log")
        labels = self.legend_texts(bars)
        self.assertIn("avoidance iMPC", labels)
        self.assertIn("hover recovery iMPC", labels)
        heights = {c.get_label(): sorted(p.get_height() for p in c.patches) for c in bars.containers}
        self.assertEqual(heights["avoidance iMPC"], [640.0, 9100.0, 14000.0])
        self.assertEqual(heights["hover recovery iMPC"], [59.0, 3600.0, 5200.0])
        # The 59 µs median is visible: the axis starts below it.
        self.assertLess(bars.get_ylim()[0], 59.0)
        # Each paper average is labelled for its controller, at its value.
        lines = {l.get_label(): l.get_ydata()[0] for l in bars.get_lines()}
        paper_avoid = [k for k in lines if k.startswith("paper, avoidance iMPC")]
        paper_hover = [k for k in lines if k.startswith("paper, hover iMPC")]
        self.assertEqual([lines[k] for k in paper_avoid + paper_hover], [18000.0, 6400.0])
        self.assertFalse(any("for avoid" in k for k in labels))

    def test_solver_effort_is_coloured_by_the_controller_that_flew(self):
        run, fig = self.solve_figure()
        effort = fig.axes[1]
        engaged = run.col("avoidance_engaged") > 0.5
        solving = run.col("impc_iterations") > 0
        by_label = {l.get_label(): np.isfinite(l.get_ydata()) for l in effort.get_lines()}
        np.testing.assert_array_equal(by_label["QP iterations, avoidance iMPC"], solving & engaged)
        np.testing.assert_array_equal(by_label["QP iterations, hover recovery iMPC"], solving & ~engaged)

    def test_per_step_solve_times_are_split_by_controller(self):
        def add_column(run):
            run.cols["impc_solve_us"] = np.where(run.col("avoidance_engaged") > 0.5, 5000.0, 60.0)
        run, fig = self.solve_figure(rows_edit=add_column)
        trace, hist = fig.axes[0], fig.axes[1]
        self.assertEqual(trace.get_yscale(), "log")
        self.assertEqual(hist.get_xscale(), "log")
        series = {l.get_label(): l.get_ydata() for l in trace.get_lines()}
        self.assertEqual(set(np.unique(series["avoidance iMPC"][np.isfinite(series["avoidance iMPC"])])), {5000.0})
        self.assertEqual(set(np.unique(series["hover recovery iMPC"][np.isfinite(series["hover recovery iMPC"])])),
                         {60.0})
        self.assertEqual(set(self.legend_texts(hist)), {"avoidance iMPC", "hover recovery iMPC"})

    def test_a_hover_run_has_one_controller_and_the_hover_reference(self):
        def hover(summary):
            summary["task"] = "hover-two-targets"
            summary["impc_solve_us"] = {"solves": 250, "median": 55.0, "p99": 90.0, "max": 400.0}
        _, fig = self.solve_figure(summary_edit=hover)
        labels = self.legend_texts(fig.axes[0])
        self.assertIn("hover iMPC", labels)
        self.assertTrue(any(l.startswith("paper, hover iMPC: 6.4 ms") for l in labels))
        self.assertFalse(any("avoidance" in l for l in labels))

    def test_a_summary_without_the_split_says_the_solves_are_mixed(self):
        def unsplit(summary):
            del summary["impc_solve_us"]["by_controller"]
        _, fig = self.solve_figure(summary_edit=unsplit)
        labels = self.legend_texts(fig.axes[0])
        self.assertIn("all solves (avoidance and recovery mixed)", labels)
        self.assertTrue(any(l.startswith("paper, avoidance iMPC") for l in labels))
        self.assertTrue(any(l.startswith("paper, hover iMPC") for l in labels))

    # ---- collisions: marked in time (obstacle) and in space (trajectory), with a legend entry ----

    CONTACT = {"t": 1.95, "object": "ball 'ball' (event 1)", "world_p_m": [0.31, 0.05, -1.62]}

    def run_with_collisions(self, collisions):
        write_run(self.dir)
        with open(os.path.join(self.dir, "summary.json")) as f:
            summary = json.load(f)
        summary["collisions"] = collisions
        with open(os.path.join(self.dir, "summary.json"), "w") as f:
            json.dump(summary, f)
        return self.module.load_run(self.dir)

    def figure(self, name, run):
        fig = self.module.FIGURES[name](run)
        self.addCleanup(matplotlib.pyplot.close, fig)
        return fig

    def contact_marks(self, ax):
        return [l for l in ax.get_lines() if l.get_marker() == "X"]

    def test_a_collision_is_marked_in_the_obstacle_figure(self):
        run = self.run_with_collisions([self.CONTACT])
        fig = self.figure("obstacle", run)
        ax_d, ax_v = fig.axes[0], fig.axes[1]
        self.assertIn("contact: ball 'ball' (event 1) at 1.950 s", self.legend_texts(ax_d))
        (mark,) = self.contact_marks(ax_d)
        clearance = run.clearance_at(1.95)
        self.assertAlmostEqual(mark.get_xdata()[0], 1.95)
        self.assertAlmostEqual(mark.get_ydata()[0], max(clearance, 0.0))
        # The contact moment is a line across both panels.
        for ax in (ax_d, ax_v):
            self.assertTrue(any(list(l.get_xdata()) == [1.95, 1.95] for l in ax.get_lines()))

    def test_a_collision_is_marked_in_the_trajectory(self):
        run = self.run_with_collisions([self.CONTACT])
        fig = self.figure("trajectory", run)
        top, side, legend = fig.axes[0], fig.axes[1], fig.axes[3]
        self.assertIn("contact: ball 'ball' (event 1) at 1.950 s", self.legend_texts(legend))
        (mark,) = self.contact_marks(top)
        self.assertEqual((mark.get_xdata()[0], mark.get_ydata()[0]), (0.05, 0.31))  # east, north
        (mark,) = self.contact_marks(side)
        self.assertEqual((mark.get_xdata()[0], mark.get_ydata()[0]), (0.31, 1.62))  # north, altitude

    def test_without_collisions_nothing_is_marked(self):
        run = self.run_with_collisions([])
        for name, ax in (("obstacle", 0), ("trajectory", 3)):
            fig = self.figure(name, run)
            self.assertFalse(any("contact" in t for t in self.legend_texts(fig.axes[ax])), name)
            self.assertEqual(self.contact_marks(fig.axes[0]), [], name)

    def test_many_collisions_share_one_legend_entry(self):
        contacts = [dict(self.CONTACT, t=1.9 + 0.01 * k) for k in range(5)] + [{"object": "no time"}]
        run = self.run_with_collisions(contacts)
        self.assertEqual(len(run.collisions()), 5)
        self.assertIn("summary.json: collisions[5] has no numeric t; not marked", run.notes)
        fig = self.figure("obstacle", run)
        self.assertEqual([t for t in self.legend_texts(fig.axes[0]) if "contact" in t],
                         ["5 contacts (first 1.900 s)"])
        self.assertEqual(len(self.contact_marks(fig.axes[0])), 5)

    # ---- a ball never seen: no estimated line, a note saying so ------------------------------

    def obstacle_figure(self, seen=True, throws=None, edit_run=None):
        write_run(self.dir, seen=seen)
        with open(os.path.join(self.dir, "summary.json")) as f:
            summary = json.load(f)
        if throws is not None:
            summary["throws"] = throws
        with open(os.path.join(self.dir, "summary.json"), "w") as f:
            json.dump(summary, f)
        run = self.module.load_run(self.dir)
        if edit_run:
            edit_run(run)
        return self.figure("obstacle", run)

    @staticmethod
    def panel_notes(ax):
        return " | ".join(t.get_text() for t in ax.texts)

    def assert_no_estimate(self, fig):
        for ax in fig.axes[:2]:
            self.assertFalse([t for t in self.legend_texts(ax) if "estimated" in t], ax.get_title())
            self.assertFalse([l for l in ax.get_lines() if "estimated" in l.get_label()], ax.get_title())

    NEVER_SEEN = [{"event": 1, "name": "ball", "time_s": 1.5, "seen": None, "tracked": None}]

    def test_a_ball_never_seen_has_no_estimate_and_says_so(self):
        fig = self.obstacle_figure(seen=False, throws=self.NEVER_SEEN)
        self.assert_no_estimate(fig)
        for ax in fig.axes[:2]:
            self.assertIn("ball 'ball' (event 1): never seen by the camera", self.panel_notes(ax))
        self.assertIn("$\\|p_{obs}\\|$ true", self.legend_texts(fig.axes[0]))  # the truth is still drawn

    def test_never_seen_from_the_telemetry_alone(self):
        fig = self.obstacle_figure(seen=False, throws=[])
        self.assert_no_estimate(fig)
        self.assertIn("the ball: never seen by the camera", self.panel_notes(fig.axes[0]))

    def test_seen_but_never_tracked_says_which(self):
        def detected(run):
            run.cols["obstacle_seen"] = (run.t > 1.6).astype(float)
        fig = self.obstacle_figure(seen=False, throws=[], edit_run=detected)
        self.assert_no_estimate(fig)
        self.assertIn("seen by the camera but never tracked by the estimator", self.panel_notes(fig.axes[0]))

    def test_a_seen_ball_keeps_its_estimate_and_an_unseen_second_one_is_named(self):
        fig = self.obstacle_figure()
        self.assertIn("$\\|p_{obs}\\|$ estimated", self.legend_texts(fig.axes[0]))
        self.assertEqual(self.panel_notes(fig.axes[0]), "")
        throws = [{"event": 1, "name": "ball", "seen": {"t": 1.5, "distance_m": 4.0}},
                  {"event": 2, "name": "late", "seen": None}]
        fig = self.obstacle_figure(throws=throws)
        self.assertIn("$\\|p_{obs}\\|$ estimated", self.legend_texts(fig.axes[0]))
        self.assertEqual(self.panel_notes(fig.axes[0]), "ball 'late' (event 2): never seen by the camera")

    def test_engine_header_has_the_columns_the_plots_use(self):
        columns = engine_columns()
        if columns is None:
            self.skipTest("%s not found" % TELEMETRY_CPP)
        missing = [c for c in USED_COLUMNS if c not in columns]
        self.assertEqual(missing, [], "telemetry_columns() lost columns rvs_plot.py reads")


if __name__ == "__main__":
    unittest.main()
