#!/usr/bin/python3
"""Runs the paper suite (scripts/paper/*.lua) and writes report.md: rvs against the paper.

Usage:
    tools/report/rvs_report.py [--out RUN_DIR] [-j N] [--rvs BINARY] [--scripts DIR]
                               [--only NAME[,NAME...]] [--seed N] [--perception camera|oracle]
                               [--sweep SEEDS] [--no-plots] [--no-run]

Each script runs as `rvs run SCRIPT --out RUN_DIR/<stem> --no-video` (its stdout and stderr go to
RUN_DIR/<stem>/log.txt), -j of them at once; then RUN_DIR/report.md is written: per experiment
the paper's figure, rvs's figure (from summary.json and telemetry.csv: the expectations' values,
peak errors, recovery times, the obstacle's detection and reaction distances, the closest
approach), the verdict; the iMPC solve times per task next to the paper's 6.4 ms (hover) and
18 ms (avoidance); the camera's render and perception times; and "what differs from the paper
and why", taken from the scripts' headers. --sweep 1-6 (or 1,4,9) also runs every script with each
of those seeds (into RUN_DIR/<stem>.seed<k>/) and adds a table of how many pass, and which
expectations failed: a single run of a dodge can flip with small changes. --no-run writes the
report from what RUN_DIR holds (the sweep's folders included, when --sweep names them). Each
experiment's error figure (and the obstacle figure for a throw) is drawn with `rvs plot` ($RVS_PLOT
names another), -j at a time, and shown in report.md; --no-plots leaves them out (faster), and
then, or when they cannot be drawn (no matplotlib), report.md and stderr give the command that
draws them. --plots, once needed for the figures, is still accepted.
The path of report.md is printed on stdout. Exit status: 0 when every experiment passed or is
marked known-failing and failed as known; 1 when an experiment's verdict is not what its script
says; 2 for a usage error (no rvs binary, no scripts).

Script headers. The leading comment block of a script holds tagged fields, each `-- @tag: text`
with continuation lines `--   more text` (indented by two or more spaces):
    @title      the experiment's name
    @paper      what the paper did (section, figure) and its numbers
    @figure     the paper's figure, short, for the table
    @setup      the chosen disturbance and why
    @bounds     the expectations and how they map to the paper's bounds
    @measured   what rvs measured (camera perception, default seed)
    @differs    what differs from the paper and why (fed into the report's last section)
    @known-failing  present when rvs does not meet the paper's bound: the reason (the CTest test
                carries the label paper-known-failing instead of scenario; tests/paper/)
    @paper-preset  why the paper's controller as published (controller{ preset = "paper" }) fails
                this experiment, as measured: shown beside its verdict when it fails

Python 3 standard library only. `rvs report` execs this script with its arguments.
"""

import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_SCRIPTS = os.path.join(ROOT, "scripts", "paper")
PLOT_SCRIPT = os.path.join(ROOT, "tools", "plot", "rvs_plot.py")
TAGS = ("title", "paper", "figure", "setup", "bounds", "measured", "differs", "known-failing", "paper-preset")

# The paper's solve times (Sec. IV-E and IV-F, i7-8550U @ 1.8 GHz).
PAPER_SOLVE = {
    "hover": "6.4 ms average, 4.9-9.6 ms (N = 12, N_iter = 1)",
    "avoid": "18 ms average (N = 4, N_iter = 3)",
}
# The order of the paper's Sec. IV (the report's table); other scripts follow by name.
PAPER_ORDER = ("compare_impc", "compare_ibvs", "hover_one_target", "hover_two_targets", "push_lateral", "sudden_rotation", "push_forward",
               "avoid_backward", "avoid_forward", "avoid_sideward", "data_loss")
HOVER_BOUND_M = 0.07        # Sec. IV-E: hover error bound
RECOVERY_BOUNDS = (0.15, 0.05)  # m, rad: Sec. IV-E's "recovered"
AVOID_RECOVERY_M = 0.3       # Sec. IV-F: "back within 0.3 m"
# Sec. IV-A: time to within 0.2 m of the goal, robocentric method and the IBVS of ref. [6].
PAPER_REACH_S = {"impc": 3.8, "ibvs": 5.6}


# ---------------------------------------------------------------------------------------------
# Script headers

def parse_header(path):
    """The tagged fields of a script's leading comment block: {tag: text} (continuations joined)."""
    fields = {}
    current = None
    with open(path, encoding="utf-8") as f:
        for line in f:
            s = line.rstrip("\n")
            if not s.startswith("--"):
                if s.strip() == "":
                    current = None
                    continue
                break  # the first line of code ends the header
            body = s[2:]
            m = re.match(r"\s*@([a-z-]+):?\s?(.*)$", body)
            if m and m.group(1) in TAGS:
                current = m.group(1)
                fields[current] = m.group(2).strip()
            elif current is not None and re.match(r"\s{2,}\S", body):
                fields[current] = (fields[current] + " " + body.strip()).strip()
            else:
                current = None
    return fields


# ---------------------------------------------------------------------------------------------
# Telemetry

