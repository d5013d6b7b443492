#!/usr/bin/env python3
"""Plot the CSV files written by the daectl example programs, and daectl's sweep databases and
tuning histories.

Every file is read by its columns; none is refused for its header.

  delta    t, theta1..3, dtheta1..3, x, y, z, dx, dy, dz, theta_d1..3, x_d, y_d, z_d, u1..3,
           lambda1..3, constraint_residual [, u_limit]      (delta_compare, delta_backstepping, ...)
  arm      t, q1..qN, dq1..dqN, x, y, x_d, y_d, lambda, lambda_d, u1..uN, phi [, contact_force_n]
  pkm      t, y, z, beta, dy, dz, dbeta, y_d, z_d, beta_d, F1..F4, tau1..3, s1..s3
  metrics  controller|variant (a run's name), <metric>, ...  one row per run (<program>_metrics.csv)
  any other CSV: a time column (t, t_s, time) if there is one, the other columns grouped by the
           unit of their name's suffix (_m, _rad, _s, _N, _Nm, _Nm2, _per_s, ...).
Columns a schema does not know are plotted as well, in <stem>_other_columns.png.

Studies (scripts/plot_studies.py; a folder stands for the sweep.sqlite or tune.sqlite in it):
  sweep    DIR/sweep.sqlite of daectl sweep, or its DIR/variants.csv: the empirical CDF of every
           metric over the ok variants (<name>_cdf.png, _cdf_solver.png), every metric against
           each varied key (<name>_scatter_<key>.png), the worst variants of DIR/worst/ drawn
           with the figures below (<name>_worst_*.png); <name> is the folder's name. Two or more
           sweeps also go on shared axes: <a>_vs_<b>_cdf.png, ... (docs/sweeps.md, "Plots")
  tuning   DIR/tune.sqlite of daectl tune, or its DIR/history.csv: <name>_convergence.png (the
           objective of each evaluation, feasible / infeasible / failed, and the best feasible
           one so far, the stages shaded) and <name>_gains.png (docs/tuning.md, "Plots")

The runs of one program are drawn on shared axes, named in the legend: the files
<program>_<run>.csv of the runs that <program>_metrics.csv lists (delta_compare: backstepping and
DSC-SMC; pkm_compare: its three controllers; arm_force_position: its variants). For each
program (or lone file) --out receives
  <program>_summary.png   one multi-panel figure: path, errors, effort after the transient,
                          constraint, and the main metrics
and detailed figures (<program>_path.png or _plane.png, _tracking.png, _errors.png, _torques.png
or _forces.png, _constraints.png, _metrics.png for the performance metrics, _solver.png for the
IDA counters and the wall time per sample; docs/examples.md, "Plots", lists them).
Units: docs/examples.md ("Delta CSV columns", "Metrics").

Exit status: 0 on success, 1 if any file could not be read or plotted (e.g. an SQLite file that
is not a sweep or tuning database, or one without its tables: the message names the file; or,
with --strict, a figure lacks a title, an axis label with its unit or a legend), 2 on bad
arguments.
"""

import argparse
import csv
import math
import os
import re
import subprocess
import sys

_SYSTEM_PYTHONS = ("/usr/bin/python3", "/usr/local/bin/python3")
_REEXEC_ENV = "DAECTL_PLOT_REEXEC"
_MODULES = ("matplotlib", "numpy")


def _missing_modules():
    missing = []
    for name in _MODULES:
        try:
            __import__(name)
        except ImportError:
            missing.append(name)
    return missing


