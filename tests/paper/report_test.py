#!/usr/bin/python3
"""Tests for tools/report/rvs_report.py on tiny synthetic runs (no simulation, no C++ build).

Each test writes scripts with tagged headers, and either run folders (summary.json +
telemetry.csv of known shapes) for --no-run, or a stand-in `rvs` that writes them, and checks
report.md, the measured figures and the exit status. Run by CTest as report_test; by hand:
    python3 tests/paper/report_test.py -v
"""

import importlib.util
import json
import math
import os
import stat
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "tools", "report", "rvs_report.py")

spec = importlib.util.spec_from_file_location("rvs_report", SCRIPT)
report = importlib.util.module_from_spec(spec)
spec.loader.exec_module(report)

COLUMNS = ["t_s", "world_x_m", "world_y_m", "world_z_m", "qw", "qx", "qy", "qz",
           "true_p_x_m", "true_p_y_m", "true_p_z_m", "true_v_x_mps", "true_v_y_mps", "true_v_z_mps",
           "true_p_obs_x_m", "true_p_obs_y_m", "true_p_obs_z_m", "est_p_x_m", "est_p_y_m", "est_p_z_m",
           "true_position_error_m", "true_direction_error_rad", "obstacle_tracked",
           "p_h_x_m", "p_h_y_m", "p_h_z_m", "targets_seen", "obstacle_seen"]
DT = 0.01

PUSH_SCRIPT = """\
-- @title: Synthetic push
-- @paper: Sec. IV-E, Fig. 12. A push: the error reaches 0.45 m and it recovers
--   after 8.6 s.
-- @figure: peak 0.45 m; recovered after 8.6 s
-- @setup: 2 N for 1 s.
-- @differs: the heading returns slowly
--   (measured 3.0 s).
-- @known-failing: recovery 3.0 s > 1.9 s
-- @paper-preset: P_N = Q converges
--   too slowly.

scenario{ name = "synthetic-push", duration = 6 }
-- @title: not part of the header
"""

THROW_SCRIPT = """\
-- @title: Synthetic throw
-- @figure: no collision; back in 4.8 s
scenario{ name = "synthetic-throw", duration = 6 }
"""


def push_run():
    """Goal at 0.3 s; error 0.5 m decaying to 0 by 2 s; a push at 3 s to 3.5 s raising it to 0.4 m and the
    direction error to 0.2 rad, both back to 0 by 4.5 s (under 0.15 m / 0.05 rad at known times)."""
    rows = []
    for k in range(601):
        t = k * DT
        goal = t >= 0.3
        if t < 0.3:
            e = 0.0
        elif t < 2.0:
            e = 0.5 * (2.0 - t) / 1.7
        elif t < 3.0:
            e = 0.0
        elif t < 3.5:
            e = 0.8 * (t - 3.0)
        elif t < 4.5:
            e = 0.4 * (4.5 - t)
        else:
            e = 0.0
        d = 0.0 if t < 3.0 else (0.4 * (t - 3.0) if t < 3.5 else max(0.0, 0.2 * (5.5 - t) / 2.0))
        r = dict.fromkeys(COLUMNS, 0.0)
        r.update(t_s=t, world_z_m=-1.5, qw=1.0, true_p_x_m=2.0 + e, true_p_y_m=-0.25, est_p_x_m=2.0 + e,
                 est_p_y_m=-0.25, true_p_obs_x_m=100.0, true_position_error_m=e, true_direction_error_rad=d,
                 targets_seen=2, p_h_x_m=2.0 if goal else 0.0, p_h_y_m=-0.25 if goal else 0.0)
        rows.append(r)
    summary = {
        "scenario": "synthetic-push", "passed": False, "complete": True, "task": "hover-two-targets",
        "targets": [[2.5, -0.25, -1.5], [2.5, 0.25, -1.5]], "min_clearance_m": 1.6, "collisions": [],
        "real_time_factor": 4.0,
        "expectations": [{"text": "recovered (position error < 0.15 m, orientation error < 0.05 rad) within 1.9 s",
                          "passed": False, "value": 3.0, "limit": 1.9}],
        "events": [{"index": 1, "kind": "push", "name": "push", "t": 3.0, "t_end": 3.5}],
        "impc_solve_us": {"median": 40.0, "p99": 100.0, "max": 900.0},
        "perception": "camera",
        "camera": {"platform": "EGL test", "render_ms_median": 1.5, "perception_ms_median": 0.9},
    }
    return summary, rows