def read_telemetry(path):
    """Columns of telemetry.csv as {name: [float, ...]}; a short last line is dropped."""
    cols = {}
    if not os.path.exists(path):
        return cols
    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            return cols
        data = [[] for _ in header]
        for row in reader:
            if len(row) != len(header):
                continue
            try:
                values = [float(v) if v else math.nan for v in row]  # empty: no value at that instant
            except ValueError:
                continue
            for i, v in enumerate(values):
                data[i].append(v)
    return dict(zip(header, data))


def _norm(*xs):
    return math.sqrt(sum(x * x for x in xs))


def first_time(t, mask, t0=-math.inf):
    for ti, m in zip(t, mask):
        if ti >= t0 and m:
            return ti
    return None


def settle_time(t, inside, t0, t1=math.inf):
    """Seconds from t0 until `inside` holds for good (up to t1); None when it never settles."""
    since = None
    for ti, ok in zip(t, inside):
        if ti < t0 or ti > t1:
            continue
        if not ok:
            since = None
        elif since is None:
            since = ti
    return None if since is None else since - t0


def _window(t, t0, t1):
    return [i for i, ti in enumerate(t) if t0 <= ti <= t1]


def measure(summary, tel):
    """rvs's figures for one run: a dict of numbers (absent when they do not apply)."""
    m = {}
    t = tel.get("t_s", [])
    if not t:
        return m
    n = len(t)
    err = tel.get("true_position_error_m", [0.0] * n)
    dirr = tel.get("true_direction_error_rad", [0.0] * n)
    ph = [tel.get("p_h_%s_m" % a, [0.0] * n) for a in "xyz"]
    p = [tel.get("true_p_%s_m" % a, [0.0] * n) for a in "xyz"]
    dp = [[p[k][i] - ph[k][i] for i in range(n)] for k in range(3)]
    world = [tel.get("world_%s_m" % a, [0.0] * n) for a in "xyz"]
    v = [tel.get("true_v_%s_mps" % a, [0.0] * n) for a in "xyz"]
    goal_set = [any(ph[k][i] != 0.0 for k in range(3)) for i in range(n)]
    t_goal = first_time(t, goal_set)
    events = summary.get("events", [])
    t_first_event = min((e["t"] for e in events), default=math.inf)
    two_targets = len(summary.get("targets", [])) != 1
    if t_goal is None:
        return m
    m["t_goal_s"] = t_goal

    # Hover: convergence from the goal, then velocity and drift until the first event.
    t_quiet = min(t_first_event, t[-1])
    conv = settle_time(t, [e < HOVER_BOUND_M for e in err], t_goal, t_quiet)
    if conv is not None:
        m["converged_s"] = conv
        t_settled = t_goal + conv
        t_steady = max(t_settled, t_goal + 2.5)
        idx = _window(t, t_steady, t_quiet)
        if idx:
            m["steady_error_max_m"] = max(err[i] for i in idx)
            m["steady_speed_max_mps"] = max(_norm(v[0][i], v[1][i], v[2][i]) for i in idx)
            i0 = idx[0]
            m["world_drift_max_m"] = max(_norm(world[0][i] - world[0][i0], world[1][i] - world[1][i0]) for i in idx)
            m["drift_window_s"] = t[idx[-1]] - t[i0]
            if "qw" in tel:
                yaw = [math.atan2(2 * (tel["qw"][i] * tel["qz"][i] + tel["qx"][i] * tel["qy"][i]),
                                  1 - 2 * (tel["qy"][i] ** 2 + tel["qz"][i] ** 2)) for i in idx]
                d = [math.remainder(y - yaw[0], 2 * math.pi) for y in yaw]
                m["yaw_drift_max_deg"] = math.degrees(max(abs(x) for x in d))
            targets = summary.get("targets", [])
            if targets:
                tx, ty = targets[0][0], targets[0][1]
                radius = [_norm(world[0][i] - tx, world[1][i] - ty) for i in idx]
                m["target_distance_range_m"] = (min(radius), max(radius))

    # The first disturbance (push, spin, torque, dropout, wind): peaks and recovery.
    disturbances = [e for e in events if e.get("kind") != "throw"]
    if disturbances:
        e = disturbances[0]
        later = [x["t"] for x in events if x["t"] > e["t"]]
        idx = _window(t, e["t"], min(later) if later else t[-1])
        if idx:
            m["event"] = "%s '%s' at %g s" % (e.get("kind"), e.get("name", ""), e["t"])
            m["peak_error_m"] = max(err[i] for i in idx)
            m["peak_dp_body_m"] = tuple(max(abs(dp[k][i]) for i in idx) for k in range(3))
            if two_targets:
                m["peak_direction_rad"] = max(dirr[i] for i in idx)
        t_end = e.get("t_end", e["t"])
        m["recovery_from_s"] = t_end
        pb, ob = RECOVERY_BOUNDS
        rec_p = settle_time(t, [x < pb for x in err], t_end)
        m["recovery_position_s"] = rec_p
        if two_targets:
            m["recovery_direction_s"] = settle_time(t, [x < ob for x in dirr], t_end)
            m["recovery_both_s"] = settle_time(t, [a < pb and b < ob for a, b in zip(err, dirr)], t_end)
        if e.get("kind") == "dropout" and "targets_seen" in tel:
            # The gap: from the dropout until the camera shows the targets again.
            seen = tel["targets_seen"]
            i_dark = next((i for i in range(n) if t[i] > e["t"] and seen[i] == 0), None)
            i_back = next((i for i in range(i_dark, n) if seen[i] > 0), None) if i_dark is not None else None
            if i_back is not None:
                m["gap_s"] = t[i_back] - e["t"]
                est = [tel.get("est_p_%s_m" % a, [0.0] * n) for a in "xyz"]
                gap = _window(t, e["t"], t[i_back])
                m["estimate_error_in_gap_m"] = max(_norm(*(est[k][i] - p[k][i] for k in range(3))) for i in gap)
                m["error_in_gap_max_m"] = max(err[i] for i in gap)
                m["recovery_after_gap_s"] = settle_time(t, [x < HOVER_BOUND_M for x in err], t[i_back])

    # A throw: detection, reaction at the safe distance, the dodge, recovery from reacting.
    throws = [e for e in events if e.get("kind") == "throw"]
    if throws and "true_p_obs_x_m" in tel:
        e = throws[0]
        d = [_norm(tel["true_p_obs_x_m"][i], tel["true_p_obs_y_m"][i], tel["true_p_obs_z_m"][i]) for i in range(n)]
        d = [x if math.isfinite(x) else math.inf for x in d]  # no ball in the world yet: empty cells
        seen = tel.get("obstacle_seen", tel.get("obstacle_tracked", [0.0] * n))
        i_seen = next((i for i in range(n) if t[i] >= e["t"] and seen[i] > 0), None)
        if i_seen is not None:
            m["detected_at_m"] = d[i_seen]
            m["detected_after_s"] = t[i_seen] - e["t"]
        safe = summary.get("limits", {}).get("safe_distance_m", summary.get("safe_distance_m", 2.0))
        i_react = next((i for i in range(n) if t[i] >= e["t"] and d[i] < safe), None)
        if i_react is not None:
            m["react_after_s"] = t[i_react] - e["t"]
            t_react = t[i_react]
            m["recovery_from_reacting_s"] = settle_time(t, [x < AVOID_RECOVERY_M for x in err], t_react)
        i0 = max((i for i in range(n) if t[i] <= e["t"]), default=0)
        idx = _window(t, e["t"], t[-1])
        # Where the drone had gone when the ball was closest (the dodge's direction).
        k_close = min(idx, key=lambda i: d[i])
        m["closest_distance_m"] = d[k_close]
        m["dodge_at_closest_m"] = tuple(world[k][k_close] - world[k][i0] for k in range(3))
        disp = [_norm(*(world[k][i] - world[k][i0] for k in range(3))) for i in idx]
        j = max(range(len(disp)), key=disp.__getitem__)
        m["max_displacement_m"] = disp[j]
        m["max_displacement_vec_m"] = tuple(world[k][idx[j]] - world[k][i0] for k in range(3))
        m["peak_error_m"] = max(err[i] for i in idx)
        if "world_z_m" in tel:
            m["min_altitude_m"] = min(-z for z in world[2])
    if "min_clearance_m" in summary and summary.get("task") == "avoid":
        m["min_clearance_m"] = summary["min_clearance_m"]
    return m


