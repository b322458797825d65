#!/usr/bin/python3
"""Plots of one rvs run, like the paper's figures: PNGs from RUN_DIR/telemetry.csv + summary.json.

Usage:
    tools/plot/rvs_plot.py RUN_DIR [--out DIR] [--only NAME[,NAME...]] [--list]

RUN_DIR is what `rvs run --out RUN_DIR` wrote. PNGs go to RUN_DIR/plots/ (or --out), 150 dpi; the
path of each PNG written is printed on stdout, one per line; notes (a figure skipped, a fallback
used) go to stderr.

Called by `rvs plot DIR [ARGS...]`, which execs `<source>/tools/plot/rvs_plot.py DIR [ARGS...]`
(the shebang is Debian's /usr/bin/python3; `python3 rvs_plot.py ...` works too: an interpreter
without matplotlib, e.g. a pyenv one, re-executes the script under /usr/bin/python3). Needs only
python3-matplotlib and python3-numpy (tools/setup installs them); the Agg backend, no display.

Figures (the keys of FIGURES, in order; --only picks some):
    errors      position and direction error vs time, event periods shaded  (paper Figs. 9, 12, 14, 16)
    obstacle    obstacle distance and estimated relative obstacle speed      (paper Fig. 18)
    inputs      commanded body rates and thrust against the iMPC bounds     (paper Fig. 5)
    state       estimated vs true p, v, g, r                                  (paper Fig. 7)
    state_error estimation error distributions after convergence            (paper Fig. 7, right)
    solve_time  iMPC solve time per controller, log axis (per step if telemetry has impc_solve_us)
    trajectory  drone (and thrown ball) in the world: top-down and side view

Inputs. telemetry.csv: one header line of column names (column_table() in
engine/sim/observers/telemetry_recorder.cpp), then numeric rows; only t_s is required, each figure
uses what is there. A last line cut short (a run that crashed while writing) is dropped with a
note. summary.json is optional; the keys used, when present:
    events          [{"t": s, "kind": "throw"|"push"|"spin"|"torque"|"dropout"|"wind",
                      "duration": s  or  "t_end": s}]  (a zero length draws a line)
    limits          {"u_min": [wx, wy, wz, aT], "u_max": [...]} (rad/s, m/s^2), optionally
                    "safe_distance_m"; without it the paper's bounds (ImpcSettings::paper_hover() /
                    paper_avoid() in src/control/impc.hpp) are drawn, labelled as a fallback
    safe_distance_m d of Eq. (23) (also read from "limits")
    task            "avoid" | "hover-two-targets" | "hover-one-target" (else inferred from telemetry)
    targets         [[x, y, z], ...] or [{"world_p_m": [x, y, z]}, ...] (world, m)
    collisions      [{"t": s, "object": "ball 'name' (event 1)", "world_p_m": [x, y, z]}] (contact
                    point on the drone, world; optionally "clearance_m"), marked in obstacle and
                    trajectory
    throws          [{"event": k, "name": "ball", "seen": {"t": s, ...} or null}]: a ball never seen
                    gets no estimated line in obstacle, a note instead (the estimate is parked)
    impc_solve_us   {"median": us, "p99": us, "max": us, optionally "by_controller":
                      {"avoidance": {...}, "recovery": {...}}} (the avoid task's two iMPCs)
Optional telemetry columns used when present: impc_solve_us (per-step solve time),
avoidance_engaged (avoid task: 1 while the avoidance iMPC flies, 0 while the hover recovery does),
est_v_obs_{x,y,z}_mps (the model's v_obs, the obstacle velocity in B; relative = v_obs - v),
p_h_{x,y,z}_m (hover goal in B; else fitted from true_p and true_position_error_m).

Exit codes: 0 PNGs written (figures that do not apply are skipped with a note); 1 a figure failed
(a bug; the others are still written; RVS_PLOT_DEBUG=1 shows the traceback); 2 bad command line,
or a missing/garbled telemetry.csv or summary.json (the message names file:line); 3 matplotlib
missing; 5 a PNG could not be written.

Adding a figure: write `def fig_NAME(run) -> Figure | Skip` and add it to FIGURES. A sweep mode
will get its own table next to FIGURES, fed by several runs.
"""

import argparse
import json
import math
import os
import sys
import textwrap

EXIT_BAD_INPUT = 2
EXIT_NO_MATPLOTLIB = 3
EXIT_CANNOT_WRITE = 5
DPI = 150


def _import_matplotlib():
    """Matplotlib with the Agg backend, or re-exec under Debian's python3 (pyenv etc. lack it)."""
    try:
        import matplotlib
    except ImportError:
        debian = "/usr/bin/python3"
        if (os.environ.get("RVS_PLOT_REEXEC") != "1" and os.path.exists(debian)
                and os.path.realpath(sys.executable) != os.path.realpath(debian)):
            os.environ["RVS_PLOT_REEXEC"] = "1"
            os.execv(debian, [debian, os.path.abspath(__file__)] + sys.argv[1:])
        sys.stderr.write("rvs_plot: matplotlib is not available to %s; install Debian's "
                         "python3-matplotlib (tools/setup does) and run with /usr/bin/python3\n"
                         % sys.executable)
        sys.exit(EXIT_NO_MATPLOTLIB)
    matplotlib.use("Agg")
    return matplotlib


matplotlib = _import_matplotlib()
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Style: one colour per axis (x red, y green, z blue), truth solid, estimate dashed.
AXIS_COLOURS = {"x": "#d62728", "y": "#2ca02c", "z": "#1f77b4"}
NORM_COLOUR = "#222222"
EST_STYLE = {"linestyle": "--", "linewidth": 1.4}
TRUE_STYLE = {"linestyle": "-", "linewidth": 1.2}
LIMIT_STYLE = {"color": "#444444", "linestyle": ":", "linewidth": 1.4}
MEASURED_COLOUR = "#9467bd"
EVENT_COLOURS = {"throw": "#e45756", "push": "#f58518", "spin": "#b279a2", "torque": "#ff9da6",
                 "dropout": "#9d9d9d", "wind": "#72b7b2"}
TRACKED_COLOUR = "#4c78a8"
# The paper's input bounds (u_min, u_max) for (wx, wy, wz, aT): src/control/impc.cpp.
PAPER_LIMITS = {
    "hover": ((-3.5, -3.5, -1.75, 5.0), (3.5, 3.5, 1.75, 12.0), "paper_hover()"),
    "avoid": ((-7.0, -7.0, -5.0, 2.0), (7.0, 7.0, 5.0, 16.0), "paper_avoid()"),
}
PAPER_SAFE_DISTANCE_M = 2.0  # d of Eq. (23), ImpcSettings::paper_avoid()
PAPER_SOLVE_MS = {"hover": 6.4, "avoid": 18.0}  # Sec. IV-E/F averages on an i7-8550U
MPC_PERIOD_US = 20000.0  # 50 Hz
PARKED_OBSTACLE_M = 99.0  # the engine parks an absent obstacle at (100, 0, 0) in B

# Figure sizes in inches (PNG pixels = size x DPI; fixed, so that a PNG's size says which figure).
SIZES = {"errors": (10, 6.5), "obstacle": (10, 6.5), "inputs": (10, 8), "state": (13, 10),
         "state_error": (12, 3.6), "solve_time": (10, 4.2), "trajectory": (13, 5.5), "success": (15, 4.4)}

plt.rcParams.update({
    "figure.dpi": DPI, "savefig.dpi": DPI, "font.size": 9, "axes.titlesize": 10,
    "axes.labelsize": 9, "legend.fontsize": 8, "axes.grid": True, "grid.alpha": 0.3,
    "axes.spines.top": False, "axes.spines.right": False, "figure.titlesize": 12,
})


class InputError(Exception):
    """A user-caused problem with the input files: the message names file:line."""


class Skip:
    """A figure that does not apply to this run, with the reason."""

    def __init__(self, reason):
        self.reason = reason


# ---------------------------------------------------------------------------------------------
# Loading