def _ensure_plot_modules():
    """Re-exec under a system python3 when this interpreter lacks matplotlib or numpy.

    The python3 first on PATH may be a pyenv or venv interpreter that does not see Debian's
    python3-matplotlib / python3-numpy.
    """
    missing = _missing_modules()
    if not missing:
        return
    here = os.path.realpath(sys.executable or "")
    tried = []
    if os.environ.get(_REEXEC_ENV) != "1":
        for candidate in _SYSTEM_PYTHONS:
            if not os.access(candidate, os.X_OK) or os.path.realpath(candidate) == here:
                continue
            tried.append(candidate)
            probe = subprocess.run([candidate, "-c", "import " + ", ".join(_MODULES)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
            if probe.returncode == 0:
                os.environ[_REEXEC_ENV] = "1"
                sys.stdout.flush()
                sys.stderr.flush()
                os.execv(candidate, [candidate, os.path.abspath(__file__)] + sys.argv[1:])
    others = f"; {', '.join(tried)} lack them too" if tried else ""
    print(f"plot.py: missing Python module(s): {', '.join(missing)} "
          f"(interpreter {sys.executable or 'unknown'}{others})", file=sys.stderr)
    print("plot.py: install them with: apt-get install python3-matplotlib python3-numpy "
          "(Debian; or scripts/install-deps.sh --plot), or pip install matplotlib numpy "
          "for this interpreter", file=sys.stderr)
    sys.exit(1)


class PlotError(Exception):
    """A problem with one input file; reported with the file name, then the next file."""


# ------------------------------------------------------------------------------------------------
# Reading
# ------------------------------------------------------------------------------------------------

class Table:
    """A CSV file: its header, numeric columns (numpy arrays) and text columns (lists)."""

    def __init__(self, path, header, numeric, text):
        self.path = path
        self.header = header
        self.numeric = numeric
        self.text = text
        self.stem = os.path.splitext(os.path.basename(path))[0]

    def __contains__(self, column):
        return column in self.numeric

    def __getitem__(self, column):
        return self.numeric[column]


def read_csv(path):
    """Reads a CSV with a header row; a column with a cell that is not a number is text."""
    import numpy as np

    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = list(enumerate(f, start=1))
    except OSError as e:
        raise PlotError(f"cannot read file: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise PlotError("not a text (UTF-8) file") from None

    # Skip blank lines and '#' comment lines (metadata) before and between rows.
    content = [(n, line) for n, line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not content:
        raise PlotError("file is empty (no header line)")
    header_no, header_line = content[0]
    header = [h.strip() for h in next(csv.reader([header_line]))]
    if not header or any(not h for h in header):
        raise PlotError(f"line {header_no}: malformed header {header_line.strip()!r}")
    if len(set(header)) != len(header):
        dupes = sorted({h for h in header if header.count(h) > 1})
        raise PlotError(f"line {header_no}: duplicate column(s) {', '.join(dupes)}")

    rows = []
    for n, line in content[1:]:
        fields = [v.strip() for v in next(csv.reader([line]))]
        if len(fields) != len(header):
            what = "truncated" if len(fields) < len(header) else "malformed"
            raise PlotError(f"line {n}: {what} row, {len(fields)} fields but the header has "
                            f"{len(header)}")
        rows.append(fields)
    if not rows:
        raise PlotError("file has a header but no data rows")

    numeric, text = {}, {}
    for j, name in enumerate(header):
        cells = [r[j] for r in rows]
        values = [_to_float(c) for c in cells]
        if all(v is not None for v in values):
            numeric[name] = np.array(values, dtype=float)
        else:
            text[name] = cells
    return Table(path, header, numeric, text)


def _to_float(text):
    try:
        return float(text)
    except ValueError:
        return None


# ------------------------------------------------------------------------------------------------
# Schemas, units and names
# ------------------------------------------------------------------------------------------------

DELTA_COLUMNS = ("t theta1 theta2 theta3 dtheta1 dtheta2 dtheta3 x y z dx dy dz "
                 "theta_d1 theta_d2 theta_d3 x_d y_d z_d u1 u2 u3 "
                 "lambda1 lambda2 lambda3 constraint_residual").split()
PKM_COLUMNS = ("t y z beta dy dz dbeta y_d z_d beta_d F1 F2 F3 F4 tau1 tau2 tau3 "
               "s1 s2 s3").split()
ARM_FIXED_COLUMNS = "t x y x_d y_d lambda lambda_d phi".split()
TIME_COLUMNS = ("t", "t_s", "time", "time_s")
RUN_NAME_COLUMNS = ("controller", "variant", "run", "name")
LEGACY_INDEX_COLUMNS = ("controller_index", "variant_index")

SCHEMA_UNITS = {
    "delta": {"t": "s", "theta": "rad", "dtheta": "rad/s", "x": "m", "y": "m", "z": "m",
              "dx": "m/s", "dy": "m/s", "dz": "m/s", "u": "N·m", "lambda": "N",
              "constraint_residual": "m", "u_limit": "N·m"},
    "arm": {"t": "s", "q": "rad", "dq": "rad/s", "x": "m", "y": "m", "lambda": "N·m²",
            "u": "N·m", "phi": "m", "contact_force_n": "N"},
    "pkm": {"t": "s", "y": "m", "z": "m", "beta": "rad", "dy": "m/s", "dz": "m/s",
            "dbeta": "rad/s", "F": "N", "tau1": "N", "tau2": "N", "tau3": "N·m",
            "s1": "m/s", "s2": "m/s", "s3": "rad/s"},
}

# Unit suffixes of column names (docs/examples.md, "Metrics"), longest first.
_SUFFIX_UNITS = [
    ("_us_per_sample", "µs per sample"), ("_Nm2", "N·m²"), ("_Nm", "N·m"), ("_rad", "rad"),
    ("_deg", "deg"), ("_mm", "mm"), ("_m", "m"), ("_N", "N"), ("_kg", "kg"), ("_us", "µs"),
    ("_ms", "ms"), ("_s", "s"), ("_Hz", "Hz"), ("_J", "J"), ("_W", "W"),
]

COUNTER_PREFIXES = ("ida_",)
COUNTER_NAMES = ("samples",)
TIMING_NAMES = ("wall_us_per_sample",)

RUN_LABELS = {
    "backstepping": "backstepping",
    "dsc_smc": "DSC-SMC",
    "dntsmc_rbf": "DNTSMC + RBF",
    "dntsmc_none": "DNTSMC, no compensator",
    "smc_rbf": "SMC + RBF",
    "dntsmc_adaptive": "DNTSMC + adaptive RBF",
    "continuous": "continuous (Set C)",
    "continuous_robust": "continuous, no model (Θ̂ = 0)",
    "continuous_pert": "continuous + perturbation",
    "sampled": "sampled (Set S)",
    "sampled_pert": "sampled + perturbation",
}

PROGRAM_TITLES = {
    "delta_compare": "Delta robot: backstepping vs DSC-SMC",
    "delta_backstepping": "Delta robot under backstepping",
    "delta_dsc_smc": "Delta robot under DSC-SMC",
    "pkm_compare": "redundant slider PKM: three controllers",
    "arm_force_position": "two-link arm on the wall: position/force control",
    "user_model": "cart pendulum (first-model tutorial)",
}

# Error and residual panels on log axes show the maximum of |x| per window of this length: a
# signed error's zero crossings would otherwise fill them with spikes toward zero.
ENVELOPE_S = 0.02

# The transient the detailed plots zoom past (the programs' default --transient; the arm's
# errors are taken after 2 s, its torques settle after about 1 s).
DEFAULT_TRANSIENT = {"delta": 1.0, "pkm": 1.0, "arm": 1.0}


QUANTITIES = {"m": "position", "rad": "angle", "s": "time", "N": "force", "N·m": "torque", "N·m²": "λ",
              "m/s": "velocity", "rad/s": "angular velocity", "count": "count", "µs per sample": "wall time"}


def unit_from_suffix(name):
    """Unit of a column from its name's suffix, or None."""
    if name in TIMING_NAMES:
        return "µs per sample"
    if name.startswith(COUNTER_PREFIXES) or name in COUNTER_NAMES:
        return "count"
    per = ""
    base = name
    m = re.search(r"_per_(s|sample)$", base)
    if m:
        per = "/" + m.group(1)
        base = base[: m.start()]
    for suffix, unit in _SUFFIX_UNITS:
        if base.endswith(suffix):
            return unit + per
    return ("1" + per) if per else None


def schema_unit(schema, column):
    units = SCHEMA_UNITS.get(schema, {})
    if column in units:
        return units[column]
    stripped = re.sub(r"(_d)?\d*$", "", column)  # theta_d2 -> theta, u1 -> u, F3 -> F
    if stripped in units:
        return units[stripped]
    return unit_from_suffix(column)


def label(text, unit):
    return f"{text} [{unit}]" if unit else f"{text} [unit not in the column name]"


def run_label(name):
    return RUN_LABELS.get(name, name)


def arm_dof(columns):
    """Number of joints N of an arm CSV (q1..qN, dq1..dqN, u1..uN all present), else 0."""
    n = 0
    while f"q{n + 1}" in columns:
        n += 1
    if n == 0:
        return 0
    needed = [f"dq{i}" for i in range(1, n + 1)] + [f"u{i}" for i in range(1, n + 1)]
    return n if all(c in columns for c in needed) else 0


def time_column(table):
    for c in TIME_COLUMNS:
        if c in table:
            return c
    return None


def detect_schema(table):
    columns = set(table.numeric)
    first = table.header[0]
    if time_column(table) is None and (first in table.text or first in LEGACY_INDEX_COLUMNS):
        return "metrics"
    if all(c in columns for c in DELTA_COLUMNS):
        return "delta"
    if all(c in columns for c in PKM_COLUMNS):
        return "pkm"
    if all(c in columns for c in ARM_FIXED_COLUMNS) and arm_dof(columns) > 0:
        return "arm"
    return "generic"


def used_columns(schema, table):
    if schema == "delta":
        return set(DELTA_COLUMNS) | {"u_limit"}
    if schema == "pkm":
        return set(PKM_COLUMNS)
    if schema == "arm":
        n = arm_dof(set(table.numeric))
        return (set(ARM_FIXED_COLUMNS) | {"contact_force_n"}
                | {f"{p}{i}" for p in ("q", "dq", "u") for i in range(1, n + 1)})
    return set(table.header)


# ------------------------------------------------------------------------------------------------
# Figure helpers
# ------------------------------------------------------------------------------------------------

def _colors():
    import matplotlib.pyplot as plt
    return plt.rcParams["axes.prop_cycle"].by_key()["color"]


class Figure:
    """A grid of panels with a title.

    save() adds grids and the legends, and audits the figure: a title, x and y labels with a
    unit in brackets on every panel, and every labelled line in a legend. The lines of the runs
    (and the reference, limits, ...) share one legend at the top of the figure (legend="figure");
    a panel marked local (mark_local) or a figure with legend="panel" keeps its own.
    """

    def __init__(self, nrows, ncols, title, width=4.8, height=2.9, sharex=False, legend="figure", runs=()):
        import matplotlib.pyplot as plt
        import textwrap

        self.size = (width * ncols + 0.6, height * nrows + 0.9)
        self.fig, axes = plt.subplots(nrows, ncols, figsize=self.size, squeeze=False, sharex=sharex)
        self.axes = axes
        chars = max(40, int(self.size[0] * 9.5))  # about 9.5 characters per inch at this font size
        self.title = "\n".join(textwrap.wrap(title, chars))
        self.fig.suptitle(self.title, fontsize="large")
        self.used = set()
        self.legend = legend
        self.order = [r.label for r in runs]  # the figure legend lists the runs first, in this order

    def ax(self, r, c):
        self.used.add((r, c))
        return self.axes[r, c]

    def save(self, path, problems):
        import matplotlib.pyplot as plt

        nrows, ncols = self.axes.shape
        shared = {}  # label -> handle, in the order of first appearance
        for r in range(nrows):
            for c in range(ncols):
                ax = self.axes[r, c]
                if (r, c) not in self.used:
                    ax.set_visible(False)
                    continue
                ax.grid(True, which="major", alpha=0.35)
                handles, labels = ax.get_legend_handles_labels()
                pairs = [(h, lb) for h, lb in zip(handles, labels) if not lb.startswith("_")]
                if self.legend == "panel" or getattr(ax, "_daectl_local_legend", False):
                    if len(pairs) > 1 and ax.get_legend() is None:
                        ax.legend(*zip(*pairs), fontsize="small", loc="best", framealpha=0.85)
                else:
                    for h, lb in pairs:
                        shared.setdefault(lb, h)
        rank = {lb: k for k, lb in enumerate(self.order)}
        shared = dict(sorted(shared.items(), key=lambda kv: rank.get(kv[0], len(rank))))
        # Lay the panels out below the title and the figure legend, measured as drawn.
        renderer = self.fig.canvas.get_renderer()
        height_px = self.fig.get_figheight() * self.fig.dpi
        top = self.fig._suptitle.get_window_extent(renderer).y0 / height_px - 0.01
        if len(shared) > 1 or (shared and self.legend == "figure" and len(self.used) > 1):
            ncol = min(len(shared), max(1, int(self.size[0] // 2.3)))
            while True:  # fewer columns until the legend fits the figure's width (long labels)
                legend = self.fig.legend(list(shared.values()), list(shared.keys()), loc="upper center", ncol=ncol,
                                         fontsize="small", frameon=False, bbox_to_anchor=(0.5, top))
                if ncol == 1 or legend.get_window_extent(renderer).width <= 0.98 * self.fig.get_figwidth() * self.fig.dpi:
                    break
                legend.remove()
                ncol -= 1
            top = legend.get_window_extent(renderer).y0 / height_px - 0.005
        for r in range(nrows):
            for c in range(ncols):
                if (r, c) in self.used:
                    problems.extend(f"{os.path.basename(path)}: panel ({r + 1},{c + 1}) {p}"
                                    for p in _audit_axes(self.axes[r, c], set(shared)))
        if not self.title.strip():
            problems.append(f"{os.path.basename(path)}: no title")
        self.fig.tight_layout(rect=(0, 0, 1, top), pad=0.5, h_pad=1.0, w_pad=1.2)
        self.fig.savefig(path, dpi=110)
        plt.close(self.fig)
        return path


def mark_local(ax):
    """The panel keeps its own legend (its lines are not those of the runs)."""
    ax._daectl_local_legend = True


def _audit_axes(ax, in_figure_legend):
    problems = []
    if not ax.get_xlabel():
        problems.append("has no x label")
    if not ax.get_ylabel():
        problems.append("has no y label")
    categorical = getattr(ax, "_daectl_categorical_x", False)
    for which, text in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
        if text and "[" not in text and not (which == "x" and categorical):
            problems.append(f"{which} label {text!r} has no unit")
    if not ax.get_title():
        problems.append("has no title")
    labelled = [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    legend = ax.get_legend()
    in_panel = {t.get_text() for t in legend.get_texts()} if legend is not None else set()
    missing = [lb for lb in labelled if lb not in in_panel and lb not in in_figure_legend]
    if len(ax.get_lines()) > 1 and missing:
        problems.append(f"has lines in no legend: {', '.join(missing)}")
    if len(ax.get_lines()) > 1 and not labelled:
        problems.append("has several lines and no legend")
    return problems


def _positive(values):
    import numpy as np
    a = np.abs(np.asarray(values, dtype=float))
    return np.where(a > 0, a, np.nan)


def _semilogy(ax, t, values, **kw):
    """|values| on a log axis; exact zeros (e.g. at t0) leave gaps instead of squashing it."""
    import numpy as np
    mag = _positive(values)
    ax.semilogy(t, mag, **kw)
    if not np.isfinite(mag).any():
        ax.text(0.5, 0.5, f"{kw.get('label', 'signal')} is identically zero", transform=ax.transAxes,
                ha="center", va="center")


def _zoom_limits(ax, arrays, t, t_from, log=False):
    """Sets the y-limits from the data after t_from (the transient left out)."""
    import numpy as np
    mask = t >= t_from
    if mask.sum() < 2:
        return
    parts = [np.asarray(a, dtype=float)[mask] for a in arrays]
    values = np.concatenate([p[np.isfinite(p)] for p in parts]) if parts else np.array([])
    if values.size == 0:
        return
    if log:
        values = values[values > 0]
        if values.size == 0:
            return
        lo, hi = values.min(), values.max()
        ax.set_ylim(lo / 1.5, hi * 1.5)
        return
    lo, hi = values.min(), values.max()
    pad = 0.06 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
    ax.set_ylim(lo - pad, hi + pad)


def _draw_order(runs, key):
    """Runs with the widest signal first, so that the quieter ones stay visible on top."""
    import numpy as np
    def spread(run):
        v = key(run)
        v = v[np.isfinite(v)]
        return float(np.ptp(v)) if v.size else 0.0
    return sorted(runs, key=spread, reverse=True)


# ------------------------------------------------------------------------------------------------
# Programs: the runs that one metrics file names, or a lone file
# ------------------------------------------------------------------------------------------------

class Run:
    def __init__(self, name, table, schema, color):
        self.name = name
        self.label = run_label(name)
        self.table = table
        self.schema = schema
        self.color = color

    @property
    def t(self):
        return self.table[time_column(self.table)]


class Program:
    def __init__(self, name, schema, runs, metrics=None):
        self.name = name
        self.schema = schema
        self.runs = runs
        self.metrics = metrics

    @property
    def title(self):
        base = PROGRAM_TITLES.get(self.name, self.name)
        return f"{self.name} — {base}" if self.name in PROGRAM_TITLES else base


def group_programs(tables):
    """Groups the time series <p>_<run>.csv with the metrics file <p>_metrics.csv that names them."""
    colors = _colors()
    schemas = {id(t): detect_schema(t) for t in tables}
    metrics = [t for t in tables if schemas[id(t)] == "metrics"]
    claimed = set()
    programs = []
    for m in metrics:
        program = m.stem[: -len("_metrics")] if m.stem.endswith("_metrics") else m.stem
        names = metric_run_names(m)
        runs = []
        for name in names:
            match = next((t for t in tables if t.stem == f"{program}_{name}" and id(t) not in claimed
                          and schemas[id(t)] != "metrics"), None)
            if match is not None:
                claimed.add(id(match))
                runs.append(Run(name, match, schemas[id(match)], colors[len(runs) % len(colors)]))
        claimed.add(id(m))
        kinds = {r.schema for r in runs}
        if len(kinds) > 1:  # runs of different schemas are not one comparison
            for r in runs:
                claimed.discard(id(r.table))
            runs = []
        programs.append(Program(program, runs[0].schema if runs else "metrics", runs, m))
    for t in tables:
        if id(t) in claimed:
            continue
        schema = schemas[id(t)]
        run_name = t.stem
        for prefix in ("delta_", "pkm_compare_", "arm_force_position_"):
            if t.stem.startswith(prefix) and t.stem != prefix.rstrip("_"):
                run_name = t.stem[len(prefix):]
        programs.append(Program(t.stem, schema, [Run(run_name, t, schema, colors[0])]))
    return programs


def metric_run_names(m):
    first = m.header[0]
    if first in m.text:
        return list(m.text[first])
    return [f"#{int(v)}" for v in m[first]]


# ------------------------------------------------------------------------------------------------
# Shared panels
# ------------------------------------------------------------------------------------------------

def _window_max(t, v, n):
    """Maximum of |v| over consecutive windows of n samples, at the windows' centres."""
    import numpy as np
    v = np.abs(np.asarray(v, dtype=float))
    if n <= 1 or v.size < 2 * n:
        return t, v
    m = v.size // n
    head = v[: m * n].reshape(m, n).max(axis=1)
    centres = t[: m * n].reshape(m, n).mean(axis=1)
    return centres, head


def _log_ticks(ax):
    """Labels between the decades when a log axis spans less than two of them."""
    import matplotlib.ticker as mticker
    lo, hi = ax.get_ylim()
    if lo > 0 and hi / lo < 100:
        ax.yaxis.set_major_locator(mticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(mticker.NullFormatter())


def panel_signal(ax, runs, column_of, ylabel, title, t_from=None, log=False, limit=None, order=True,
                 envelope_s=None, clip_before=None, unit=""):
    """One signal of every run against time.

    log: |x| on a log axis; t_from: only t >= t_from (the zoom after the transient); envelope_s:
    the maximum of |x| over windows of that length (readable residuals); clip_before: the y-limits
    come from t >= clip_before and the peak left off scale is written in the panel.
    """
    import numpy as np
    drawn = _draw_order(runs, lambda r: np.asarray(column_of(r))) if order and len(runs) > 1 else runs
    kept, peak = [], 0.0
    for run in drawn:
        t, v = run.t, np.asarray(column_of(run), dtype=float)
        if t_from is not None:
            mask = t >= t_from
            t, v = t[mask], v[mask]
        if envelope_s and t.size > 1:
            n = max(1, int(round(envelope_s / max(float(np.median(np.diff(t))), 1e-12))))
            t, v = _window_max(t, v, n)
        kw = dict(color=run.color, label=run.label, lw=1.0, alpha=0.9 if len(runs) > 1 else 1.0)
        if log:
            _semilogy(ax, t, v, **kw)
        else:
            ax.plot(t, v, **kw)
        if clip_before is not None:
            kept.append(v[t >= clip_before])
            early = v[t < clip_before]
            if early.size:
                peak = max(peak, float(np.nanmax(np.abs(early))))
    if clip_before is not None and kept:
        values = np.concatenate([k[np.isfinite(k)] for k in kept])
        if values.size:
            lo, hi = values.min(), values.max()
            pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
            if peak > max(abs(lo), abs(hi)) + pad:
                ax.set_ylim(lo - pad, hi + pad)
                ax.text(0.01, 0.97, f"off scale before t = {clip_before:g} s: |peak| {peak:.3g} {unit}",
                        transform=ax.transAxes, ha="left", va="top", fontsize="x-small",
                        bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
    if limit is not None:
        shown = [np.abs(ln.get_ydata()) for ln in ax.get_lines() if len(ln.get_ydata())]
        peak_shown = max((float(np.nanmax(v)) for v in shown), default=0.0)
        if t_from is not None and limit > 1.3 * peak_shown:
            # A zoom keeps its scale: the limit is named, not drawn far outside the data.
            ax.text(0.99, 0.97, f"torque limit ±{limit:g} N·m: off scale", transform=ax.transAxes, ha="right",
                    va="top", fontsize="x-small", color="red",
                    bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.9))
        else:
            for sign in (1, -1) if not log else (1,):
                ax.axhline(sign * limit, color="red", ls=":", lw=1.2,
                           label=f"torque limit ±{limit:g} N·m" if sign == 1 else "_nolegend_")
    if log:
        _log_ticks(ax)
    if envelope_s and "max per" not in title:
        title += f" (max per {envelope_s * 1e3:g} ms)"
    ax.set_ylabel(ylabel)
    ax.set_xlabel("t [s]")
    ax.set_title(title, fontsize="medium")


def panel_tracking(ax, runs, actual, desired, ylabel, title):
    """Actual of every run and the reference (dashed black, from the first run)."""
    for run in runs:
        ax.plot(run.t, run.table[actual], color=run.color, lw=1.0, label=run.label)
    ref = runs[0]
    ax.plot(ref.t, ref.table[desired], "k--", lw=1.0, label="reference", zorder=5)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("t [s]")
    ax.set_title(title, fontsize="medium")


def panel_path(ax, runs, xcol, ycol, xref, yref, xlabel, ylabel, title):
    ref = runs[0]
    ax.plot(ref.table[xref], ref.table[yref], "k--", lw=1.0, label="reference", zorder=5)
    for run in runs:
        ax.plot(run.table[xcol], run.table[ycol], color=run.color, lw=1.0, label=run.label)
        ax.plot(run.table[xcol][0], run.table[ycol][0], "o", color=run.color, ms=4, label="_start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize="medium")


def is_counter(name):
    return name.startswith(COUNTER_PREFIXES) or name in COUNTER_NAMES


def is_cost(name):
    return is_counter(name) or name in TIMING_NAMES


def panel_bars(ax, program, metric, title=None, log=None):
    """One bar per run of one metric, the run's colour and name; counts labelled as integers."""
    import numpy as np
    m = program.metrics
    names = metric_run_names(m)
    values = np.asarray(m[metric], dtype=float)
    colors = _colors()
    run_colors = {r.name: r.color for r in program.runs}
    bar_colors = [run_colors.get(n, colors[k % len(colors)]) for k, n in enumerate(names)]
    labels = [run_label(n) for n in names]
    x = np.arange(len(names))
    finite = values[np.isfinite(values)]
    if log is None:
        positive = finite[finite > 0]
        log = positive.size == finite.size and positive.size > 1 and positive.max() / positive.min() > 50
    heights = np.where(np.isfinite(values), values, 0.0)
    ax.bar(x, heights, color=bar_colors)
    if log:
        ax.set_yscale("log")
    for k, v in enumerate(values):
        text = "n/a" if not np.isfinite(v) else (f"{int(round(v))}" if is_counter(metric) else f"{v:.3g}")
        ax.annotate(text, (x[k], heights[k] if np.isfinite(v) and heights[k] > 0 else 0),
                    ha="center", va="bottom", fontsize="x-small", xytext=(0, 2), textcoords="offset points")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=20 if len(labels) > 2 else 0, ha="right" if len(labels) > 2 else "center",
                       fontsize="small")
    unit = unit_from_suffix(metric)
    ax.set_ylabel(label(metric_description(metric), unit))
    first = m.header[0]
    ax.set_xlabel(first if first not in LEGACY_INDEX_COLUMNS else first.replace("_index", ""))
    ax._daectl_categorical_x = True
    ax.set_title(title or metric, fontsize="small")
    lo, hi = ax.get_ylim()
    if log and lo > 0:
        ax.set_ylim(lo, hi * (hi / lo) ** 0.12)  # room for the value above the tallest bar
    elif hi > 0:
        ax.set_ylim(0, hi * 1.12)


_DESCRIPTIONS = [
    (r"^rms_", "rms "), (r"^max_", "max "), (r"_error", " error"), (r"_torque_jump", " torque jump"),
]


def metric_description(metric):
    """A short axis text for a metric: its name without the unit suffix, underscores as spaces."""
    base = re.sub(r"_per_(s|sample)$", "", metric)
    for suffix, _ in _SUFFIX_UNITS:
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            break
    if metric in TIMING_NAMES:
        return "wall time"
    return base.replace("_", " ")


def figure_metrics(program, stem, problems, written):
    """Performance metrics (no counters, no wall time) and, separately, the solver's cost."""
    m = program.metrics
    metrics = [h for h in m.header[1:] if h in m.numeric]
    perf = [h for h in metrics if not is_cost(h)]
    cost = [h for h in metrics if is_cost(h)]
    for names, suffix, what in ((perf, "metrics", "performance metrics per run"),
                                (cost, "solver", "IDA counters and wall time per control sample")):
        if not names:
            continue
        ncols = min(4, len(names))
        nrows = -(-len(names) // ncols)
        fig = Figure(nrows, ncols, f"{program.title}: {what}", width=3.9, height=3.0, runs=program.runs)
        for k, name in enumerate(names):
            panel_bars(fig.ax(k // ncols, k % ncols), program, name)
        written.append(fig.save(f"{stem}_{suffix}.png", problems))


def figure_other_columns(program, stem, problems, written):
    """Columns the schema does not use, plotted generically (never dropped)."""
    run = program.runs[0]
    extra = [c for c in run.table.header if c in run.table.numeric
             and c not in used_columns(program.schema, run.table)]
    if not extra:
        return
    written.extend(plot_generic_columns(program, extra, f"{stem}_other_columns.png",
                                        f"{program.title}: columns not in the {program.schema} schema",
                                        problems))


# ------------------------------------------------------------------------------------------------
# Delta robot
# ------------------------------------------------------------------------------------------------

def _norm(table, columns, kind="2"):
    import numpy as np
    a = np.vstack([table[c] for c in columns])
    return np.abs(a).max(axis=0) if kind == "inf" else np.sqrt((a ** 2).sum(axis=0))


def _delta_signals(run):
    d = run.table
    return {
        "cart_err": _norm_diff(d, "xyz", "{}", "{}_d"),
        "joint_err": _norm_diff(d, (1, 2, 3), "theta{}", "theta_d{}", kind="inf"),
        "u_inf": _norm(d, ["u1", "u2", "u3"], "inf"),
    }


def _norm_diff(d, keys, actual, desired, kind="2"):
    import numpy as np
    a = np.vstack([d[actual.format(k)] - d[desired.format(k)] for k in keys])
    return np.abs(a).max(axis=0) if kind == "inf" else np.sqrt((a ** 2).sum(axis=0))


def _torque_limit(runs):
    import numpy as np
    for run in runs:
        if "u_limit" in run.table:
            v = run.table["u_limit"]
            v = v[np.isfinite(v) & (v > 0)]
            if v.size:
                return float(v.max())
    return None


def plot_delta(program, stem, t_tr, problems):
    import numpy as np
    runs = program.runs
    written = []
    title = program.title
    limit = _torque_limit(runs)
    sig = {r.name: _delta_signals(r) for r in runs}
    t_end = max(float(r.t[-1]) for r in runs)
    t_tr = min(t_tr, 0.5 * t_end)

    # Summary.
    rows = 3 if program.metrics is not None else 2
    fig = Figure(rows, 3, f"{title}: summary", runs=runs)
    panel_path(fig.ax(0, 0), runs, "x", "y", "x_d", "y_d", "x [m]", "y [m]", "platform path, top view")
    panel_signal(fig.ax(0, 1), runs, lambda r: sig[r.name]["cart_err"], "‖P − P_d‖ [m]",
                 "Cartesian error", log=True, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(0, 2), runs, lambda r: sig[r.name]["joint_err"], "max_i |θ_i − θ_d,i| [rad]",
                 "joint error", log=True, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(1, 0), runs, lambda r: sig[r.name]["u_inf"], "max_i |u_i| [N·m]",
                 "motor torque, whole run (log)", log=True, limit=limit)
    panel_signal(fig.ax(1, 1), runs, lambda r: sig[r.name]["u_inf"], "max_i |u_i| [N·m]",
                 f"motor torque after the transient (t ≥ {t_tr:g} s)", t_from=t_tr, limit=limit)
    panel_signal(fig.ax(1, 2), runs, lambda r: r.table["constraint_residual"], "‖f̃(s)‖∞ [m]",
                 "loop-closure residual (max per 20 ms)", log=True, envelope_s=ENVELOPE_S, order=False)
    if program.metrics is not None:
        for c, metric in enumerate(("rms_cartesian_error_m", "rms_torque_Nm", "chattering_index_Nm_per_s")):
            if metric in program.metrics:
                panel_bars(fig.ax(2, c), program, metric)
    written.append(fig.save(f"{stem}_summary.png", problems))

    # Path: top and side views.
    fig = Figure(1, 2, f"{title}: platform path", width=5.2, height=4.4, runs=runs)
    panel_path(fig.ax(0, 0), runs, "x", "y", "x_d", "y_d", "x [m]", "y [m]", "top view (x–y)")
    panel_path(fig.ax(0, 1), runs, "x", "z", "x_d", "z_d", "x [m]", "z [m]", "side view (x–z)")
    written.append(fig.save(f"{stem}_path.png", problems))

    # Tracking: joints and Cartesian, reference dashed.
    fig = Figure(2, 3, f"{title}: tracking (reference dashed)", runs=runs)
    for i in range(3):
        panel_tracking(fig.ax(0, i), runs, f"theta{i + 1}", f"theta_d{i + 1}", f"θ{i + 1} [rad]", f"motor angle θ{i + 1}")
    for i, c in enumerate("xyz"):
        panel_tracking(fig.ax(1, i), runs, c, f"{c}_d", f"{c} [m]", f"platform {c}")
    written.append(fig.save(f"{stem}_tracking.png", problems))

    # Errors per coordinate, log.
    fig = Figure(2, 3, f"{title}: tracking errors per coordinate", runs=runs)
    for i in range(3):
        panel_signal(fig.ax(0, i), runs, lambda r, i=i: r.table[f"theta{i + 1}"] - r.table[f"theta_d{i + 1}"],
                     f"|θ{i + 1} − θ_d{i + 1}| [rad]", f"joint {i + 1}", log=True, order=False, envelope_s=ENVELOPE_S)
    for i, c in enumerate("xyz"):
        panel_signal(fig.ax(1, i), runs, lambda r, c=c: r.table[c] - r.table[f"{c}_d"],
                     f"|{c} − {c}_d| [m]", f"platform {c}", log=True, order=False, envelope_s=ENVELOPE_S)
    written.append(fig.save(f"{stem}_errors.png", problems))

    # Torques: whole run and after the transient.
    fig = Figure(3, 2, f"{title}: motor torques (left: whole run; right: after the transient)", runs=runs)
    for i in range(3):
        col = f"u{i + 1}"
        panel_signal(fig.ax(i, 0), runs, lambda r, col=col: r.table[col], f"u{i + 1} [N·m]",
                     f"motor {i + 1}, whole run", limit=limit)
        panel_signal(fig.ax(i, 1), runs, lambda r, col=col: r.table[col], f"u{i + 1} [N·m]",
                     f"motor {i + 1}, t ≥ {t_tr:g} s", t_from=t_tr, limit=limit)
    written.append(fig.save(f"{stem}_torques.png", problems))

    # Constraints: residual and the three multipliers.
    fig = Figure(2, 2, f"{title}: loop constraints", runs=runs)
    panel_signal(fig.ax(0, 0), runs, lambda r: r.table["constraint_residual"], "‖f̃(s)‖∞ [m]",
                 "position-level residual (max per 20 ms)", log=True, order=False, envelope_s=ENVELOPE_S)
    for k, (r_, c_) in enumerate(((0, 1), (1, 0), (1, 1))):
        col = f"lambda{k + 1}"
        panel_signal(fig.ax(r_, c_), runs, lambda r, col=col: r.table[col], f"λ{k + 1} [N]",
                     f"λ{k + 1}: axial force of forearm {k + 1} (< 0: tension)", clip_before=t_tr, unit="N")
    written.append(fig.save(f"{stem}_constraints.png", problems))

    if program.metrics is not None:
        figure_metrics(program, stem, problems, written)
    figure_other_columns(program, stem, problems, written)
    return written


# ------------------------------------------------------------------------------------------------
# Slider PKM
# ------------------------------------------------------------------------------------------------

def plot_pkm(program, stem, t_tr, problems):
    runs = program.runs
    written = []
    title = program.title
    t_end = max(float(r.t[-1]) for r in runs)
    t_tr = min(t_tr, 0.5 * t_end)
    pos_err = {r.name: _norm_diff(r.table, "yz", "{}", "{}_d") for r in runs}
    f_inf = {r.name: _norm(r.table, ["F1", "F2", "F3", "F4"], "inf") for r in runs}

    rows = 3 if program.metrics is not None else 2
    fig = Figure(rows, 3, f"{title}: summary", runs=runs)
    panel_path(fig.ax(0, 0), runs, "y", "z", "y_d", "z_d", "y [m]", "z [m]", "moving platform path (y–z)")
    panel_signal(fig.ax(0, 1), runs, lambda r: pos_err[r.name], "‖(y, z) − (y_d, z_d)‖ [m]",
                 "position error", log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(0, 2), runs, lambda r: r.table["beta"] - r.table["beta_d"], "|β − β_d| [rad]",
                 "orientation error", log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(1, 0), runs, lambda r: f_inf[r.name], "max_i |F_i| [N]",
                 "slider force, whole run (log)", log=True)
    panel_signal(fig.ax(1, 1), runs, lambda r: f_inf[r.name], "max_i |F_i| [N]",
                 f"slider force after the transient (t ≥ {t_tr:g} s)", t_from=t_tr)
    panel_signal(fig.ax(1, 2), runs, lambda r: r.table["F1"], "F1 [N]",
                 f"slider 1 force after the transient (signed)", t_from=t_tr)
    if program.metrics is not None:
        for c, metric in enumerate(("rms_error_z_m", "max_slider_force_after_transient_N",
                                    "chattering_index_N_per_s")):
            if metric in program.metrics:
                panel_bars(fig.ax(2, c), program, metric)
    written.append(fig.save(f"{stem}_summary.png", problems))

    fig = Figure(1, 2, f"{title}: platform path and orientation", width=5.2, height=4.2, runs=runs)
    panel_path(fig.ax(0, 0), runs, "y", "z", "y_d", "z_d", "y [m]", "z [m]", "path in the y–z plane")
    panel_tracking(fig.ax(0, 1), runs, "beta", "beta_d", "β [rad]", "orientation β")
    written.append(fig.save(f"{stem}_path.png", problems))

    fig = Figure(3, 1, f"{title}: tracking (reference dashed)", width=9.0, height=2.5, runs=runs)
    for i, (c, unit) in enumerate((("y", "m"), ("z", "m"), ("beta", "rad"))):
        sym = "β" if c == "beta" else c
        panel_tracking(fig.ax(i, 0), runs, c, f"{c}_d", f"{sym} [{unit}]", sym)
    written.append(fig.save(f"{stem}_tracking.png", problems))

    fig = Figure(3, 1, f"{title}: tracking errors", width=9.0, height=2.5, runs=runs)
    for i, (c, unit) in enumerate((("y", "m"), ("z", "m"), ("beta", "rad"))):
        sym = "β" if c == "beta" else c
        panel_signal(fig.ax(i, 0), runs, lambda r, c=c: r.table[c] - r.table[f"{c}_d"],
                     f"|{sym} − {sym}_d| [{unit}]", f"{sym} error", log=True, order=False, envelope_s=ENVELOPE_S)
    written.append(fig.save(f"{stem}_errors.png", problems))

    # Slider forces: one row per slider; whole run and after the transient.
    fig = Figure(4, 2, f"{title}: slider forces (left: whole run; right: after the transient)", height=2.4, runs=runs)
    for i in range(4):
        col = f"F{i + 1}"
        panel_signal(fig.ax(i, 0), runs, lambda r, col=col: r.table[col], f"F{i + 1} [N]", f"slider {i + 1}")
        panel_signal(fig.ax(i, 1), runs, lambda r, col=col: r.table[col], f"F{i + 1} [N]",
                     f"slider {i + 1}, t ≥ {t_tr:g} s", t_from=t_tr)
    written.append(fig.save(f"{stem}_forces.png", problems))

    # Generalized forces τ = Jᵀ F, each in its own unit, and the sliding variables.
    fig = Figure(3, 2, f"{title}: generalized force τ = JᵀF (left) and sliding variables s (right), "
                       f"t ≥ {t_tr:g} s", height=2.5, runs=runs)
    for i, (unit, what) in enumerate((("N", "τ1 (y)"), ("N", "τ2 (z)"), ("N·m", "τ3 (β)"))):
        col = f"tau{i + 1}"
        panel_signal(fig.ax(i, 0), runs, lambda r, col=col: r.table[col], f"τ{i + 1} [{unit}]", what, t_from=t_tr)
    for i, (unit, what) in enumerate((("m/s", "s1 (y)"), ("m/s", "s2 (z)"), ("rad/s", "s3 (β)"))):
        col = f"s{i + 1}"
        panel_signal(fig.ax(i, 1), runs, lambda r, col=col: r.table[col], f"s{i + 1} [{unit}]", what, t_from=t_tr)
    written.append(fig.save(f"{stem}_generalized_forces.png", problems))

    if program.metrics is not None:
        figure_metrics(program, stem, problems, written)
    figure_other_columns(program, stem, problems, written)
    return written


# ------------------------------------------------------------------------------------------------
# Arm on the wall
# ------------------------------------------------------------------------------------------------

def _arm_links(table, n):
    """Link lengths fitted to x, y (relative joint angles), or None if they do not fit."""
    import numpy as np
    q = np.vstack([table[f"q{i}"] for i in range(1, n + 1)])
    for absolute in (False, True):
        theta = q if absolute else np.cumsum(q, axis=0)
        a = np.vstack([np.hstack([np.cos(theta[i]), np.sin(theta[i])]) for i in range(n)]).T
        b = np.hstack([table["x"], table["y"]])
        lengths, *_ = np.linalg.lstsq(a, b, rcond=None)
        if np.max(np.abs(a @ lengths - b)) < 1e-6 and (lengths > 0).all():
            return lengths, absolute
    return None


def _draw_arm(ax, table, n, fit, k, color, alpha, lw, label_text):
    import numpy as np
    lengths, absolute = fit
    q = np.array([table[f"q{i}"][k] for i in range(1, n + 1)])
    theta = q if absolute else np.cumsum(q)
    pts = np.vstack([np.zeros(2), np.cumsum(np.vstack([lengths * np.cos(theta), lengths * np.sin(theta)]).T,
                                            axis=0)])
    ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, alpha=alpha, lw=lw, ms=3, label=label_text)


def panel_arm_plane(ax, runs, n, compact=False):
    """The wall near the contact path, the desired path, the contact points, the arm's poses."""
    import numpy as np
    mark_local(ax)
    ref = runs[0].table
    xd, yd = ref["x_d"], ref["y_d"]
    # The wall: a piece of the line through the desired contact points (they all lie on it),
    # 0.3 m beyond the path at each end. The model constrains the end effector only.
    pts = np.vstack([xd, yd]).T
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre)
    direction = vt[0]
    along = (pts - centre) @ direction
    wall = centre + np.outer([along.min() - 0.3, along.max() + 0.3], direction)
    ax.plot(wall[:, 0], wall[:, 1], color="0.45", lw=5, alpha=0.55, solid_capstyle="butt", label="wall (φ = 0)")
    ax.plot(xd, yd, "k--", lw=1.4, label="desired contact path X_d", zorder=6)
    for k, run in enumerate(runs):
        ax.plot(run.table["x"], run.table["y"], color=run.color, lw=1.0,
                label="contact point X of each run (run colours)" if k == 0 and not compact else "_contact")
    fit = _arm_links(ref, n)
    if fit:
        t = runs[0].t
        instants = sorted({0, int(np.searchsorted(t, 0.5 * t[-1])), len(t) - 1})
        later = ", ".join(f"{t[k]:.3g}" for k in instants[1:])
        for j, k in enumerate(instants):
            text = f"arm at t = {t[k]:.3g} s" if j == 0 else (f"arm at t = {later} s" if j == 1 else "_pose")
            _draw_arm(ax, ref, n, fit, k, "black" if j == 0 else "0.6", 0.8 if j == 0 else 0.7, 1.6, text)
        ax.plot(0, 0, "ks", ms=7, label="_base" if compact else "base (joint 1)")
    if compact:
        handles, labels = ax.get_legend_handles_labels()
        pairs = [(h, lb) for h, lb in zip(handles, labels) if not lb.startswith("_")]
        ax.legend(*zip(*pairs), fontsize="x-small", loc="upper right", framealpha=0.9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("the arm's plane: wall, path, poses", fontsize="medium")


def panel_contact_force(ax, runs):
    """The normal force on the wall [N] of every run, and the desired one: λ_d / (J_φ J_φᵀ),
    with J_φ J_φᵀ = λ / contact_force_n at the run's pose."""
    import numpy as np
    panel_signal(ax, runs, lambda r: r.table["contact_force_n"], "normal force [N]",
                 "contact force on the wall, λ / (J_φ J_φᵀ)")
    ref = runs[0].table
    with np.errstate(divide="ignore", invalid="ignore"):
        desired = np.where(np.abs(ref["lambda"]) > 1e-9, ref["lambda_d"] * ref["contact_force_n"] / ref["lambda"],
                           np.nan)
    ax.plot(runs[0].t, desired, "k--", lw=1.0, label="reference", zorder=5)


def plot_arm(program, stem, t_tr, problems):
    runs = program.runs
    written = []
    title = program.title
    n = arm_dof(set(runs[0].table.numeric))
    t_end = max(float(r.t[-1]) for r in runs)
    t_tr = min(t_tr, 0.5 * t_end)
    pos_err = {r.name: _norm_diff(r.table, "xy", "{}", "{}_d") for r in runs}
    u_inf = {r.name: _norm(r.table, [f"u{i}" for i in range(1, n + 1)], "inf") for r in runs}
    has_contact = all("contact_force_n" in r.table for r in runs)

    rows = 3 if program.metrics is not None else 2
    fig = Figure(rows, 3, f"{title}: summary", runs=runs)
    panel_arm_plane(fig.ax(0, 0), runs, n, compact=True)
    panel_signal(fig.ax(0, 1), runs, lambda r: pos_err[r.name], "‖X − X_d‖ [m]", "contact point error",
                 log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(0, 2), runs, lambda r: r.table["lambda"] - r.table["lambda_d"], "|λ − λ_d| [N·m²]",
                 "force (multiplier) error", log=True, order=False, envelope_s=ENVELOPE_S)
    if has_contact:
        panel_contact_force(fig.ax(1, 0), runs)
    panel_signal(fig.ax(1, 1), runs, lambda r: u_inf[r.name], "max_i |U_i| [N·m]", "joint torque, whole run")
    panel_signal(fig.ax(1, 2), runs, lambda r: r.table["phi"], "|φ| [m]",
                 "wall constraint residual (max per 20 ms)", log=True, order=False, envelope_s=ENVELOPE_S)
    if program.metrics is not None:
        for c, metric in enumerate(("max_cartesian_error_m", "max_force_error_Nm2", "chattering_index_Nm_per_s")):
            if metric in program.metrics:
                panel_bars(fig.ax(2, c), program, metric)
    written.append(fig.save(f"{stem}_summary.png", problems))

    fig = Figure(1, 1, f"{title}: the arm's plane", width=7.0, height=6.0, runs=runs)
    panel_arm_plane(fig.ax(0, 0), runs, n)
    written.append(fig.save(f"{stem}_plane.png", problems))

    fig = Figure(2, 2, f"{title}: tracking (reference dashed)", runs=runs)
    panel_tracking(fig.ax(0, 0), runs, "x", "x_d", "x [m]", "contact point x")
    panel_tracking(fig.ax(0, 1), runs, "y", "y_d", "y [m]", "contact point y")
    panel_tracking(fig.ax(1, 0), runs, "lambda", "lambda_d", "λ [N·m²]", "multiplier λ (force in the paper's units)")
    if has_contact:
        panel_contact_force(fig.ax(1, 1), runs)
    written.append(fig.save(f"{stem}_tracking.png", problems))

    fig = Figure(3, 1, f"{title}: tracking errors", width=9.0, height=2.5, runs=runs)
    panel_signal(fig.ax(0, 0), runs, lambda r: r.table["x"] - r.table["x_d"], "|x − x_d| [m]", "x error",
                 log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(1, 0), runs, lambda r: r.table["y"] - r.table["y_d"], "|y − y_d| [m]", "y error",
                 log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(2, 0), runs, lambda r: r.table["lambda"] - r.table["lambda_d"], "|λ − λ_d| [N·m²]",
                 "force (multiplier) error", log=True, order=False, envelope_s=ENVELOPE_S)
    written.append(fig.save(f"{stem}_errors.png", problems))

    fig = Figure(n, 2, f"{title}: joint torques (left: whole run; right: after the transient)", runs=runs)
    for i in range(n):
        col = f"u{i + 1}"
        panel_signal(fig.ax(i, 0), runs, lambda r, col=col: r.table[col], f"U{i + 1} [N·m]", f"joint {i + 1}")
        panel_signal(fig.ax(i, 1), runs, lambda r, col=col: r.table[col], f"U{i + 1} [N·m]",
                     f"joint {i + 1}, t ≥ {t_tr:g} s", t_from=t_tr)
    written.append(fig.save(f"{stem}_torques.png", problems))

    fig = Figure(2, 1, f"{title}: wall constraint", width=9.0, height=2.8, runs=runs)
    panel_signal(fig.ax(0, 0), runs, lambda r: r.table["phi"], "|φ| [m]",
                 "constraint residual φ(q) (max per 20 ms)", log=True, order=False, envelope_s=ENVELOPE_S)
    panel_signal(fig.ax(1, 0), runs, lambda r: r.table["lambda"], "λ [N·m²]", "multiplier λ")
    written.append(fig.save(f"{stem}_constraints.png", problems))

    if program.metrics is not None:
        figure_metrics(program, stem, problems, written)
    figure_other_columns(program, stem, problems, written)
    return written


# ------------------------------------------------------------------------------------------------
# Anything else: columns grouped by unit
# ------------------------------------------------------------------------------------------------

def plot_generic_columns(program, columns, path, title, problems):
    """Panels of the given columns against time (or row number), grouped by unit; residuals and
    errors on log axes of their own."""
    import numpy as np
    run0 = program.runs[0]
    tcol = time_column(run0.table)
    groups = {}
    for c in columns:
        unit = schema_unit(program.schema, c)
        kind = "log" if re.search(r"residual|error", c) else "lin"
        groups.setdefault((kind, unit), []).append(c)
    keys = sorted(groups, key=lambda k: (k[0] == "log", str(k[1])))
    ncols = 1 if len(keys) == 1 else 2
    nrows = -(-len(keys) // ncols)
    fig = Figure(nrows, ncols, title, width=6.0 if ncols == 2 else 9.0, height=2.8, legend="panel")
    for k, key in enumerate(keys):
        ax = fig.ax(k // ncols, k % ncols)
        kind, unit = key
        for c in groups[key]:
            for run in program.runs:
                if c not in run.table:
                    continue
                x = run.table[tcol] if tcol else np.arange(len(run.table[c]))
                name = c if len(program.runs) == 1 else f"{c} ({run.label})"
                if kind == "log":
                    _semilogy(ax, x, run.table[c], label=name, lw=1.0)
                else:
                    ax.plot(x, run.table[c], label=name, lw=1.0)
        quantity = QUANTITIES.get(unit, "value")
        ax.set_ylabel(label("magnitude" if kind == "log" else quantity, unit))
        ax.set_xlabel("t [s]" if tcol else "row [number]")
        ax.set_title(("magnitude of " if kind == "log" else "") + ", ".join(groups[key]), fontsize="small")
    return [fig.save(path, problems)]


def plot_generic(program, stem, problems):
    run = program.runs[0]
    tcol = time_column(run.table)
    columns = [c for c in run.table.header if c in run.table.numeric and c != tcol]
    if not columns:
        raise PlotError("no numeric column to plot")
    return plot_generic_columns(program, columns, f"{stem}_summary.png",
                                f"{program.title}: every column", problems)


def plot_metrics_only(program, stem, problems):
    written = []
    figure_metrics(program, stem, problems, written)
    return written


# ------------------------------------------------------------------------------------------------
# Driver
# ------------------------------------------------------------------------------------------------

def plot_program(program, out_dir, transient, problems):
    first = program.runs[0].table if program.runs else program.metrics
    target = out_dir if out_dir is not None else (os.path.dirname(first.path) or ".")
    os.makedirs(target, exist_ok=True)
    stem = os.path.join(target, program.name)
    for run in program.runs:
        t = run.t if time_column(run.table) else None
        if t is not None and t.size >= 2 and not (t[1:] >= t[:-1]).all():
            print(f"plot.py: warning: {run.table.path}: column 't' is not monotonic", file=sys.stderr)
    schema = program.schema
    t_tr = transient if transient is not None else DEFAULT_TRANSIENT.get(schema, 1.0)
    if schema == "metrics" or not program.runs:
        return plot_metrics_only(program, stem, problems)
    if schema == "delta":
        return plot_delta(program, stem, t_tr, problems)
    if schema == "pkm":
        return plot_pkm(program, stem, t_tr, problems)
    if schema == "arm":
        return plot_arm(program, stem, t_tr, problems)
    return plot_generic(program, stem, problems)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="plot.py",
        description="Plot daectl example CSV output (Delta robot, arm on a wall, slider PKM, "
                    "metrics, or any CSV by its columns), sweep databases and tuning histories "
                    "into PNG files.",
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("csv", nargs="+", metavar="FILE",
                        help="CSV file(s) written by an example or daectl run; sweep.sqlite, variants.csv, "
                             "tune.sqlite, history.csv, or a folder holding sweep.sqlite or tune.sqlite")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="directory for the PNG files (default: next to each input)")
    parser.add_argument("--transient", metavar="S", type=float, default=None,
                        help="zoomed panels start at this time [s] (default: 1 s, the programs' "
                             "--transient)")
    parser.add_argument("--strict", action="store_true",
                        help="exit 1 if a figure lacks a title, an axis label with its unit, or a "
                             "legend where there are several lines")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)  # --help / bad arguments: exit 0 / 2
    _ensure_plot_modules()

    import matplotlib
    matplotlib.use("Agg")
    # Sweep databases and tuning histories are drawn by scripts/plot_studies.py, which uses this
    # module's figures: make it find this module as `plot` when this file runs as a script.
    sys.modules.setdefault("plot", sys.modules[__name__])
    sys.dont_write_bytecode = True  # no scripts/__pycache__ in the source tree
    import plot_studies

    failures = 0
    tables, sweeps, tunings = [], [], []
    for path in args.csv:
        try:
            resolved, kind = plot_studies.resolve_input(path)
            if kind in ("sweep_db", "sweep_csv"):
                sweeps.append(plot_studies.load_sweep(resolved, kind))
            elif kind in ("tune_db", "tune_csv"):
                tunings.append(plot_studies.load_tuning(resolved, kind))
            else:
                tables.append(read_csv(resolved))
        except PlotError as e:
            print(f"plot.py: error: {path}: {e}", file=sys.stderr)
            failures += 1
    problems = []
    for study in sweeps + tunings:
        try:
            written = plot_studies.plot_study(study, args.out, args.transient, problems)
        except PlotError as e:
            print(f"plot.py: error: {study.path}: {e}", file=sys.stderr)
            failures += 1
            continue
        print(f"plot.py: {study.name} ({plot_studies.describe(study)}) -> {len(written)} PNG: "
              f"{', '.join(os.path.basename(w) for w in written)}")
    if len(sweeps) > 1:  # several sweeps: also on shared axes
        written = plot_studies.plot_comparison(sweeps, args.out, problems)
        print(f"plot.py: {plot_studies.compare_name(sweeps)} (the {len(sweeps)} sweeps on shared axes) -> "
              f"{len(written)} PNG: {', '.join(os.path.basename(w) for w in written)}")
    for program in group_programs(tables):
        try:
            written = plot_program(program, args.out, args.transient, problems)
        except PlotError as e:
            print(f"plot.py: error: {program.name}: {e}", file=sys.stderr)
            failures += 1
            continue
        sources = [r.table.path for r in program.runs] + ([program.metrics.path] if program.metrics else [])
        print(f"plot.py: {program.name} ({program.schema}; {', '.join(os.path.basename(s) for s in sources)}) "
              f"-> {len(written)} PNG: {', '.join(os.path.basename(w) for w in written)}")
    for p in problems:
        print(f"plot.py: {'error' if args.strict else 'warning'}: {p}", file=sys.stderr)
    if failures:
        print(f"plot.py: {failures} of {len(args.csv)} file(s) could not be plotted", file=sys.stderr)
        return 1
    return 1 if (args.strict and problems) else 0


if __name__ == "__main__":
    sys.exit(main())