# ---------------------------------------------------------------------------------------------
# Text

def fmt(x, unit="", digits=2):
    if x is None:
        return "never"
    if isinstance(x, float) and math.isinf(x):
        return "never"
    return ("%." + str(digits) + "f%s") % (x, (" " + unit) if unit else "")


def secs(x):
    """A duration: '1.23 s', or 'never'."""
    return "never" if x is None or (isinstance(x, float) and math.isinf(x)) else "%.2f s" % x


def reach_time(summary):
    """Seconds from the goal being set to within the bound (expect{ reached = … }), or None."""
    for e in summary.get("expectations", []):
        if "of the goal being set" in e.get("text", ""):
            v = e.get("value")
            return math.inf if v is None else float(v)
    return None


def rvs_figure(m, summary):
    """One cell: rvs's figure in the paper's terms."""
    parts = []
    reached = reach_time(summary)
    if reached is not None:
        parts.append("%s: within 0.2 m %s after the goal" % (summary.get("controller", "?").upper(), secs(reached)))
    if "event" not in m and "detected_at_m" not in m and "converged_s" in m:
        parts.append("error < 0.07 m %s after the goal" % secs(m["converged_s"]))
        if "steady_error_max_m" in m:
            parts.append("then max %s, speed max %s" % (fmt(m["steady_error_max_m"], "m", 3),
                                                       fmt(m["steady_speed_max_mps"], "m/s")))
        if "world_drift_max_m" in m:
            parts.append("world drift %s, yaw drift %s deg over %s s" % (
                fmt(m["world_drift_max_m"], "m", 3), fmt(m.get("yaw_drift_max_deg"), "", 1),
                fmt(m["drift_window_s"], "", 0)))
        if len(summary.get("targets", [])) == 1 and "target_distance_range_m" in m:
            lo, hi = m["target_distance_range_m"]
            parts.append("horizontal distance to the target %.3f-%.3f m (a circle)" % (lo, hi))
    if "event" in m:
        dpx, dpy, dpz = m["peak_dp_body_m"]
        s = "peak %s (|dp| x %s, y %s, z %s)" % (fmt(m["peak_error_m"], "m"), fmt(dpx), fmt(dpy), fmt(dpz))
        if "peak_direction_rad" in m:
            s += " / %s" % fmt(m["peak_direction_rad"], "rad")
        parts.append(s)
        if "gap_s" in m:
            parts.append("targets unseen %s s; in the gap error max %s, estimate off by max %s; under 0.07 m %s after the gap" % (
                fmt(m["gap_s"]), fmt(m["error_in_gap_max_m"], "m", 3), fmt(m["estimate_error_in_gap_m"], "m", 3),
                secs(m["recovery_after_gap_s"])))
        elif "recovery_both_s" in m:
            parts.append("recovered (0.15 m, 0.05 rad) %s after the end (position alone %s, direction alone %s)" % (
                secs(m["recovery_both_s"]), secs(m["recovery_position_s"]), secs(m["recovery_direction_s"])))
        elif "recovery_position_s" in m:
            parts.append("under 0.15 m %s after the end" % secs(m["recovery_position_s"]))
    if "max_displacement_m" in m:
        if "detected_at_m" in m:
            parts.append("seen at %s" % fmt(m["detected_at_m"], "m"))
        if "react_after_s" in m:
            parts.append("within d %s after the throw" % secs(m["react_after_s"]))
        if "dodge_at_closest_m" in m:
            parts.append("at the closest approach moved (x %+.2f, y %+.2f, z %+.2f) m world" % m["dodge_at_closest_m"])
        dx, dy, dz = m["max_displacement_vec_m"]
        parts.append("moved up to %s (x %+.2f, y %+.2f, z %+.2f world)" % (fmt(m["max_displacement_m"], "m"), dx, dy, dz))
        if "min_clearance_m" in m:
            parts.append("closest %s" % fmt(m["min_clearance_m"], "m", 3))
        if "recovery_from_reacting_s" in m:
            parts.append("back under 0.3 m %s after reacting" % secs(m["recovery_from_reacting_s"]))
        if "min_altitude_m" in m:
            parts.append("lowest %s" % fmt(m["min_altitude_m"], "m"))
    for t in summary.get("throws", []):
        d = t.get("dodge")
        miss = t.get("undisturbed_miss_m")
        if miss is not None:
            parts.append("the throw %s a drone that stayed put (undisturbed miss %s)" % (
                "would have hit" if miss <= 0 else "**would have missed**", fmt(miss, "m", 3)))
        if d and d.get("peak_m") is not None:
            bx, by, bz = d["body_m"]
            parts.append("dodge %s %s at most (body: %+.2f forward, %+.2f right, %+.2f down)" % (
                fmt(d["peak_m"], "m"), d["direction"], bx, by, bz))
    if summary.get("collisions"):
        parts.append("%d collision(s)" % len(summary["collisions"]))
    return "; ".join(parts) if parts else "-"