def throw_run():
    """A ball from 5 m at 5 m/s along x at t = 1 s; the drone sidesteps 0.5 m in y and comes back."""
    rows = []
    for k in range(401):
        t = k * DT
        bx = 5.0 - 5.0 * (t - 1.0) if t >= 1.0 else 100.0
        y = 0.5 * math.sin(math.pi * (t - 1.6) / 1.0) if 1.6 <= t <= 2.6 else 0.0
        r = dict.fromkeys(COLUMNS, 0.0)
        r.update(t_s=t, world_y_m=y, world_z_m=-1.5, qw=1.0, true_p_x_m=2.0, true_p_obs_x_m=bx,
                 true_p_obs_y_m=0.0 if t >= 1.0 else 0.0, true_position_error_m=abs(y),
                 obstacle_seen=1.0 if 1.0 <= t <= 2.0 else 0.0, obstacle_tracked=1.0 if 1.0 <= t <= 2.0 else 0.0,
                 targets_seen=2, p_h_x_m=2.0 if t >= 0.3 else 0.0)
        rows.append(r)
    summary = {
        "scenario": "synthetic-throw", "passed": True, "complete": True, "task": "avoid",
        "targets": [[2.5, -0.25, -1.5], [2.5, 0.25, -1.5]], "min_clearance_m": 0.25, "collisions": [],
        "expectations": [{"text": "no collision", "passed": True, "value": 0.0, "limit": 0.0}],
        "events": [{"index": 1, "kind": "throw", "name": "ball", "t": 1.0, "t_end": 1.0}],
        "impc_solve_us": {"median": 250.0, "p99": 800.0, "max": 3000.0},
        "limits": {"u_min": [-7, -7, -5, 2], "u_max": [7, 7, 5, 16], "safe_distance_m": 2.0},
        "perception": "oracle",
    }
    return summary, rows


def write_run(folder, summary, rows):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(folder, "telemetry.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in rows:
            f.write(",".join("" if math.isnan(r[c]) else "%.6g" % r[c] for c in COLUMNS) + "\n")  # NaN: empty, as rvs writes
        f.write("9.99,1,2")  # a line cut short by a crash: dropped


class Suite:
    """A temporary suite: scripts/ with the two scripts, run/ for outputs."""

    def __init__(self, tmp):
        self.scripts = os.path.join(tmp, "scripts")
        self.run = os.path.join(tmp, "run")
        os.makedirs(self.scripts)
        with open(os.path.join(self.scripts, "push.lua"), "w") as f:
            f.write(PUSH_SCRIPT)
        with open(os.path.join(self.scripts, "throw.lua"), "w") as f:
            f.write(THROW_SCRIPT)


def run_report(*args, env=None, plots=False):
    """The report script's process; figures left out unless asked for (they are the default, and
    the tests of them use a stand-in plot script)."""
    if not plots and "--plots" not in args:
        args += ("--no-plots",)
    return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True, env=env, timeout=60)