def read_telemetry(path):
    """Columns of telemetry.csv as {name: float array}, and notes. Raises InputError."""
    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            text = f.read()
    except FileNotFoundError:
        raise InputError("%s: no such file (is this a run folder written by `rvs run --out`?)" % path)
    except (OSError, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read: %s" % (path, e))
    notes = []
    lines = text.split("\n")
    cut_short = not text.endswith("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or not lines[0].strip():
        raise InputError("%s:1: empty; expected a header line of column names starting with t_s" % path)
    header = [h.strip() for h in lines[0].split(",")]
    if "t_s" not in header:
        raise InputError("%s:1: the header has no t_s column (got '%s')" % (path, lines[0][:80]))
    for i, name in enumerate(header):
        if not name:
            raise InputError("%s:1: column %d has an empty name" % (path, i + 1))
        if header.index(name) != i:
            raise InputError("%s:1: column '%s' appears twice" % (path, name))
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        fields = line.split(",")
        last = n == len(lines)
        if len(fields) != len(header):
            if last and cut_short and len(fields) < len(header):
                notes.append("%s:%d: last line cut short (run interrupted?); dropped" % (path, n))
                break
            raise InputError("%s:%d: %d fields, the header has %d" % (path, n, len(fields), len(header)))
        try:
            rows.append([float(v) if v else np.nan for v in fields])  # empty: no value at that instant
        except ValueError:
            bad = next(i for i, v in enumerate(fields) if not _is_float(v))
            if last and cut_short:
                notes.append("%s:%d: last line cut short (run interrupted?); dropped" % (path, n))
                break
            raise InputError("%s:%d: column %s: '%s' is not a number"
                             % (path, n, header[bad], fields[bad][:40]))
    if not rows:
        raise InputError("%s:2: no data rows after the header" % path)
    data = np.array(rows, dtype=float)
    t = data[:, header.index("t_s")]
    if not np.all(np.isfinite(t)):
        n = int(np.argmax(~np.isfinite(t))) + 2
        raise InputError("%s:%d: t_s is not finite" % (path, n))
    if np.any(np.diff(t) < 0):
        n = int(np.argmax(np.diff(t) < 0)) + 3
        raise InputError("%s:%d: t_s goes backwards" % (path, n))
    return {name: data[:, i] for i, name in enumerate(header)}, notes


def _is_float(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


def read_summary(path):
    """summary.json as a dict ({} when absent, with a note). Raises InputError when garbled."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        return {}, ["%s: not found; plotting from telemetry alone" % path]
    except (OSError, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read: %s" % (path, e))
    try:
        summary = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError("%s:%d:%d: not valid JSON: %s" % (path, e.lineno, e.colno, e.msg))
    if not isinstance(summary, dict):
        raise InputError("%s:1: expected a JSON object at the top level" % path)
    return summary, []


class Run:
    """One run: telemetry columns, summary and what follows from them."""

    def __init__(self, run_dir, columns, summary):
        self.dir = run_dir
        self.name = os.path.basename(os.path.normpath(run_dir))
        self.cols = columns
        self.summary = summary
        self.t = columns["t_s"]
        self.notes = []
        self.failed = []

    def has(self, *names):
        return all(n in self.cols for n in names)

    def col(self, name):
        return self.cols.get(name)

    def vec(self, stem, unit):
        """N x 3 array of stem_{x,y,z}[_unit], or None when a component is missing."""
        suffix = "_" + unit if unit else ""
        names = ["%s_%s%s" % (stem, a, suffix) for a in "xyz"]
        if not self.has(*names):
            return None
        return np.column_stack([self.cols[n] for n in names])

    @property
    def title(self):
        s = self.summary
        parts = [s.get("scenario", self.name)]
        if "seed" in s:
            parts.append("seed %s" % s["seed"])
        task = self.task()
        if task:
            parts.append(task)
        return ", ".join(str(p) for p in parts)

    def estimator_ready(self):
        """Rows where the filter has initialised (its gravity estimate is non-zero)."""
        g = self.vec("est_g", "mps2")
        if g is None:
            return np.ones_like(self.t, dtype=bool)
        return np.linalg.norm(g, axis=1) > 1e-9

    def true_obstacle(self):
        """N x 3 true p_obs with NaN where no ball is in flight, or None."""
        p = self.vec("true_p_obs", "m")
        if p is None:
            return None
        p = p.copy()
        p[np.linalg.norm(p, axis=1) > PARKED_OBSTACLE_M] = np.nan
        return p

    def tracked(self):
        """Boolean rows where the estimator tracks an obstacle, or None."""
        p = self.vec("est_p_obs", "m")
        flag = self.col("obstacle_tracked")
        if flag is not None:
            return flag > 0.5
        if p is None:
            return None
        n = np.linalg.norm(p, axis=1)
        return (n > 1e-9) & (n < PARKED_OBSTACLE_M)

    def est_obstacle(self):
        p = self.vec("est_p_obs", "m")
        tracked = self.tracked()
        if p is None or tracked is None:
            return None
        p = p.copy()
        p[~tracked] = np.nan
        return p

    def collisions(self):
        """summary.json's contacts as [{"t", "object", "world_p" (3 or None), "clearance" (m or None)}].
        The clearance is the record's own, else telemetry clearance_m at the contact time."""
        out = []
        records = self.summary.get("collisions")
        for i, c in enumerate(records if isinstance(records, list) else []):
            if not isinstance(c, dict) or not _numbers([c.get("t")], 1):
                self.notes.append("summary.json: collisions[%d] has no numeric t; not marked" % i)
                continue
            p = c.get("world_p_m")
            clearance = c.get("clearance_m") if _numbers([c.get("clearance_m")], 1) else self.clearance_at(c["t"])
            out.append({"t": float(c["t"]), "object": str(c.get("object", "contact")),
                        "world_p": np.array(p, dtype=float) if _numbers(p, 3) else None, "clearance": clearance})
        return out

    def clearance_at(self, t):
        c = self.col("clearance_m")
        if c is None:
            return None
        good = np.isfinite(c) & (c < 1e6)  # the engine writes 1e9 before there is anything to clear
        return float(np.interp(t, self.t[good], c[good])) if good.any() else None

    def obstacle_estimated(self):
        """True when the estimator tracked an obstacle at some row (else its p_obs stayed parked)."""
        tracked = self.tracked()
        return tracked is not None and bool(tracked.any())

    def throws(self):
        throws = self.summary.get("throws")
        return [th for th in throws if isinstance(th, dict)] if isinstance(throws, list) else []

    def unseen_throws(self):
        """'name' (event k) of each throw summary.json says the camera never saw ("seen": null)."""
        return ["'%s' (event %s)" % (th.get("name", "ball"), th.get("event", "?"))
                for th in self.throws() if "seen" in th and th["seen"] is None]

    def has_obstacle(self):
        p = self.true_obstacle()
        tracked = self.tracked()
        return (p is not None and np.any(np.isfinite(p[:, 0]))) or (tracked is not None and tracked.any())

    def task(self):
        task = self.summary.get("task")
        if isinstance(task, str) and task:
            return task
        return None

    def task_kind(self):
        """'avoid' or 'hover': the summary's task, else inferred from the telemetry."""
        task = self.task()
        if task:
            return "avoid" if "avoid" in task else "hover"
        # The scenario name says nothing reliable (`rvs run --task hover` keeps the default's name).
        return "avoid" if self.has_obstacle() else "hover"

    def one_target(self):
        """True when the run has one target: the engine then logs r as a constant e2."""
        if self.task():
            return self.task() == "hover-one-target"
        r = self.vec("true_r", "")
        return r is not None and bool(np.all(r == np.array([0.0, 1.0, 0.0])))

    def limits(self):
        """(u_min, u_max, legend label, caption note): summary.json "limits", else the paper's."""
        lim = self.summary.get("limits")
        if isinstance(lim, dict):
            lo, hi = lim.get("u_min"), lim.get("u_max")
            if _numbers(lo, 4) and _numbers(hi, 4):
                return tuple(lo), tuple(hi), "bounds", "bounds from summary.json"
            self.notes.append("summary.json: 'limits' lacks u_min/u_max of 4 numbers; using the paper's")
        lo, hi, where = PAPER_LIMITS[self.task_kind()]
        return (lo, hi, "bounds (paper, fallback)",
                "bounds: the paper's, ImpcSettings::%s (fallback: summary.json has no limits)" % where)

    def safe_distance(self):
        """(d, label) or (None, None)."""
        for holder in (self.summary, self.summary.get("limits")):
            if isinstance(holder, dict) and _numbers([holder.get("safe_distance_m")], 1):
                return float(holder["safe_distance_m"]), "safe distance d = %g m" % holder["safe_distance_m"]
        if self.task_kind() == "avoid":
            return PAPER_SAFE_DISTANCE_M, "safe distance d = 2 m (paper; fallback)"
        return None, None

    def events(self):
        """([(t, kind, duration)], caption): the summary's events, or none with the reason."""
        ev = self.summary.get("events")
        if ev is None:
            return [], "summary.json has no \"events\": nothing shaded"
        if not isinstance(ev, list):
            self.notes.append("summary.json: 'events' is not a list; ignored")
            return [], "summary.json \"events\" unreadable: nothing shaded"
        out = []
        for i, e in enumerate(ev):
            if not isinstance(e, dict) or not _numbers([e.get("t")], 1):
                self.notes.append("summary.json: events[%d] has no numeric t; ignored" % i)
                continue
            t, d = float(e["t"]), e.get("duration")
            if not _numbers([d], 1):
                d = e["t_end"] - t if _numbers([e.get("t_end")], 1) else 0.0
            out.append((t, str(e.get("kind", "event")), max(float(d), 0.0)))
        return out, (None if out else "no events in this run")

    def hover_goal(self):
        """(N x 3 p_h in B, label) or (None, reason). Rows before the goal is set are NaN."""
        ph = self.vec("p_h", "m")
        if ph is not None:
            ph = ph.copy()
            ph[np.all(ph == 0.0, axis=1)] = np.nan  # the engine writes 0 until the goal is set
            return ph, "p_h from telemetry"
        p, e = self.vec("true_p", "m"), self.col("true_position_error_m")
        if p is None or e is None:
            return None, "no true_p / true_position_error_m columns"
        # |p - c|^2 = e^2 is linear in (c, |c|^2): 2 p.c - k = |p|^2 - e^2. The goal is fixed once
        # set (error > 0), so a least-squares fit recovers it; a poor fit means it moved.
        rows = np.isfinite(e) & (e > 1e-9) & np.all(np.isfinite(p), axis=1)
        if rows.sum() < 20:
            return None, "too few rows with a goal"
        P, E = p[rows], e[rows]
        A = np.column_stack([2.0 * P, -np.ones(len(P))])
        b = np.sum(P * P, axis=1) - E * E
        sol, _, rank, _ = np.linalg.lstsq(A, b, rcond=None)
        if rank < 4:
            return None, "the drone did not move enough to locate p_h"
        c = sol[:3]
        resid = np.sqrt(np.mean((np.linalg.norm(P - c, axis=1) - E) ** 2))
        if not np.isfinite(resid) or resid > 5e-3:
            return None, "p_h is not constant (fit residual %.3g m)" % resid
        out = np.full_like(p, np.nan)
        first = int(np.argmax(rows))
        out[first:] = c
        return out, "p_h fitted from telemetry (residual %.1g m)" % resid


def _numbers(xs, n):
    return (isinstance(xs, (list, tuple)) and len(xs) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in xs))


def load_run(run_dir):
    columns, notes = read_telemetry(os.path.join(run_dir, "telemetry.csv"))
    summary, more = read_summary(os.path.join(run_dir, "summary.json"))
    run = Run(run_dir, columns, summary)
    run.notes.extend(notes + more)
    return run


# ---------------------------------------------------------------------------------------------
# Helpers for the figures


def world_R_body(run):
    """N x 3 x 3 rotations from the qw, qx, qy, qz columns, or None."""
    if not run.has("qw", "qx", "qy", "qz"):
        return None
    w, x, y, z = (run.cols[k] for k in ("qw", "qx", "qy", "qz"))
    n = np.sqrt(w * w + x * x + y * y + z * z)
    n[n == 0] = 1.0
    w, x, y, z = w / n, x / n, y / n, z / n
    R = np.empty((len(w), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def segments(mask):
    """[(start, stop)] index ranges where mask is true."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def relative_velocity(t, p, omega):
    """v_obs - v in B from body-frame p_obs: dp/dt + w x p (model (4)), over finite runs of p."""
    out = np.full_like(p, np.nan)
    for a, b in segments(np.all(np.isfinite(p), axis=1)):
        if b - a < 3:
            continue
        dp = np.gradient(p[a:b], t[a:b], axis=0)
        out[a:b] = dp + (np.cross(omega[a:b], p[a:b]) if omega is not None else 0.0)
    return out


def shade_events(ax, events, label_once):
    """Shade event periods (a line for instantaneous ones); label each kind once per figure."""
    for t, kind, duration in events:
        colour = EVENT_COLOURS.get(kind, "#bbbbbb")
        label = None if kind in label_once else "%s" % kind
        label_once.add(kind)
        if duration > 0:
            ax.axvspan(t, t + duration, color=colour, alpha=0.22, label=label, lw=0)
        else:
            ax.axvline(t, color=colour, linewidth=1.6, alpha=0.8, label=label)


def strip_mask(ax, t, mask, colour, label):
    """A thin bar along the bottom of the axes where mask holds (kept apart from event shading)."""
    first = True
    for a, b in segments(mask):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], ymin=0.0, ymax=0.035, color=colour, alpha=0.9, lw=0,
                   label=label if first else None)
        first = False


def legend_right(ax, **kw):
    """Legend outside the axes on the right, so that it hides no data."""
    if not ax.get_legend_handles_labels()[0]:
        return
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def new_figure(size, title, run, rows=1, cols=1, **kw):
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False, **kw)
    fig.rvs_titles = (title, run.title)
    return fig, axes


def caption(fig, lines):
    """Small grey notes under the axes: what was shaded, what fell back, what is missing."""
    fig.rvs_caption = [l for l in lines if l]


def finish(fig, tight=True):
    """Axes laid out below two title lines and above the caption (margins in inches)."""
    w, h = fig.get_figwidth(), fig.get_figheight()
    lines, width = [], int(w * 17.5)
    for item in getattr(fig, "rvs_caption", []):
        for piece in textwrap.wrap(item, width=width):
            if lines and len(lines[-1]) + 7 + len(piece) <= width:
                lines[-1] += "   ·   " + piece
            else:
                lines.append(piece)
    if tight:
        fig.tight_layout(rect=(0, (0.12 + 0.15 * len(lines)) / h, 1, 1 - 0.52 / h))
    if lines:
        fig.text(0.01, 0.04 / h, "\n".join(lines), fontsize=7.5, color="#555555", ha="left", va="bottom",
                 linespacing=1.35)
    title, subtitle = fig.rvs_titles
    # Added after tight_layout so that it leaves the rectangle above alone.
    fig.suptitle(title, fontweight="bold", y=1 - 0.07 / h, va="top")
    fig.text(0.5, 1 - 0.31 / h, subtitle, ha="center", va="top", fontsize=8.5, color="#555555")


COLLISION_COLOUR = "#8b0000"
COLLISION_LABELS_MAX = 3  # more contacts than this share one legend entry


def collision_labels(collisions):
    """One legend label per contact, or one for them all when there are many."""
    if len(collisions) > COLLISION_LABELS_MAX:
        return ["%d contacts (first %.3f s)" % (len(collisions), collisions[0]["t"])] + [None] * (len(collisions) - 1)
    return ["contact: %s at %.3f s" % (c["object"], c["t"]) for c in collisions]


def mark_collisions_in_time(ax_d, ax_v, collisions):
    """A line at each contact in both panels; a cross on the clearance curve at the contact."""
    style = {"color": COLLISION_COLOUR, "linewidth": 1.4, "linestyle": "-."}
    for c, label in zip(collisions, collision_labels(collisions)):
        marked = c["clearance"] is not None
        ax_d.axvline(c["t"], zorder=4, label=None if marked else label, **style)
        ax_v.axvline(c["t"], zorder=4, **style)
        if marked:
            # One point: the line style only shows in the legend, next to the cross.
            ax_d.plot([c["t"]], [max(c["clearance"], 0.0)], marker="X", markersize=10, markeredgecolor="white",
                      zorder=6, label=label, **style)


def mark_collisions_in_space(ax, run, h, vert):
    """A cross where each contact touched the drone (summary.json world_p_m; else the drone's
    position at that moment)."""
    x = run.vec("world", "m")
    for c, label in zip(run.collisions(), collision_labels(run.collisions())):
        p = c["world_p"]
        if p is None:
            p = np.array([np.interp(c["t"], run.t, x[:, k]) for k in range(3)])
        ax.plot(p[h], vert(p), "X", color=COLLISION_COLOUR, markersize=13, markeredgecolor="white",
                markeredgewidth=1.2, label=label, zorder=6)


def xlim_all(axes, t):
    for ax in np.ravel(axes):
        ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1.0)


# ---------------------------------------------------------------------------------------------
# Figures


def fig_errors(run):
    """Position error (components in B and norm) and direction error, events shaded."""
    e = run.col("true_position_error_m")
    if e is None:
        return Skip("telemetry has no true_position_error_m column")
    t = run.t
    fig, axes = new_figure(SIZES["errors"], "Position and direction error (cf. paper Figs. 9, 12, 14, 16)",
                           run, 2, 1, sharex=True)
    ax_p, ax_r = axes[0, 0], axes[1, 0]
    events, why = run.events()
    seen = set()
    notes = []
    goal, goal_label = run.hover_goal()
    p = run.vec("true_p", "m")
    if goal is not None and p is not None:
        d = p - goal
        for i, a in enumerate("xyz"):
            ax_p.plot(t, d[:, i], color=AXIS_COLOURS[a], label="$\\delta p_%s$ (true, body)" % a, **TRUE_STYLE)
        notes.append(goal_label)
    else:
        notes.append("components not shown: %s" % goal_label)
    ax_p.plot(t, e, color=NORM_COLOUR, linewidth=1.8, label="$\\|\\delta p\\|$ true")
    est_p = run.vec("est_p", "m")
    if goal is not None and est_p is not None:
        ready = run.estimator_ready()
        en = np.linalg.norm(est_p - goal, axis=1)
        en[~ready] = np.nan
        ax_p.plot(t, en, color=NORM_COLOUR, alpha=0.6, label="$\\|\\delta p\\|$ estimated", **EST_STYLE)
    ax_p.set_ylabel("position error (m)")
    ax_p.set_title("(a) position error $p - p_h$ of target $i$ in the body frame")
    shade_events(ax_p, events, seen)
    tracked = run.tracked()
    if tracked is not None and tracked.any():
        strip_mask(ax_p, t, tracked, TRACKED_COLOUR, "obstacle tracked (estimator)")

    r = run.col("true_direction_error_rad")
    if r is not None:
        ax_r.plot(t, r, color=NORM_COLOUR, linewidth=1.8, label="$\\|\\delta r\\| = \\|r \\boxminus r_h\\|$ true")
        if run.one_target():
            ax_r.text(0.5, 0.6, "one target (model (1)): the direction is not controlled",
                      transform=ax_r.transAxes, ha="center", color="#777777")
    else:
        ax_r.text(0.5, 0.5, "telemetry has no true_direction_error_rad", transform=ax_r.transAxes,
                  ha="center", color="#777777")
    ax_r.set_ylabel("direction error (rad)")
    ax_r.set_xlabel("time (s)")
    ax_r.set_title("(b) direction error")
    shade_events(ax_r, events, set(seen))
    for ax in (ax_p, ax_r):
        legend_right(ax)
    xlim_all(axes, t)
    caption(fig, ["shaded: " + why if why else "shaded: event periods from summary.json"] + notes)
    finish(fig)
    return fig


def sighting_notes(run):
    """What the obstacle figure says about balls the drone never saw; [] when it saw them all.
    Without a sighting the estimate holds a parked placeholder, which is no estimate to draw."""
    unseen = run.unseen_throws()
    if run.obstacle_estimated():
        return ["ball %s: never seen by the camera" % name for name in unseen]
    throws, seen = run.throws(), run.col("obstacle_seen")
    if throws:
        never_seen = len(unseen) == len(throws)
    else:
        never_seen = seen is not None and not np.any(seen > 0)
    if never_seen:
        who = "ball " + ", ".join(unseen) if unseen else "the ball"
        return ["%s: never seen by the camera (no estimate to draw)" % who]
    if throws or seen is not None:
        return ["seen by the camera but never tracked by the estimator (no estimate to draw)"]
    return ["never tracked by the estimator (no estimate to draw)"]


def scale_rows(t, tracked, true_p):
    """The rows the distance axis is scaled to: those tracked, else the true approach (no farther
    than where the ball was released), else all."""
    if tracked is not None and tracked.any():
        return tracked
    if true_p is not None:
        d = np.linalg.norm(true_p, axis=1)
        flying = np.isfinite(d)
        if flying.any():
            return flying & (d <= d[np.argmax(flying)])
    return np.ones_like(t, dtype=bool)


def write_sighting_notes(axes, notes):
    for ax in axes:
        if notes:
            ax.text(0.5, 0.93, "\n".join(notes), transform=ax.transAxes, ha="center", va="top", fontsize=10,
                    color="#555555", bbox={"facecolor": "white", "edgecolor": "#bbbbbb", "alpha": 0.9}, zorder=7)


def fig_obstacle(run):
    """Obstacle distance (clearance, |p_obs| estimated vs true) and relative speed."""
    if not run.has_obstacle():
        return Skip("no obstacle in this run")
    t = run.t
    true_p = run.true_obstacle()
    estimated = run.obstacle_estimated()
    est_p = run.est_obstacle() if estimated else None
    omega = run.vec("body_rate", "radps")
    fig, axes = new_figure(SIZES["obstacle"], "Obstacle distance and relative speed (cf. paper Fig. 18)",
                           run, 2, 1, sharex=True)
    ax_d, ax_v = axes[0, 0], axes[1, 0]
    tracked = run.tracked()
    events, why = run.events()
    seen = set()
    for ax in (ax_d, ax_v):
        shade_events(ax, events, seen)
        if tracked is not None and tracked.any():
            strip_mask(ax, t, tracked, TRACKED_COLOUR, "obstacle tracked (estimator)")
    if true_p is not None:
        ax_d.plot(t, np.linalg.norm(true_p, axis=1), color="#1f77b4", label="$\\|p_{obs}\\|$ true", **TRUE_STYLE)
    if est_p is not None:
        ax_d.plot(t, np.linalg.norm(est_p, axis=1), color="#ff7f0e", label="$\\|p_{obs}\\|$ estimated", **EST_STYLE)
    clear = run.col("clearance_m")
    if clear is not None:
        c = clear.copy()
        c[~np.isfinite(c) | (c > 1e6)] = np.nan
        ax_d.plot(t, c, color="#2ca02c", linewidth=1.2, label="clearance (FCL)")
        mc = run.summary.get("min_clearance_m")
        if _numbers([mc], 1):
            i = int(np.nanargmin(c)) if np.any(np.isfinite(c)) else None
            if i is not None:
                ax_d.plot(t[i], c[i], "v", color="#2ca02c", markersize=7,
                          label="closest approach %.3f m" % float(mc))
    d, d_label = run.safe_distance()
    if d is not None:
        ax_d.axhline(d, label=d_label, **LIMIT_STYLE)
    mark_collisions_in_time(ax_d, ax_v, run.collisions())
    # Scale to the part of the flight the drone saw (the ball flies on for metres afterwards).
    near = [np.linalg.norm(x, axis=1)[scale_rows(t, tracked, true_p)] for x in (true_p, est_p) if x is not None]
    near = [v[np.isfinite(v)] for v in near]
    top = max([v.max() for v in near if v.size] + [d or 0.0, 1.0])
    ax_d.set_ylim(0, top * 1.25)
    ax_d.set_ylabel("distance (m)")
    ax_d.set_title("(a) obstacle distance from the drone")
    legend_right(ax_d)

    est_v = run.vec("est_v_obs", "mps")
    source, how = None, None
    if estimated and est_v is not None and run.vec("est_v", "mps") is not None:
        rel = est_v - run.vec("est_v", "mps")
        if tracked is not None:
            rel[~tracked] = np.nan
        source = "estimated"
        how = "estimated speed: |est_v_obs - est_v|"
    elif est_p is not None:
        rel = relative_velocity(t, est_p, omega)
        source = "estimated"
        how = "estimated speed: |d/dt est_p_obs + ω × est_p_obs| (telemetry has no est_v_obs)"
    speeds = []
    if source:
        speed = np.linalg.norm(rel, axis=1)
        ax_v.plot(t, speed, color="#ff7f0e", label=source, **EST_STYLE)
        speeds.append(speed)
    if true_p is not None:
        rel_t = relative_velocity(t, true_p, omega)
        speed = np.linalg.norm(rel_t, axis=1)
        ax_v.plot(t, speed, color="#1f77b4", label="true", **TRUE_STYLE)
        speeds.insert(0, speed)
    # The estimate jumps when the filter picks the obstacle up: scale to the truth (or to the
    # estimate's 95th percentile) and let the first samples run off the top.
    finite = [v[np.isfinite(v)] for v in speeds]
    finite = [v for v in finite if v.size]
    if finite:
        ref = finite[0].max() if true_p is not None else np.percentile(finite[0], 95)
        ax_v.set_ylim(0, max(ref * 1.4, 1.0))
    write_sighting_notes((ax_d, ax_v), sighting_notes(run))
    ax_v.set_ylabel("relative speed (m/s)")
    ax_v.set_xlabel("time (s)")
    ax_v.set_title("(b) relative speed of the obstacle")
    ax_v.set_ylim(bottom=0)
    legend_right(ax_v)
    xlim_all(axes, t)
    caption(fig, ["events: " + why if why else None, "blue bar at the bottom: obstacle_tracked = 1" if estimated else None, how,
                  "true speed: |d/dt p_obs + ω × p_obs|", "clearance: mesh to the nearest ball, targets included"])
    finish(fig)
    return fig


def fig_inputs(run):
    """Body-rate and thrust commands against the iMPC bounds."""
    names = ["cmd_rate_x_radps", "cmd_rate_y_radps", "cmd_rate_z_radps", "cmd_thrust_mps2"]
    present = [n for n in names if run.has(n)]
    if not present:
        return Skip("telemetry has no cmd_* columns")
    t = run.t
    lo, hi, lim_label, lim_note = run.limits()
    fig, axes = new_figure(SIZES["inputs"], "Control inputs against their bounds (cf. paper Fig. 5)",
                           run, 4, 1, sharex=True)
    measured = {"cmd_rate_x_radps": "body_rate_x_radps", "cmd_rate_y_radps": "body_rate_y_radps",
                "cmd_rate_z_radps": "body_rate_z_radps"}
    labels = ["$\\omega_x$ (rad/s)", "$\\omega_y$ (rad/s)", "$\\omega_z$ (rad/s)", "$a_T$ (m/s$^2$)"]
    colours = [AXIS_COLOURS["x"], AXIS_COLOURS["y"], AXIS_COLOURS["z"], NORM_COLOUR]
    at_bound = []
    legend_done = False
    events, why = run.events()
    seen = set()
    for i, (name, ax) in enumerate(zip(names, axes[:, 0])):
        shade_events(ax, events, seen)
        ax.set_ylabel(labels[i])
        if name not in run.cols:
            ax.text(0.5, 0.5, "telemetry has no %s" % name, transform=ax.transAxes, ha="center", color="#777777")
            continue
        u = run.cols[name]
        m = measured.get(name)
        if m and m in run.cols:
            ax.plot(t, run.cols[m], color=MEASURED_COLOUR, linewidth=0.8, alpha=0.7, label="measured body rate")
        ax.step(t, u, where="post", color=colours[i], linewidth=1.3, label="command")
        ax.axhline(lo[i], label=lim_label, **LIMIT_STYLE)
        ax.axhline(hi[i], **LIMIT_STYLE)
        span = hi[i] - lo[i]
        ax.set_ylim(min(lo[i], np.nanmin(u)) - 0.12 * span, max(hi[i], np.nanmax(u)) + 0.12 * span)
        sat = np.mean((u <= lo[i] + 1e-6 * span) | (u >= hi[i] - 1e-6 * span)) * 100
        at_bound.append("%s %.0f%%" % (("ω_x", "ω_y", "ω_z", "a_T")[i], sat))
        if not legend_done:
            legend_right(ax)
            legend_done = True
    axes[0, 0].set_title("body-rate commands $\\omega$ and collective thrust acceleration $a_T$")
    axes[-1, 0].set_xlabel("time (s)")
    xlim_all(axes, t)
    caption(fig, [lim_note, "events: " + why if why else None, "time at a bound: " + ", ".join(at_bound) if at_bound else None])
    finish(fig)
    return fig


STATE_PARTS = [("p", "m", "p (m)", "position of target $i$"), ("v", "mps", "v (m/s)", "velocity"),
               ("g", "mps2", "g (m/s$^2$)", "gravity"), ("r", "", "r (unit)", "direction $i \\to j$")]


def fig_state(run):
    """Estimated vs true p, v, g, r (body frame), x/y/z columns."""
    parts = [(k, u, lab, what) for k, u, lab, what in STATE_PARTS
             if (run.vec("true_" + k, u) is not None or run.vec("est_" + k, u) is not None)
             and not (k == "r" and run.one_target())]
    if not parts:
        return Skip("telemetry has no true_/est_ p, v, g, r columns")
    t = run.t
    ready = run.estimator_ready()
    fig, axes = new_figure(SIZES["state"], "Estimated vs true state in the body frame (cf. paper Fig. 7)",
                           run, len(parts), 3, sharex=True)
    for row, (k, u, lab, what) in enumerate(parts):
        tr, es = run.vec("true_" + k, u), run.vec("est_" + k, u)
        if es is not None:
            es = es.copy()
            es[~ready] = np.nan
        for c, a in enumerate("xyz"):
            ax = axes[row, c]
            if tr is not None:
                ax.plot(t, tr[:, c], color=AXIS_COLOURS[a], linewidth=2.6, alpha=0.45, label="true")
            if es is not None:
                ax.plot(t, es[:, c], color="#000000", linestyle="--", linewidth=0.9, label="estimated")
            ax.set_title("%s: %s$_%s$" % (what, k, a), fontsize=9)
            if c == 0:
                ax.set_ylabel(lab)
    events, why = run.events()
    seen = set()
    for ax in np.ravel(axes):
        shade_events(ax, events, seen)
    handles = [Line2D([], [], color="#888888", linewidth=2.6, alpha=0.6),
               Line2D([], [], color="#000000", linestyle="--", linewidth=0.9)]
    labels = ["true (colour: x, y, z)", "estimated"]
    h, l = axes[0, 0].get_legend_handles_labels()
    handles += [x for x, y in zip(h, l) if y in seen]
    labels += [y for y in l if y in seen]
    fig.legend(handles, labels, loc="upper right", bbox_to_anchor=(0.995, 0.995), ncol=1 if len(labels) < 3 else 2)
    for c in range(3):
        axes[-1, c].set_xlabel("time (s)")
    xlim_all(axes, t)
    missing = [k for k, u, _, _ in STATE_PARTS if (k, u) not in [(p[0], p[1]) for p in parts]
               and not (k == "r" and run.one_target())]
    notes = ["estimate hidden before the filter initialises", "events: " + why if why else None]
    if missing:
        notes.append("not in telemetry: " + ", ".join(missing))
    if run.one_target():
        notes.append("one target (model (1)): r is not part of the state, not drawn")
    caption(fig, notes)
    finish(fig)
    return fig


def fig_state_error(run):
    """Distributions of the estimation error per component after the filter initialised."""
    ready = run.estimator_ready()
    parts = [(k, u, lab) for k, u, lab, _ in STATE_PARTS
             if run.vec("true_" + k, u) is not None and run.vec("est_" + k, u) is not None
             and not (k == "r" and run.one_target())]
    if not parts or ready.sum() < 10:
        return Skip("needs true_ and est_ state columns and an initialised filter")
    # Skip the first second after initialisation: the paper shows errors after convergence.
    t0 = run.t[ready][0] + 1.0
    rows = ready & (run.t >= t0)
    if rows.sum() < 10:
        rows = ready
    fig, axes = new_figure(SIZES["state_error"], "Estimation error distribution (cf. paper Fig. 7)", run, 1, len(parts))
    for i, (k, u, lab) in enumerate(parts):
        ax = axes[0, i]
        err = (run.vec("est_" + k, u) - run.vec("true_" + k, u))[rows]
        unit = lab[lab.find("(") + 1:lab.find(")")]
        lim = np.nanpercentile(np.abs(err), 99.5) or 1e-3
        bins = np.linspace(-lim, lim, 41)
        for c, a in enumerate("xyz"):
            ax.hist(np.clip(err[:, c], -lim, lim), bins=bins, histtype="step", linewidth=1.4,
                    color=AXIS_COLOURS[a], label="%s: σ %.2g" % (a, np.nanstd(err[:, c])))
        ax.set_title("$\\hat %s - %s$" % (k, k))
        ax.set_xlabel("error (%s)" % unit)
        if i == 0:
            ax.set_ylabel("samples")
        ax.legend(loc="upper right", fontsize=7)
    caption(fig, ["from t = %.2f s (1 s after the filter initialised), %d samples" % (t0, int(rows.sum()))])
    finish(fig)
    return fig


# Who flies each solve. The avoid task hands over between two iMPCs (the avoidance one until a
# tracked ball has passed, then the hover recovery); summary.json times them apart
# (impc_solve_us.by_controller) and telemetry says which flew (avoidance_engaged). The hover tasks
# have one controller. "mixed": an avoid run whose files do not say which flew.
CONTROLLERS = {
    "avoidance": {"label": "avoidance iMPC", "paper": "avoid", "colour": "#c44e52"},
    "recovery": {"label": "hover recovery iMPC", "paper": "hover", "colour": "#4c72b0"},
    "hover": {"label": "hover iMPC", "paper": "hover", "colour": "#4c72b0"},
    "mixed": {"label": "all solves (avoidance and recovery mixed)", "paper": None, "colour": "#7f7f7f"},
}
PAPER_SOLVE_LABEL = {"avoid": "paper, avoidance iMPC: 18 ms average (N = 4, N_iter = 3)",
                     "hover": "paper, hover iMPC: 6.4 ms average (N = 12, N_iter = 1)"}
SOLVE_STATS = ("median", "p99", "max")


def _solve_stats(raw):
    """The positive numbers of one impc_solve_us object (a log axis cannot show zero)."""
    if not isinstance(raw, dict):
        return {}
    return {k: float(raw[k]) for k in SOLVE_STATS if _numbers([raw.get(k)], 1) and raw[k] > 0}


def solve_stats_by_controller(run):
    """{controller: {median, p99, max}} from summary.json impc_solve_us, split where it is split."""
    raw = run.summary.get("impc_solve_us")
    by = raw.get("by_controller") if isinstance(raw, dict) else None
    if isinstance(by, dict):
        split = {k: _solve_stats(by.get(k)) for k in ("avoidance", "recovery")}
        split = {k: v for k, v in split.items() if v}
        if split:
            return split
    stats = _solve_stats(raw)
    if not stats:
        return {}
    return {"hover" if run.task_kind() == "hover" else "mixed": stats}


def controller_rows(run):
    """{controller: bool rows} over the rows where a solve ran, by the controller that flew it."""
    iters = run.col("impc_iterations")
    solving = iters > 0 if iters is not None else np.ones_like(run.t, dtype=bool)
    if run.task_kind() == "hover":
        return {"hover": solving}
    engaged = run.col("avoidance_engaged")
    if engaged is None:
        return {"mixed": solving}
    return {"avoidance": solving & (engaged > 0.5), "recovery": solving & (engaged <= 0.5)}


def paper_solve_lines(ax, controllers):
    """The paper's average for each controller drawn, in that controller's colour."""
    kinds = {CONTROLLERS[c]["paper"] for c in controllers}
    if None in kinds:
        kinds = {"avoid", "hover"}
    for kind in sorted(kinds - {None}):
        colour = next((CONTROLLERS[c]["colour"] for c in controllers if CONTROLLERS[c]["paper"] == kind), "#444444")
        ax.axhline(PAPER_SOLVE_MS[kind] * 1000, color=colour, linestyle="--", linewidth=1.3, label=PAPER_SOLVE_LABEL[kind])
    ax.axhline(MPC_PERIOD_US, label="control period %.0f ms" % (MPC_PERIOD_US / 1000), **LIMIT_STYLE)


def fig_solve_time(run):
    """iMPC solve time per controller on a log axis, against the paper's averages; solver effort."""
    stats = solve_stats_by_controller(run)
    col = run.col("impc_solve_us")
    iters = [n for n in ("impc_iterations", "impc_qp_iterations") if run.has(n)]
    if col is not None:
        panels, ratios = [_solve_trace, _solve_histogram], [2.2, 1]
        note = "telemetry repeats the last solve between control steps (100 Hz rows, 50 Hz iMPC)"
    else:
        panels = ([_solve_bars] if stats else []) + ([_solver_effort] if iters else [])
        ratios = [1, 1.6][-len(panels):] if panels else []
        note = "telemetry has no per-step solve time: the bars are summary.json's impc_solve_us"
    if not panels:
        return Skip("no impc_solve_us (telemetry or summary.json) and no impc_*iterations columns")
    rows = controller_rows(run)
    fig, axes = new_figure(SIZES["solve_time"], "iMPC solve time by controller (log scale)", run, 1, len(panels),
                           gridspec_kw={"width_ratios": ratios})
    for i, (panel, ax) in enumerate(zip(panels, axes[0])):
        panel(run, ax, "(%s)" % "abc"[i], stats=stats, col=col, iters=iters, rows=rows)
    who = {"avoidance": "telemetry avoidance_engaged (1: avoidance iMPC, 0: hover recovery)",
           "hover": "a hover task: one controller", "mixed": "which controller flew is not in these files"}
    caption(fig, [note, "who flew: " + who[next(iter(rows))],
                  "the paper's averages are on its drone's i7-8550U; rvs's avoidance iMPC has a longer horizon"])
    finish(fig)
    return fig


def _solve_trace(run, ax, tag, stats, col, rows, **_):
    for c, mask in rows.items():
        ax.plot(run.t, np.where(mask & (col > 0), col, np.nan), color=CONTROLLERS[c]["colour"], linewidth=0.9,
                label=CONTROLLERS[c]["label"])
    paper_solve_lines(ax, rows)
    ax.set_yscale("log")
    good = col[np.isfinite(col) & (col > 0)]
    if good.size:  # headroom above the reference lines for the legend
        ax.set_ylim(good.min() / 2, max(good.max(), MPC_PERIOD_US) * 60)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("solve time (µs, log)")
    ax.set_title("%s per control step" % tag)
    ax.set_xlim(run.t[0], max(run.t[-1], run.t[0] + 1.0))
    ax.legend(loc="upper right", fontsize=7)


def _solve_histogram(run, ax, tag, stats, col, rows, **_):
    good = np.isfinite(col) & (col > 0)
    if good.any():
        bins = np.logspace(np.log10(col[good].min()), np.log10(max(col[good].max(), col[good].min() * 1.01)), 40)
        for c, mask in rows.items():
            if (mask & good).any():
                ax.hist(col[mask & good], bins=bins, color=CONTROLLERS[c]["colour"], alpha=0.6,
                        label=CONTROLLERS[c]["label"])
    ax.set_xscale("log")
    ax.set_xlabel("solve time (µs, log)")
    ax.set_ylabel("steps")
    ax.set_title("%s distribution" % tag)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)


def _solve_bars(run, ax, tag, stats, **_):
    """Median, p99 and max side by side per controller: the microsecond medians of the hover solves
    and the milliseconds of a dodge only both show on a log axis."""
    width = 0.8 / len(stats)
    for k, (c, s) in enumerate(stats.items()):
        xs = [i + (k - (len(stats) - 1) / 2) * width for i, name in enumerate(SOLVE_STATS) if name in s]
        vals = [s[name] for name in SOLVE_STATS if name in s]
        bars = ax.bar(xs, vals, width * 0.92, color=CONTROLLERS[c]["colour"], alpha=0.85, label=CONTROLLERS[c]["label"])
        for b, v in zip(bars, vals):
            ax.text(b.get_x() + b.get_width() / 2, v * 1.12, _us_text(v), ha="center", va="bottom", fontsize=6.5,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.75, "pad": 0.6})  # over the lines
    paper_solve_lines(ax, stats)
    ax.set_yscale("log")
    values = [v for s in stats.values() for v in s.values()]
    # Headroom above the bars and the reference lines for the legend.
    ax.set_ylim(min(values) / 3, max(values + [MPC_PERIOD_US]) * 120)
    ax.set_xticks(range(len(SOLVE_STATS)))
    ax.set_xticklabels(SOLVE_STATS)
    ax.set_ylabel("solve time (µs, log)")
    ax.set_title("%s summary.json impc_solve_us" % tag)
    ax.grid(axis="x", visible=False)
    ax.legend(loc="upper left", fontsize=6.5)


def _us_text(us):
    return "%.0f µs" % us if us < 1000 else "%.1f ms" % (us / 1000)


def _solver_effort(run, ax, tag, iters, rows, **_):
    """Iterations per step, coloured by the controller that flew the step."""
    names = {"impc_iterations": "iMPC iterations", "impc_qp_iterations": "QP iterations"}
    styles = {"impc_iterations": {"linewidth": 1.8, "alpha": 0.5}, "impc_qp_iterations": {"linewidth": 1.0}}
    for n in iters:
        for c, mask in rows.items():
            if mask.any():
                ax.step(run.t, np.where(mask, run.cols[n], np.nan), where="post", color=CONTROLLERS[c]["colour"],
                        label="%s, %s" % (names[n], CONTROLLERS[c]["label"]), **styles[n])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("iterations per solve")
    ax.set_title("%s solver effort per step, by controller" % tag)
    ax.set_ylim(bottom=0)
    ax.set_xlim(run.t[0], max(run.t[-1], run.t[0] + 1.0))
    ax.legend(loc="upper right", fontsize=7)


def fig_trajectory(run):
    """Drone trajectory in the world (NED): top-down and side view, targets and the thrown ball."""
    x = run.vec("world", "m")
    if x is None:
        return Skip("telemetry has no world_{x,y,z}_m columns")
    t = run.t
    fig, axes = new_figure(SIZES["trajectory"], "Drone trajectory in the world frame (NED)", run, 1, 4,
                           gridspec_kw={"width_ratios": [1, 1, 0.035, 0.42]})
    ax_top, ax_side, cax, ax_legend = axes[0]
    R = world_R_body(run)
    targets = summary_targets(run.summary)
    target_label = "targets (summary.json)"
    if not targets and R is not None and run.vec("true_p", "m") is not None:
        tp = x + np.einsum("nij,nj->ni", R, run.vec("true_p", "m"))
        targets = [np.nanmedian(tp, axis=0)]
        target_label = "target $i$ (from true_p)"
    ball = None
    if R is not None and run.true_obstacle() is not None:
        ball = x + np.einsum("nij,nj->ni", R, run.true_obstacle())
        if not np.any(np.isfinite(ball[:, 0])):
            ball = None
    # Frame the drone and the targets; the ball is drawn where it passes through that frame (it
    # flies on for metres after the dodge).
    pts = [x]
    if targets:
        pts.append(np.array(targets))
    pts = np.vstack(pts)
    views = [(ax_top, 1, 0, "east y (m)", "north x (m)", "(a) top-down"),
             (ax_side, 0, 2, "north x (m)", "altitude −z (m)", "(b) side view: north vs altitude")]
    for ax, h, v, xl, yl, ttl in views:
        def vert(a, col=v):
            return -a[..., col] if col == 2 else a[..., col]
        ax.plot(x[:, h], vert(x), color="#bbbbbb", linewidth=0.8, zorder=1)
        sc = ax.scatter(x[:, h], vert(x), c=t, cmap="viridis", s=6, zorder=2, label="drone (colour: time)")
        ax.plot(x[0, h], vert(x[0]), "o", color="#2ca02c", markersize=8, markeredgecolor="white",
                label="start", zorder=3)
        ax.plot(x[-1, h], vert(x[-1]), "s", color="#d62728", markersize=7, markeredgecolor="white",
                label="end", zorder=3)
        if ball is not None:
            ax.plot(ball[:, h], vert(ball), color=EVENT_COLOURS["throw"], linewidth=1.2, linestyle="--",
                    label="thrown ball (true)", zorder=2)
        if targets:
            tg = np.array(targets)
            ax.plot(tg[:, h], vert(tg), "o", color="#e6c200", markeredgecolor="#7a6500", markersize=10,
                    label=target_label, zorder=4)
        mark_collisions_in_space(ax, run, h, vert)
        lo_h, hi_h = np.nanmin(pts[:, h]), np.nanmax(pts[:, h])
        lo_v, hi_v = np.nanmin(vert(pts)), np.nanmax(vert(pts))
        half = max(hi_h - lo_h, hi_v - lo_v, 1.0) / 2 + 0.6
        ch, cv = (lo_h + hi_h) / 2, (lo_v + hi_v) / 2
        ax.set_xlim(ch - half, ch + half)
        ax.set_ylim(cv - half, cv + half)
        if v == 2 and cv - half < 0:
            ax.axhspan(-1e4, 0, color="#8c6d46", alpha=0.15, lw=0, label="ground")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(ttl)
    handles, labels = ax_top.get_legend_handles_labels()
    h2, l2 = ax_side.get_legend_handles_labels()
    extra = [(h, l) for h, l in zip(h2, l2) if l not in labels]
    ax_legend.axis("off")
    ax_legend.legend(handles + [h for h, _ in extra], labels + [l for _, l in extra], loc="upper left",
                     borderaxespad=0.0)
    cax.grid(False)
    cb = fig.colorbar(sc, cax=cax)
    cb.set_label("time (s)")
    caption(fig, ["world frame NED: x north, y east, z down; altitude = −z",
                  "view framed on the drone and the targets"])
    finish(fig)
    return fig


def summary_targets(summary):
    out = []
    for tg in summary.get("targets", []) if isinstance(summary.get("targets"), list) else []:
        p = tg.get("world_p_m") if isinstance(tg, dict) else tg
        if _numbers(p, 3):
            out.append([float(v) for v in p])
    return out


# The figures of one run, in output order: name -> function(run) -> Figure | Skip.
FIGURES = {
    "errors": fig_errors,
    "obstacle": fig_obstacle,
    "inputs": fig_inputs,
    "state": fig_state,
    "state_error": fig_state_error,
    "solve_time": fig_solve_time,
    "trajectory": fig_trajectory,
}


# ---------------------------------------------------------------------------------------------


def render(run, names, out_dir):
    """Make the named figures; returns the PNG paths written. Raises OSError when one cannot be."""
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for name in names:
        try:
            result = FIGURES[name](run)
        except Exception as e:  # a bug in one figure must not cost the others
            if os.environ.get("RVS_PLOT_DEBUG") == "1":
                raise
            plt.close("all")
            run.notes.append("%s: failed (%s: %s); set RVS_PLOT_DEBUG=1 for the traceback"
                             % (name, type(e).__name__, e))
            run.failed.append(name)
            continue
        if isinstance(result, Skip):
            run.notes.append("%s: skipped (%s)" % (name, result.reason))
            continue
        path = os.path.join(out_dir, "%s.png" % name)
        try:
            result.savefig(path, dpi=DPI)
        finally:
            plt.close(result)
        written.append(path)
    return written


def parse_args(argv):
    p = argparse.ArgumentParser(prog="rvs_plot.py", description=__doc__.split("\n\n")[0],
                                epilog="Figures: " + ", ".join(FIGURES))
    p.add_argument("run_dir", metavar="RUN_DIR", nargs="?", help="a folder written by `rvs run --out`")
    p.add_argument("--out", metavar="DIR", help="where the PNGs go (default RUN_DIR/plots)")
    p.add_argument("--only", metavar="NAMES", help="comma-separated figure names (default: all)")
    p.add_argument("--list", action="store_true", help="list the figure names and exit")
    args = p.parse_args(argv)
    if args.list:
        return args
    if not args.run_dir:
        p.error("RUN_DIR is required")
    if args.only:
        names = [n.strip() for n in args.only.split(",") if n.strip()]
        unknown = [n for n in names if n not in FIGURES]
        if unknown:
            p.error("unknown figure %s; choose from %s" % (", ".join(unknown), ", ".join(FIGURES)))
        args.names = names
    else:
        args.names = list(FIGURES)
    return args


# ---- sweeps (rvs sweep --out DIR: runs-*.jsonl) ---------------------------------------------------

def read_sweep(folder):
    """The JSON lines of every shard in folder, or None when it is not a sweep folder."""
    files = sorted(f for f in os.listdir(folder) if f.startswith("runs") and f.endswith(".jsonl"))
    if not files:
        return None
    records = []
    for name in files:
        path = os.path.join(folder, name)
        with open(path, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                line = line.strip()
                if not line:
                    continue
                try:
                    records.append(json.loads(line))
                except ValueError:
                    sys.stderr.write("rvs_plot: %s:%d: skipped a line that is not JSON\n" % (path, number))
    return records


def wilson(k, n, z=1.959963985):
    if n == 0:
        return 0.0, 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, max(0.0, centre - half), min(1.0, centre + half)


def _bins(records, name, edges):
    """(bin centre, the records whose parameter `name` falls in the bin) for the non-empty bins."""
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        inside = [r for r in records if a <= r["parameters"][name] < b]
        if inside:
            out.append((0.5 * (a + b), inside))
    return out


def expectation_label(text):
    """An expectation's short name: its text up to the first detail in brackets ("recovered (position
    error < 0.3 m) within 4.8 s ..." -> "recovered")."""
    return text.split(" (")[0].strip()


def expectation_labels(records):
    """The kinds of expectation a sweep's runs report, in the order the script states them, less the
    throw-threat check (dodge_records has already kept only the throws that would have hit)."""
    labels = []
    for r in records:
        for e in r.get("expectations") or []:
            label = expectation_label(e.get("text", ""))
            if label and not label.startswith("the throw") and label not in labels:
                labels.append(label)
    return labels


def _expectation_rate(inside, label):
    """Percentage of the runs in `inside` that met every expectation called `label`."""
    met = [all(e.get("passed") for e in r.get("expectations") or [] if expectation_label(e.get("text", "")) == label)
           for r in inside]
    return 100.0 * sum(met) / len(met)


EXPECTATION_COLOURS = ["#2e8b57", "#d35400", "#8e44ad", "#7f8c8d", "#c0392b"]


def _success_by(ax, records, name, edges, xlabel, labels=()):
    """Success rate per bin of one drawn parameter, with 95 % Wilson intervals and run counts; with
    `labels`, the rate of each kind of expectation as well (e.g. how many recovered)."""
    bins = _bins(records, name, edges)
    xs, rates, lo, hi, counts = [], [], [], [], []
    for x, inside in bins:
        p, l, h = wilson(sum(1 for r in inside if r.get("passed")), len(inside))
        # At 0 % or 100 % the bound and the rate agree up to roundoff, which must not read as a
        # negative error bar.
        xs.append(x), rates.append(100 * p), lo.append(max(0.0, 100 * (p - l))), hi.append(max(0.0, 100 * (h - p)))
        counts.append(len(inside))
    ax.errorbar(xs, rates, yerr=[lo, hi], fmt="o-", color="#1f4e9c", ecolor="#8aa4d6", capsize=3,
                label="success: every expectation (95 % Wilson interval)")
    for label, colour in zip(labels, EXPECTATION_COLOURS):
        ax.plot(xs, [_expectation_rate(inside, label) for _, inside in bins], "--", marker=".", lw=1.1,
                color=colour, label=label)
    for x, r, c in zip(xs, rates, counts):
        ax.annotate("%d" % c, (x, r), textcoords="offset points", xytext=(0, 7), ha="center", fontsize=7,
                    color="#555555")
    ax.axhline(90, color="#c0392b", lw=1, ls=":", label="90 %")
    ax.set_ylim(-5, 108)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("runs (%)")
    ax.grid(alpha=0.3)


def dodge_records(records):
    """The completed runs with drawn parameters whose throws were real threats, and how many runs
    were left out because their throws would have missed a drone staying put."""
    done = [r for r in records if not r.get("error") and isinstance(r.get("parameters"), dict)]
    threats = [r for r in done if r.get("threat") is not False]
    return threats, len(done) - len(threats)


def plotted_parameters(records):
    """The drawn parameters a sweep plots: every named draw except those whose name starts with "_"
    (a draw that picks something, e.g. which cause a run varies, rather than a measured parameter)."""
    return sorted({k for r in records for k in r["parameters"] if not k.startswith("_")})


SWEEP_COLUMNS = 4


def plot_sweep(folder, records, out_dir):
    """success.png: success rate against each drawn parameter (e.g. speed and direction), over the
    runs whose throws were real threats (a throw that would have missed a drone staying put says
    nothing about the dodge), and the rate of each kind of expectation when there are several. A
    parameter drawn in only some runs (a sweep that varies one cause per run) is binned over those."""
    records, missed = dodge_records(records)
    names = plotted_parameters(records)
    if not records or not names:
        sys.stderr.write("rvs_plot: %s: no completed runs with drawn parameters to plot\n" % folder)
        return []
    labels = expectation_labels(records)
    labels = labels if len(labels) > 1 else []
    columns = min(len(names), SWEEP_COLUMNS)
    rows = (len(names) + columns - 1) // columns
    width, height = SIZES["success"]
    fig, axes = plt.subplots(rows, columns, figsize=(width, height * rows), squeeze=False)
    for ax, name in zip(axes.flat, names):
        varied = [r for r in records if name in r["parameters"]]
        values = [r["parameters"][name] for r in varied]
        lo, hi = min(values), max(values)
        edges = [lo + (hi - lo) * i / 8 for i in range(9)]
        edges[-1] += 1e-9
        _success_by(ax, varied, name, edges, name + (" (%d runs)" % len(varied) if len(varied) < len(records) else ""), labels)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    total = len(records)
    p, l, h = wilson(sum(1 for r in records if r.get("passed")), total)
    left_out = " (%d throws that would have missed left out)" % missed if missed else ""
    title = os.path.basename(os.path.normpath(folder))
    fig.suptitle("Sweep %s: %d runs, %.1f %% success (95 %% CI %.1f–%.1f %%)%s" % (title, total, 100 * p, 100 * l, 100 * h, left_out),
                 fontweight="bold")
    axes[0][0].legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "success.png")
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return [path]


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if not args.list and args.run_dir and os.path.isdir(args.run_dir) and \
            not os.path.exists(os.path.join(args.run_dir, "telemetry.csv")):
        sweep = read_sweep(args.run_dir)
        if sweep is not None:
            for path in plot_sweep(args.run_dir, sweep, args.out or os.path.join(args.run_dir, "plots")):
                print(path)
            return 0
    if args.list:
        for name, fn in FIGURES.items():
            print("%-12s %s" % (name, (fn.__doc__ or "").strip().split("\n")[0]))
        return 0
    if not os.path.isdir(args.run_dir):
        sys.stderr.write("rvs_plot: %s: not a folder\n" % args.run_dir)
        return EXIT_BAD_INPUT
    try:
        run = load_run(args.run_dir)
    except InputError as e:
        sys.stderr.write("rvs_plot: %s\n" % e)
        return EXIT_BAD_INPUT
    out_dir = args.out or os.path.join(args.run_dir, "plots")
    try:
        written = render(run, args.names, out_dir)
    except OSError as e:
        sys.stderr.write("rvs_plot: cannot write into %s: %s\n" % (out_dir, e.strerror or e))
        return EXIT_CANNOT_WRITE
    for note in dict.fromkeys(run.notes):
        sys.stderr.write("rvs_plot: %s\n" % note)
    for path in written:
        print(path)
    return 1 if run.failed else 0


if __name__ == "__main__":
    sys.exit(main())