def expectation_lines(summary):
    out = []
    for e in summary.get("expectations", []):
        value = e.get("value")
        value = "never" if value is None else ("%.4g" % value)
        out.append("%s %s (value %s, limit %.4g)" % ("ok" if e.get("passed") else "FAIL", e.get("text", ""), value,
                                                    e.get("limit", 0.0)))
    return out


def md_escape(s):
    return s.replace("|", "\\|").replace("\n", " ")


def verdict_of(run):
    if run.get("summary") is None:
        return "ERROR (no summary.json%s)" % (", exit %s" % run["exit"] if run.get("exit") is not None else "")
    s = run["summary"]
    passed = bool(s.get("passed")) and run.get("exit") in (None, 0)
    if s.get("error"):
        return "ERROR (%s)" % s["error"]
    if passed:
        return "PASS" + (" (marked known-failing: passes now)" if "known-failing" in run["header"] else "")
    return "FAIL" + (" (known)" if "known-failing" in run["header"] else "")


def preset_verdict(run):
    """The verdict of a run flown by the paper's preset: a measurement, so no known-failing marks."""
    if run["summary"] is None:
        return "ERROR (no summary.json)"
    passed = run["exit"] == 0 if run["exit"] is not None else bool(run["summary"].get("passed"))
    return "PASS" if passed else "FAIL"