class HeaderTest(unittest.TestCase):
    def test_tags_and_continuations(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            h = report.parse_header(os.path.join(s.scripts, "push.lua"))
            self.assertEqual(h["title"], "Synthetic push")
            self.assertEqual(h["paper"], "Sec. IV-E, Fig. 12. A push: the error reaches 0.45 m and it recovers after 8.6 s.")
            self.assertEqual(h["differs"], "the heading returns slowly (measured 3.0 s).")
            self.assertEqual(h["known-failing"], "recovery 3.0 s > 1.9 s")
            self.assertNotIn("bounds", h)

    def test_header_ends_at_code(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            h = report.parse_header(os.path.join(s.scripts, "push.lua"))
            self.assertEqual(h["title"], "Synthetic push")  # the tag after the code is ignored


class MeasureTest(unittest.TestCase):
    def test_push_peaks_and_recovery(self):
        with tempfile.TemporaryDirectory() as tmp:
            summary, rows = push_run()
            write_run(tmp, summary, rows)
            m = report.measure(summary, report.read_telemetry(os.path.join(tmp, "telemetry.csv")))
        self.assertAlmostEqual(m["t_goal_s"], 0.3, places=6)
        # 0.5 (2 - t) / 1.7 < 0.07 from t = 2 - 0.07 * 1.7 / 0.5 = 1.762 on: 1.46 s after the goal.
        self.assertAlmostEqual(m["converged_s"], 1.47, delta=0.011)
        self.assertAlmostEqual(m["peak_error_m"], 0.4, places=3)
        self.assertAlmostEqual(m["peak_direction_rad"], 0.2, places=3)
        self.assertAlmostEqual(m["peak_dp_body_m"][0], 0.4, places=3)
        # From the end of the push (3.5 s): 0.4 (4.5 - t) < 0.15 from t = 4.125.
        self.assertAlmostEqual(m["recovery_position_s"], 0.63, delta=0.011)
        # 0.1 (5.5 - t) < 0.05 from t = 5.0.
        self.assertAlmostEqual(m["recovery_direction_s"], 1.51, delta=0.011)
        self.assertAlmostEqual(m["recovery_both_s"], 1.51, delta=0.011)

    def test_throw_detection_reaction_and_dodge(self):
        with tempfile.TemporaryDirectory() as tmp:
            summary, rows = throw_run()
            write_run(tmp, summary, rows)
            m = report.measure(summary, report.read_telemetry(os.path.join(tmp, "telemetry.csv")))
        self.assertAlmostEqual(m["detected_at_m"], 5.0, places=6)
        self.assertAlmostEqual(m["react_after_s"], 0.61, delta=0.011)  # 5 - 5 (t - 1) < 2 after 0.6 s
        self.assertAlmostEqual(m["max_displacement_m"], 0.5, places=3)
        self.assertAlmostEqual(m["max_displacement_vec_m"][1], 0.5, places=3)
        self.assertAlmostEqual(m["min_clearance_m"], 0.25)
        self.assertAlmostEqual(m["min_altitude_m"], 1.5)
        # back under 0.3 m: 0.5 sin(pi (t - 1.6)) < 0.3 from t = 2.6 - asin(0.6) / pi = 2.395; reacting at 1.61.
        self.assertAlmostEqual(m["recovery_from_reacting_s"], 2.395 - 1.61, delta=0.015)

    def test_no_ball_yet_is_an_empty_cell(self):
        # As rvs writes it: no p_obs until the ball is in the world, the throw instant's row included.
        summary, rows = throw_run()
        for r in rows:
            if r["t_s"] <= 1.0 + 1e-9:
                r.update(true_p_obs_x_m=math.nan, true_p_obs_y_m=math.nan, true_p_obs_z_m=math.nan, obstacle_seen=0.0)
        with tempfile.TemporaryDirectory() as tmp:
            write_run(tmp, summary, rows)
            with open(os.path.join(tmp, "telemetry.csv")) as f:
                self.assertIn(",,", f.read())
            m = report.measure(summary, report.read_telemetry(os.path.join(tmp, "telemetry.csv")))
        self.assertAlmostEqual(m["detected_at_m"], 4.95, places=6)
        self.assertTrue(math.isfinite(m["closest_distance_m"]))
        self.assertAlmostEqual(m["max_displacement_m"], 0.5, places=3)

    def test_empty_telemetry(self):
        self.assertEqual(report.measure({}, {}), {})


class ReportTest(unittest.TestCase):
    def test_no_run_report(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            write_run(os.path.join(s.run, "push"), *push_run())
            write_run(os.path.join(s.run, "throw"), *throw_run())
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run)
            self.assertEqual(p.returncode, 0, p.stderr)  # the push fails, but as its script says
            path = p.stdout.strip()
            self.assertEqual(path, os.path.join(s.run, "report.md"))
            with open(path) as f:
                md = f.read()
        self.assertIn("**1 of 2 experiments pass.**", md)
        self.assertIn("| Synthetic push (`push`) | peak 0.45 m; recovered after 8.6 s | peak 0.40 m", md)
        self.assertIn("FAIL (known)", md)
        self.assertIn("| Synthetic throw (`throw`) | no collision; back in 4.8 s |", md)
        self.assertIn("PASS", md)
        self.assertIn("closest 0.250 m", md)
        # Solve times per task next to the paper's.
        self.assertIn("| avoid | 1 | 0.250 ms | 0.800 ms | 3.000 ms | 18 ms average", md)
        self.assertIn("| hover-two-targets | 1 | 0.040 ms | 0.100 ms | 0.900 ms | 6.4 ms average", md)
        # Camera timing only for the camera run.
        self.assertIn("Platform: EGL test.", md)
        self.assertIn("| push | 1.500 ms | 0.900 ms | 4.0× |", md)
        # The differences section from the headers.
        self.assertIn("- **Synthetic push.** Known failing: recovery 3.0 s > 1.9 s the heading returns slowly (measured 3.0 s).", md)
        self.assertIn("Known failing (the paper's bound is not met; CTest label paper-known-failing): push.", md)

    def test_missing_run_is_an_error_row(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            write_run(os.path.join(s.run, "push"), *push_run())
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run)
            self.assertEqual(p.returncode, 1)
            with open(os.path.join(s.run, "report.md")) as f:
                self.assertIn("ERROR (no summary.json)", f.read())

    def test_usage_errors(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            env = dict(os.environ, RVS_BINARY="", RVS_BUILD_DIR=os.path.join(tmp, "nowhere"))
            p = run_report("--scripts", s.scripts, "--out", s.run, env=env)
            self.assertEqual(p.returncode, 2)
            self.assertIn("no rvs binary", p.stderr)
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run, "--only", "nope")
            self.assertEqual(p.returncode, 2)
            self.assertIn("no script named nope", p.stderr)
            p = run_report("--no-run", "--scripts", os.path.join(tmp, "absent"), "--out", s.run)
            self.assertEqual(p.returncode, 2)


FAKE_RVS = """\
#!{python}
# Stands in for rvs: `rvs run SCRIPT --out DIR --no-video [...]` copies the prepared run for SCRIPT.
import json, os, shutil, sys
args = sys.argv[1:]
assert args[0] == "run" and args[2] == "--out" and args[4] == "--no-video", args
stem = os.path.splitext(os.path.basename(args[1]))[0]
with open(os.path.join({calls!r}, os.path.basename(args[3])), "w") as f:
    json.dump(args, f)
src = os.path.join({prepared!r}, stem)
for name in os.listdir(src):
    shutil.copy(os.path.join(src, name), os.path.join(args[3], name))
print("verdict    whatever")
sys.exit(0 if json.load(open(os.path.join(src, "summary.json")))["passed"] else 1)
"""


FAKE_PLOT = """\
#!{python}
# Stands in for rvs_plot.py: `PLOT DIR --only a,b` writes DIR/plots/a.png, b.png and prints their paths.
import os, sys
d, only = sys.argv[1], sys.argv[3].split(",")
os.makedirs(os.path.join(d, "plots"), exist_ok=True)
for name in only:
    path = os.path.join(d, "plots", name + ".png")
    open(path, "wb").write(b"png")
    print(path)
"""


def suite_with_fake_rvs(tmp):
    """A suite of the push and throw scripts, and a stand-in rvs that copies their prepared runs and
    records each call's arguments in calls/<folder>."""
    s = Suite(tmp)
    prepared = os.path.join(tmp, "prepared")
    calls = os.path.join(tmp, "calls")
    os.makedirs(calls)
    write_run(os.path.join(prepared, "push"), *push_run())
    write_run(os.path.join(prepared, "throw"), *throw_run())
    fake = os.path.join(tmp, "rvs")
    with open(fake, "w") as f:
        f.write(FAKE_RVS.format(python=sys.executable, calls=calls, prepared=prepared))
    os.chmod(fake, os.stat(fake).st_mode | stat.S_IEXEC)
    return s, calls, fake


class RunTest(unittest.TestCase):
    def test_runs_each_script_in_parallel(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, calls, fake = suite_with_fake_rvs(tmp)
            p = run_report("--rvs", fake, "--scripts", s.scripts, "--out", s.run, "-j", "2", "--seed", "3")
            self.assertEqual(p.returncode, 0, p.stderr)
            for stem in ("push", "throw"):
                with open(os.path.join(calls, stem)) as f:
                    args = json.load(f)
                self.assertEqual(args[1], os.path.join(s.scripts, stem + ".lua"))
                self.assertEqual(args[3], os.path.join(s.run, stem))
                self.assertEqual(args[5:], ["--seed", "3"])
                with open(os.path.join(s.run, stem, "log.txt")) as f:
                    self.assertIn("verdict", f.read())
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
            self.assertIn("--seed 3", md)
            self.assertIn("**1 of 2 experiments pass.**", md)

    def test_every_script_is_also_flown_by_the_papers_controller(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, calls, fake = suite_with_fake_rvs(tmp)
            p = run_report("--rvs", fake, "--scripts", s.scripts, "--out", s.run, "--only", "throw,push")
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(calls, "push.paper-preset")) as f:
                self.assertEqual(json.load(f)[5:], ["--set", "controller.preset=paper"])
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
            self.assertIn("| rvs, paper's controller | verdict | rvs, its own controller | verdict |", md)
            self.assertIn("**passes 1 of 2.**", md)
            self.assertIn("- **The paper's controller: FAIL.**", md)
            # The failing experiment says why, from its header; the passing one says nothing.
            self.assertIn("    - **Why, as measured:** P_N = Q converges too slowly.", md)
            self.assertEqual(md.count("**Why, as measured:**"), 1)
            p = run_report("--rvs", fake, "--scripts", s.scripts, "--out", os.path.join(tmp, "again"), "--only", "push",
                           "--no-paper-preset")
            self.assertFalse(os.path.exists(os.path.join(tmp, "again", "push.paper-preset")))

    def test_seed_sweep(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, calls, fake = suite_with_fake_rvs(tmp)
            p = run_report("--rvs", fake, "--scripts", s.scripts, "--out", s.run, "-j", "3", "--sweep", "2-3,5",
                           "--only", "throw,push")
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertEqual(sorted(os.listdir(calls)), ["push", "push.paper-preset", "push.seed2", "push.seed3", "push.seed5",
                                                         "throw", "throw.paper-preset", "throw.seed2", "throw.seed3",
                                                         "throw.seed5"])
            with open(os.path.join(calls, "throw.seed3")) as f:
                self.assertEqual(json.load(f)[5:], ["--seed", "3"])
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
            self.assertIn("## Seed sweep", md)
            self.assertIn("seeds 2, 3, 5", md)
            self.assertIn("| throw | 3/3 | - |", md)
            self.assertIn("| push | 0/3 | 2: recovered 3; 3: recovered 3; 5: recovered 3 |", md)
            p = run_report("--rvs", fake, "--scripts", s.scripts, "--out", s.run, "--sweep", "x")
            self.assertEqual(p.returncode, 2)

    def test_plots_are_linked(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            write_run(os.path.join(s.run, "push"), *push_run())
            write_run(os.path.join(s.run, "throw"), *throw_run())
            fake = os.path.join(tmp, "plot")
            with open(fake, "w") as f:
                f.write(FAKE_PLOT.format(python=sys.executable))
            os.chmod(fake, os.stat(fake).st_mode | stat.S_IEXEC)
            p = run_report("--no-run", "--plots", "--scripts", s.scripts, "--out", s.run,
                           env=dict(os.environ, RVS_PLOT=fake))
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
        self.assertIn("![errors](push/plots/errors.png)", md)
        self.assertNotIn("push/plots/obstacle.png", md)  # no throw there
        self.assertIn("![errors](throw/plots/errors.png)", md)
        self.assertIn("![obstacle](throw/plots/obstacle.png)", md)

    def suite_with_fake_plot(self, tmp, exit_status=0):
        """A --no-run suite of the push and throw runs, and the environment whose RVS_PLOT is a
        stand-in plot script (exiting with exit_status before drawing, when not 0)."""
        s = Suite(tmp)
        write_run(os.path.join(s.run, "push"), *push_run())
        write_run(os.path.join(s.run, "throw"), *throw_run())
        fake = os.path.join(tmp, "plot")
        with open(fake, "w") as f:
            f.write(FAKE_PLOT.format(python=sys.executable).replace("import os, sys", "import os, sys\n" + (
                "sys.exit(%d)" % exit_status if exit_status else "")))
        os.chmod(fake, os.stat(fake).st_mode | stat.S_IEXEC)
        return s, dict(os.environ, RVS_PLOT=fake)

    def test_figures_are_in_the_report_by_default(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, env = self.suite_with_fake_plot(tmp)
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run, "-j", "2", env=env, plots=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
        self.assertIn("![errors](push/plots/errors.png)", md)
        self.assertIn("![obstacle](throw/plots/obstacle.png)", md)
        self.assertNotIn("Figures ", md)
        self.assertIn("figures: 2 runs in", p.stderr)

    def test_without_figures_the_report_says_how_to_draw_them(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, env = self.suite_with_fake_plot(tmp)
            p = run_report("--no-run", "--no-plots", "--scripts", s.scripts, "--out", s.run, env=env)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
            self.assertFalse(os.path.exists(os.path.join(s.run, "push", "plots")))
        command = "rvs report --no-run --out %s --scripts %s" % (s.run, s.scripts)
        self.assertIn("Figures left out (--no-plots). To draw them into this report: `%s`" % command, md)
        self.assertIn(command, p.stderr)
        self.assertNotIn("![errors]", md)

    def test_without_matplotlib_the_report_says_so_once_and_how_to_draw_them(self):
        with tempfile.TemporaryDirectory() as tmp:
            s, env = self.suite_with_fake_plot(tmp, exit_status=3)  # rvs_plot.py's "no matplotlib"
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run, env=env, plots=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(s.run, "report.md")) as f:
                md = f.read()
        self.assertIn("Figures not drawn: matplotlib is missing", md)
        self.assertIn("`rvs report --no-run --out %s --scripts %s`" % (s.run, s.scripts), md)
        self.assertEqual(p.stderr.count("matplotlib is missing"), 1)

    def test_unexpected_failure_exits_1(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = Suite(tmp)
            summary, rows = throw_run()
            summary["passed"] = False
            write_run(os.path.join(s.run, "throw"), summary, rows)
            write_run(os.path.join(s.run, "push"), *push_run())
            p = run_report("--no-run", "--scripts", s.scripts, "--out", s.run)
            self.assertEqual(p.returncode, 1)


if __name__ == "__main__":
    unittest.main()