def solve_table(runs):
    """Per task: the medians, p99 and max over the task's runs (µs in summary.json, ms here)."""
    by_task = {}
    for r in runs:
        s = r.get("summary") or {}
        st = s.get("impc_solve_us")
        if not st:
            continue
        split = st.get("by_controller")
        if split:  # avoid task: the avoidance iMPC and the hover recovery that flies the return
            for key, label in (("avoidance", "avoid: avoidance iMPC"), ("recovery", "avoid: hover recovery")):
                if split[key].get("solves", 0) > 0:
                    by_task.setdefault(label, []).append((r["stem"], split[key]))
        else:
            by_task.setdefault(s.get("task", "?"), []).append((r["stem"], st))
    lines = ["| task | runs | median of medians | p99 (worst run) | max (worst run) | paper |",
             "|---|---|---|---|---|---|"]
    for task in sorted(by_task):
        rows = by_task[task]
        meds = sorted(x["median"] for _, x in rows)
        med = meds[len(meds) // 2] if len(meds) % 2 else 0.5 * (meds[len(meds) // 2 - 1] + meds[len(meds) // 2])
        p99 = max(x["p99"] for _, x in rows)
        mx = max(x["max"] for _, x in rows)
        paper = PAPER_SOLVE["avoid" if task in ("avoid", "avoid: avoidance iMPC") else "hover"]
        lines.append("| %s | %d | %.3f ms | %.3f ms | %.3f ms | %s |" % (task, len(rows), med * 1e-3, p99 * 1e-3, mx * 1e-3, paper))
    lines.append("")
    lines.append("| experiment | task | median | p99 | max |")
    lines.append("|---|---|---|---|---|")
    for task in sorted(by_task):
        for stem, x in by_task[task]:
            lines.append("| %s | %s | %.1f µs | %.1f µs | %.1f µs |" % (stem, task, x["median"], x["p99"], x["max"]))
    return lines


def camera_lines(runs):
    rows = [(r["stem"], r["summary"]["camera"]) for r in runs if r.get("summary") and r["summary"].get("camera")]
    if not rows:
        return ["No run used camera perception (oracle perception has no rendering)."]
    platforms = sorted({c.get("platform", "?") for _, c in rows})
    lines = ["Platform: %s." % "; ".join(platforms), "",
             "| experiment | render median | perception median | real-time factor |", "|---|---|---|---|"]
    for stem, c in rows:
        rtf = next((r["summary"].get("real_time_factor") for r in runs if r["stem"] == stem), None)
        lines.append("| %s | %s ms | %s ms | %s |" % (stem, fmt(c.get("render_ms_median"), "", 3),
                                                     fmt(c.get("perception_ms_median"), "", 3),
                                                     ("%.1f×" % rtf) if rtf else "-"))
    return lines


def sweep_lines(runs, sweep):
    """Per experiment: how many seeds pass, and for the others the failed expectations."""
    lines = ["| experiment | passed | failed seeds: what failed |", "|---|---|---|"]
    for r in runs:
        seeds = sweep.get(r["stem"], [])
        if not seeds:
            continue
        ok = [k for k, x in seeds if x.get("summary") and verdict_of(x).startswith("PASS")]
        bad = []
        for k, x in seeds:
            if k in ok:
                continue
            s = x.get("summary")
            if s is None:
                bad.append("%d: no summary" % k)
                continue
            why = [e.get("text", "").split(" within")[0].split(" (")[0] + (" %.3g" % e["value"] if e.get("value") is not None else " never")
                   for e in s.get("expectations", []) if not e.get("passed")]
            bad.append("%d: %s" % (k, ", ".join(why) or s.get("error", "?")))
        lines.append("| %s | %d/%d | %s |" % (r["stem"], len(ok), len(seeds), md_escape("; ".join(bad)) or "-"))
    return lines


def source_state():
    """'commit abc1234' (+ ', working tree modified: a, b' when src/, engine/ or scripts/ differ), or ''."""
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--", "src", "engine", "scripts"],
                               capture_output=True, text=True, timeout=10).stdout.split("\n")
    except (OSError, subprocess.SubprocessError):
        return ""
    if not head:
        return ""
    changed = [line[3:] for line in dirty if line.strip()]
    return "commit %s%s" % (head, (", working tree modified: " + ", ".join(changed)) if changed else "")


def comparison_lines(runs):
    """Sec. IV-A: the robocentric iMPC against the IBVS baseline, time to 0.2 m of the goal."""
    rows = []
    for r in runs:
        s = r.get("summary") or {}
        t = reach_time(s)
        law = s.get("controller")
        if t is not None and law in PAPER_REACH_S:
            rows.append((law, r["stem"], t))
    if not rows:
        return []
    lines = ["## Simulation: robocentric iMPC against IBVS (Sec. IV-A)", "",
             "From (-1, -0.6, -3) to a hover at (0, 0, -1) over four ground targets, the same camera, filter and "
             "input bounds; time from the goal being set (control starts) to within 0.2 m of it.", "",
             "| controller | script | rvs | paper |", "|---|---|---|---|"]
    for law, stem, t in rows:
        lines.append("| %s | `%s` | %s | %.1f s |" % (law.upper(), stem, secs(t), PAPER_REACH_S[law]))
    times = {law: t for law, _, t in rows}
    if "impc" in times and "ibvs" in times and math.isfinite(times["impc"]) and times["impc"] > 0:
        lines += ["", "IBVS / iMPC: rvs %.2f, paper %.2f%s." % (
            times["ibvs"] / times["impc"], PAPER_REACH_S["ibvs"] / PAPER_REACH_S["impc"],
            "" if times["ibvs"] > times["impc"] else " — **finding: the IBVS baseline was not slower in rvs**")]
    return lines + [""]


def write_report(runs, out_dir, argv_note, sweep=None, figures_note=None):
    state = ""
    state_file = os.path.join(out_dir, "source_state.txt")
    if os.path.exists(state_file):
        with open(state_file, encoding="utf-8") as f:
            state = f.read().strip()
    lines = ["# rvs against the paper", "",
             "Li, Lu, He, Zhang, \"Robocentric Model-based Visual Servoing for Quadrotor Flights\", Sec. IV. "
             "Generated by tools/report/rvs_report.py (%s) on %s%s." % (
                 argv_note, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                 (", runs from " + state) if state else ""),
             "Each experiment is scripts/paper/<name>.lua, run with `rvs run` (outputs in the folder of this "
             "report, one sub-folder each; `rvs plot DIR` draws the figures).", ""]
    if figures_note:
        lines += ["*%s*" % figures_note, ""]
    n_pass = sum(1 for r in runs if verdict_of(r).startswith("PASS"))
    lines.append("**%d of %d experiments pass.**" % (n_pass, len(runs)))
    known = [r["stem"] for r in runs if "known-failing" in r["header"]]
    if known:
        lines.append("Known failing (the paper's bound is not met; CTest label paper-known-failing): %s." % ", ".join(known))
    with_preset = [r for r in runs if r.get("paper_preset")]
    if with_preset:
        n_preset = sum(1 for r in with_preset if preset_verdict(r["paper_preset"]) == "PASS")
        lines.append("**The paper's controller as published** (`--set controller.preset=paper`: N = 4 for the "
                     "dodge and the return, N = 12 for hover, P_N = Q; src/flight_computer/controller_presets.cpp) "
                     "**passes %d of %d.** Its failures are measurements, not hidden: the same scripts, bounds and "
                     "seeds, flown by the published numbers (CTest label paper-preset); each failing experiment "
                     "below says why, as measured (README, \"The paper's controller as published\")." % (n_preset, len(with_preset)))
    lines += ["", "## Experiments", ""]
    if with_preset:
        lines += ["| experiment | paper | rvs, paper's controller | verdict | rvs, its own controller | verdict |",
                  "|---|---|---|---|---|---|"]
    else:
        lines += ["| experiment | paper | rvs | verdict |", "|---|---|---|---|"]
    for r in runs:
        h = r["header"]
        row = [md_escape(h.get("title", r["stem"])) + " (`%s`)" % r["stem"], md_escape(h.get("figure", h.get("paper", "-")))]
        if with_preset:
            p = r.get("paper_preset")
            row += [md_escape(rvs_figure(p["measures"], p.get("summary") or {})), preset_verdict(p)] if p else ["-", "-"]
        row += [md_escape(rvs_figure(r["measures"], r.get("summary") or {})), md_escape(verdict_of(r))]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    for r in runs:
        h = r["header"]
        s = r.get("summary") or {}
        lines += ["### %s (`%s`)" % (h.get("title", r["stem"]), os.path.relpath(r["script"], ROOT) if r["script"].startswith(ROOT) else r["script"]), ""]
        for tag, label in (("paper", "Paper"), ("setup", "Setup"), ("bounds", "Bounds")):
            if h.get(tag):
                lines.append("- **%s.** %s" % (label, h[tag]))
        lines.append("- **rvs.** %s" % rvs_figure(r["measures"], s))
        lines.append("- **Verdict: %s**%s" % (verdict_of(r), (" — %s" % h["known-failing"]) if h.get("known-failing") else ""))
        for e in expectation_lines(s):
            lines.append("    - %s" % e)
        p = r.get("paper_preset")
        if p:
            lines.append("- **The paper's controller: %s.** %s" % (preset_verdict(p), rvs_figure(p["measures"], p.get("summary") or {})))
            for e in expectation_lines(p.get("summary") or {}):
                lines.append("    - %s" % e)
            if preset_verdict(p) != "PASS":
                lines.append("    - **Why, as measured:** %s" % (h.get("paper-preset") or
                             "not measured yet (the script's header has no @paper-preset field)"))
        for png in r.get("plots", []):
            lines.append("")
            lines.append("![%s](%s)" % (os.path.splitext(os.path.basename(png))[0], os.path.relpath(png, out_dir)))
        lines.append("")
    if sweep:
        first = next(iter(sweep.values()))
        lines += ["## Seed sweep", "",
                  "Every experiment again with seeds %s (`--sweep`); the verdicts above are the scripts' own seeds." %
                  ", ".join(str(k) for k, _ in first), ""]
        lines += sweep_lines(runs, sweep)
        lines.append("")
    lines += comparison_lines(runs)
    lines += ["## iMPC solve time", "",
              "Wall clock of each 50 Hz solve (summary.json impc_solve_us), on this machine; the paper's are on "
              "the drone's i7-8550U. rvs's avoidance controller runs a longer horizon than the paper's N = 4 "
              "(rvs_avoid_settings() in src/flight_computer/flight_computer.hpp); in the avoid task the hover "
              "recovery flies the return after a dodge (FlightComputerSettings::recovery), so its solves are "
              "listed apart.", ""]
    lines += solve_table(runs)
    lines += ["", "## Camera: rendering and perception", "",
              "Per frame, medians (summary.json camera). Rendering stands in for the RealSense and is not part of "
              "the onboard budget; perception is the onboard blob detection.", ""]
    lines += camera_lines(runs)
    lines += ["", "## What differs from the paper and why", ""]
    for r in runs:
        h = r["header"]
        notes = []
        if h.get("differs"):
            notes.append(h["differs"])
        if h.get("measured"):
            notes.append("*Quoted from the script's header (@measured), not measured in this run:* " + h["measured"])
        if h.get("known-failing"):
            notes.insert(0, "Known failing: " + h["known-failing"])
        if notes:
            lines.append("- **%s.** %s" % (h.get("title", r["stem"]), " ".join(notes)))
    lines.append("")
    path = os.path.join(out_dir, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    return path


# ---------------------------------------------------------------------------------------------
# Running

def find_rvs(explicit):
    candidates = [explicit] if explicit else []
    if os.environ.get("RVS_BINARY"):
        candidates.append(os.environ["RVS_BINARY"])
    build = os.environ.get("RVS_BUILD_DIR", os.path.join(ROOT, "build"))
    candidates.append(os.path.join(build, "tools", "cli", "rvs"))
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    return None


def draw_plots(run, out_dir):
    """PNGs of one run via the plot script (errors; obstacle for a throw): (their paths, None), or
    ([], why) when they could not be drawn."""
    if run.get("summary") is None:
        return [], None
    figures = ["errors"] + (["obstacle"] if any(e.get("kind") == "throw" for e in run["summary"].get("events", [])) else [])
    tool = os.environ.get("RVS_PLOT", PLOT_SCRIPT)
    try:
        p = subprocess.run([tool, out_dir, "--only", ",".join(figures)], capture_output=True, text=True, timeout=300)
    except (OSError, subprocess.SubprocessError) as e:
        print("rvs report: plots of %s: %s" % (run["stem"], e), file=sys.stderr)
        return [], PLOT_FAILED
    if p.returncode == PLOT_EXIT_NO_MATPLOTLIB:
        return [], NO_MATPLOTLIB
    if p.returncode != 0:
        print("rvs report: plots of %s failed: %s" % (run["stem"], p.stderr.strip()[-300:]), file=sys.stderr)
        return [], PLOT_FAILED
    return [line.strip() for line in p.stdout.splitlines() if line.strip().endswith(".png") and os.path.exists(line.strip())], None


PLOT_EXIT_NO_MATPLOTLIB = 3  # tools/plot/rvs_plot.py's exit status without matplotlib
NO_MATPLOTLIB = "not drawn: matplotlib is missing (install Debian's python3-matplotlib; tools/setup does)"
PLOT_FAILED = "not all drawn: rvs plot failed (its messages are above)"


def draw_all_plots(runs, folders, jobs):
    """Each run's figures into run["plots"], `jobs` at a time (drawing a run's figures takes about as
    long as flying it); returns why some are missing, or None."""
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(draw_plots, runs, folders))
    for r, (paths, _) in zip(runs, results):
        r["plots"] = paths
    print("figures: %d runs in %.1f s (-j %d)" % (len(runs), time.monotonic() - t0, jobs), file=sys.stderr)
    problems = {why for _, why in results if why}
    return NO_MATPLOTLIB if NO_MATPLOTLIB in problems else next(iter(problems), None)


def figures_hint(why, args, out):
    """The sentence that says the figures are missing and the command that draws them."""
    cmd = ["rvs", "report", "--no-run", "--out", out]
    if os.path.abspath(args.scripts) != DEFAULT_SCRIPTS:
        cmd += ["--scripts", args.scripts]
    if args.only:
        cmd += ["--only", args.only]
    return "Figures %s. To draw them into this report: `%s`; every figure of one run: `rvs plot %s`." % (
        why, " ".join(cmd), os.path.join(out, "<experiment>"))


def run_one(rvs, script, out_dir, extra):
    os.makedirs(out_dir, exist_ok=True)
    cmd = [rvs, "run", script, "--out", out_dir, "--no-video"] + extra
    t0 = time.monotonic()
    with open(os.path.join(out_dir, "log.txt"), "w", encoding="utf-8") as log:
        log.write("$ %s\n" % " ".join(cmd))
        log.flush()
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    return rc, time.monotonic() - t0


def load_run(script, out_dir, rc=None, wall=None):
    stem = os.path.splitext(os.path.basename(script))[0]
    run = {"stem": stem, "script": script, "header": parse_header(script), "exit": rc, "wall_s": wall,
           "summary": None, "measures": {}}
    sp = os.path.join(out_dir, "summary.json")
    if os.path.exists(sp):
        with open(sp, encoding="utf-8") as f:
            run["summary"] = json.load(f)
        run["measures"] = measure(run["summary"], read_telemetry(os.path.join(out_dir, "telemetry.csv")))
    return run


def main(argv=None):
    ap = argparse.ArgumentParser(description="Run the paper suite and write report.md (rvs against the paper).")
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "report"), help="run folder (default runs/report)")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="scenarios run at once")
    ap.add_argument("--rvs", help="the rvs binary (default $RVS_BINARY, else $RVS_BUILD_DIR or build/ tools/cli/rvs)")
    ap.add_argument("--scripts", default=DEFAULT_SCRIPTS, help="folder of the suite's .lua (default scripts/paper)")
    ap.add_argument("--only", help="comma-separated script names (stems) to run")
    ap.add_argument("--seed", type=int, help="passed to rvs run --seed")
    ap.add_argument("--perception", choices=("camera", "oracle"), help="passed to rvs run (the suite's verdicts are with the camera)")
    ap.add_argument("--sweep", help="also run every script with these seeds: 1-6 or 1,4,9")
    ap.add_argument("--no-plots", action="store_true",
                    help="leave each experiment's figures out of report.md (faster; it says how to draw them)")
    ap.add_argument("--plots", action="store_true", help=argparse.SUPPRESS)  # the default now; old command lines
    ap.add_argument("--no-run", action="store_true", help="write the report from the run folder as it is")
    ap.add_argument("--no-paper-preset", action="store_true",
                    help="do not also fly every script with the paper's controller (--set controller.preset=paper)")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error("-j must be at least 1")
    sweep_seeds = []
    if args.sweep:
        try:
            for part in args.sweep.split(","):
                lo, _, hi = part.strip().partition("-")
                sweep_seeds += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
        except ValueError:
            ap.error("--sweep takes seeds like 1-6 or 1,4,9")
    if not os.path.isdir(args.scripts):
        print("rvs report: no folder %s" % args.scripts, file=sys.stderr)
        return 2
    def paper_order(name):
        stem = os.path.splitext(name)[0]
        return (PAPER_ORDER.index(stem), "") if stem in PAPER_ORDER else (len(PAPER_ORDER), stem)
    scripts = [os.path.join(args.scripts, f)
               for f in sorted((f for f in os.listdir(args.scripts) if f.endswith(".lua")), key=paper_order)]
    if args.only:
        wanted = {x.strip() for x in args.only.split(",") if x.strip()}
        unknown = wanted - {os.path.splitext(os.path.basename(s))[0] for s in scripts}
        if unknown:
            print("rvs report: no script named %s in %s" % (", ".join(sorted(unknown)), args.scripts), file=sys.stderr)
            return 2
        scripts = [s for s in scripts if os.path.splitext(os.path.basename(s))[0] in wanted]
    if not scripts:
        print("rvs report: no .lua in %s" % args.scripts, file=sys.stderr)
        return 2
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    stems = [os.path.splitext(os.path.basename(s))[0] for s in scripts]
    results = {}
    note = "--no-run" if args.no_run else "camera perception unless noted"
    if not args.no_run:
        rvs = find_rvs(args.rvs)
        if rvs is None:
            print("rvs report: no rvs binary (build it, or give --rvs / $RVS_BINARY)", file=sys.stderr)
            return 2
        extra = []
        if args.seed is not None:
            extra += ["--seed", str(args.seed)]
        if args.perception:
            extra += ["--perception", args.perception]
            note = "--perception " + args.perception
        if args.seed is not None:
            note += ", --seed %d" % args.seed
        state = source_state()
        if state:
            with open(os.path.join(out, "source_state.txt"), "w", encoding="utf-8") as f:
                f.write(state + "\n")
        t0 = time.monotonic()
        jobs = [(s, stem, extra) for s, stem in zip(scripts, stems)]
        if not args.no_paper_preset:
            jobs += [(s, stem + ".paper-preset", extra + ["--set", "controller.preset=paper"]) for s, stem in zip(scripts, stems)]
        no_seed = ["--perception", args.perception] if args.perception else []
        jobs += [(s, "%s.seed%d" % (stem, k), no_seed + ["--seed", str(k)])
                 for k in sweep_seeds for s, stem in zip(scripts, stems)]
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = {pool.submit(run_one, rvs, s, os.path.join(out, folder), ex): folder for s, folder, ex in jobs}
            for fut in concurrent.futures.as_completed(futures):
                folder = futures[fut]
                rc, wall = fut.result()
                results[folder] = (rc, wall)
                print("%-28s exit %d  %5.1f s" % (folder, rc, wall), file=sys.stderr)
        print("suite: %d runs in %.1f s (-j %d)" % (len(jobs), time.monotonic() - t0, args.jobs), file=sys.stderr)
    runs = [load_run(s, os.path.join(out, stem), *results.get(stem, (None, None))) for s, stem in zip(scripts, stems)]
    for r, s, stem in zip(runs, scripts, stems):
        folder = stem + ".paper-preset"
        if not args.no_paper_preset and os.path.exists(os.path.join(out, folder, "summary.json")):
            r["paper_preset"] = load_run(s, os.path.join(out, folder), *results.get(folder, (None, None)))
    why = "left out (--no-plots)" if args.no_plots else draw_all_plots(runs, [os.path.join(out, s) for s in stems], args.jobs)
    figures_note = figures_hint(why, args, out) if why else None
    if figures_note:
        print("rvs report: " + figures_note.replace("`", ""), file=sys.stderr)
    sweep = {}
    for k in sweep_seeds:
        for s, stem in zip(scripts, stems):
            folder = "%s.seed%d" % (stem, k)
            sweep.setdefault(stem, []).append((k, load_run(s, os.path.join(out, folder), *results.get(folder, (None, None)))))
    path = write_report(runs, out, note, sweep, figures_note)
    print(path)
    unexpected = [r["stem"] for r in runs
                  if not (verdict_of(r).startswith("PASS") or verdict_of(r) == "FAIL (known)")]
    return 1 if unexpected else 0


if __name__ == "__main__":
    sys.exit(main())
