#!/usr/bin/env python3
"""Plot the CSV files written by the daectl examples.

Recognised schemas (by header; extra columns are ignored):

  delta   t,theta1..3,dtheta1..3,x,y,z,dx,dy,dz,theta_d1..3,x_d,y_d,z_d,u1..3,
          lambda1..3,constraint_residual
  arm     t,q1..qN,dq1..dqN,x,y,x_d,y_d,lambda,lambda_d,u1..uN,phi
  pkm     t,y,z,beta,dy,dz,dbeta,y_d,z_d,beta_d,F1..F4,tau1..3,s1..s3
  metrics controller_index|variant_index,<metric>,...   (one row per run, e.g. delta_compare_metrics.csv)

For every time-series CSV <name>.csv four PNGs are written into --out:
  <name>_tracking.png     actual vs desired
  <name>_errors.png       tracking errors |e| on a log scale
  <name>_inputs.png       control inputs
  <name>_constraints.png  constraint residual and multipliers (delta, arm)
  <name>_sliding.png      sliding variables s1..s3 (pkm)
For a metrics CSV, <name>.png holds one bar chart per metric, one bar per controller.

Exit status: 0 on success, 1 if any file could not be plotted, 2 on bad arguments.
"""

import argparse
import csv
import os
import subprocess
import sys

_SYSTEM_PYTHON = "/usr/bin/python3"
_REEXEC_ENV = "DAECTL_PLOT_REEXEC"


def _missing_modules():
    missing = []
    for name in ("matplotlib", "numpy"):
        try:
            __import__(name)
        except ImportError:
            missing.append(name)
    return missing


def _ensure_plot_modules():
    """Re-exec under /usr/bin/python3 when this interpreter lacks matplotlib or numpy.

    The python3 first on PATH may be a pyenv shim that does not see Debian's
    python3-matplotlib/python3-numpy.
    """
    missing = _missing_modules()
    if not missing:
        return
    here = os.path.realpath(sys.executable or "")
    if (os.environ.get(_REEXEC_ENV) != "1"
            and os.access(_SYSTEM_PYTHON, os.X_OK)
            and os.path.realpath(_SYSTEM_PYTHON) != here):
        probe = subprocess.run([_SYSTEM_PYTHON, "-c", "import matplotlib, numpy"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               check=False)
        if probe.returncode == 0:
            os.environ[_REEXEC_ENV] = "1"
            sys.stdout.flush()
            sys.stderr.flush()
            os.execv(_SYSTEM_PYTHON,
                     [_SYSTEM_PYTHON, os.path.abspath(__file__)] + sys.argv[1:])
    print(f"plot.py: missing Python module(s): {', '.join(missing)} "
          f"(interpreter: {sys.executable or 'unknown'}; {_SYSTEM_PYTHON} does not have them "
          "either)", file=sys.stderr)
    print("plot.py: install them with: apt-get install python3-matplotlib python3-numpy",
          file=sys.stderr)
    sys.exit(1)


class PlotError(Exception):
    """A problem with one input file; reported with the file name, then the next file."""


# ------------------------------------------------------------------------------------------------
# CSV reading and schema detection
# ------------------------------------------------------------------------------------------------

def read_csv(path):
    """Returns (header list, dict column -> numpy array). Raises PlotError on bad input."""
    import numpy as np

    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = [(n, line) for n, line in enumerate(f, start=1)]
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
    if len(header) < 2 or any(not h for h in header):
        raise PlotError(f"line {header_no}: malformed header {header_line.strip()!r}")
    if len(set(header)) != len(header):
        dupes = sorted({h for h in header if header.count(h) > 1})
        raise PlotError(f"line {header_no}: duplicate column(s) {', '.join(dupes)}")

    rows = []
    for n, line in content[1:]:
        fields = next(csv.reader([line]))
        if len(fields) != len(header):
            what = "truncated" if len(fields) < len(header) else "malformed"
            raise PlotError(f"line {n}: {what} row, {len(fields)} fields but the header has "
                            f"{len(header)}")
        try:
            rows.append([float(v) for v in fields])
        except ValueError:
            bad = next((h, v) for h, v in zip(header, fields) if not _is_float(v))
            raise PlotError(f"line {n}: column {bad[0]!r} has non-numeric value {bad[1]!r}") \
                from None
    if not rows:
        raise PlotError("file has a header but no data rows")

    data = np.array(rows, dtype=float)
    return header, {h: data[:, i] for i, h in enumerate(header)}


def _is_float(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


DELTA_COLUMNS = ("t theta1 theta2 theta3 dtheta1 dtheta2 dtheta3 x y z dx dy dz "
                 "theta_d1 theta_d2 theta_d3 x_d y_d z_d u1 u2 u3 "
                 "lambda1 lambda2 lambda3 constraint_residual").split()
PKM_COLUMNS = ("t y z beta dy dz dbeta y_d z_d beta_d F1 F2 F3 F4 tau1 tau2 tau3 "
               "s1 s2 s3").split()
ARM_FIXED_COLUMNS = "t x y x_d y_d lambda lambda_d phi".split()


def arm_dof(columns):
    """Number of joints N of an arm CSV (q1..qN, dq1..dqN, u1..uN all present), else 0."""
    n = 0
    while f"q{n + 1}" in columns:
        n += 1
    if n == 0:
        return 0
    needed = [f"dq{i}" for i in range(1, n + 1)] + [f"u{i}" for i in range(1, n + 1)]
    return n if all(c in columns for c in needed) else 0


# First column of a metrics CSV: the run's index (pkm/delta_compare: controller, arm: variant).
METRICS_INDEX_COLUMNS = ("controller_index", "variant_index")


def detect_schema(header):
    columns = set(header)
    if header[0] in METRICS_INDEX_COLUMNS and "t" not in columns:
        return "metrics"
    if all(c in columns for c in DELTA_COLUMNS):
        return "delta"
    if all(c in columns for c in PKM_COLUMNS):
        return "pkm"
    if all(c in columns for c in ARM_FIXED_COLUMNS) and arm_dof(columns) > 0:
        return "arm"
    return None


SCHEMA_HELP = (
    "expected one of:\n"
    "  delta: " + ",".join(DELTA_COLUMNS) + "\n"
    "  arm:   t,q1..qN,dq1..dqN,x,y,x_d,y_d,lambda,lambda_d,u1..uN,phi\n"
    "  pkm:   " + ",".join(PKM_COLUMNS) + "\n"
    "  metrics: controller_index|variant_index,<metric>,... (one row per run)")


# ------------------------------------------------------------------------------------------------
# Plotting helpers
# ------------------------------------------------------------------------------------------------



def _figure(nrows, ncols, title, height_per_row=2.6):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols + 1.0, height_per_row * nrows + 0.8),
                             sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes


def _finish(fig, axes, path):
    import matplotlib.pyplot as plt

    for ax in axes[-1, :]:
        ax.set_xlabel("t [s]")
    for ax in axes.flat:
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small", loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _tracking(ax, t, actual, desired, label, unit):
    ax.plot(t, actual, label=label)
    ax.plot(t, desired, "--", label=f"{label} desired")
    ax.set_ylabel(f"{label} [{unit}]" if unit else label)


def _log_abs(ax, t, values, label):
    import numpy as np

    magnitude = np.abs(values)
    # Exact zeros (e.g. at t0) have no place on a log axis: leave gaps instead of squashing it.
    ax.semilogy(t, np.where(magnitude > 0, magnitude, np.nan), label=label)
    if not (magnitude > 0).any():
        ax.text(0.5, 0.5, f"{label} is identically zero", transform=ax.transAxes,
                ha="center", va="center")


def _plot_errors(out, title, t, groups):
    """groups: list of (ylabel, [(label, error array), ...]), one subplot each."""
    fig, axes = _figure(len(groups), 1, title)
    for ax, (ylabel, series) in zip(axes[:, 0], groups):
        for label, e in series:
            _log_abs(ax, t, e, label)
        ax.set_ylabel(ylabel)
    return _finish(fig, axes, out)


def _plot_lines(out, title, t, groups):
    """groups: list of (ylabel, [(label, array), ...]), one subplot each, linear scale."""
    fig, axes = _figure(len(groups), 1, title)
    for ax, (ylabel, series) in zip(axes[:, 0], groups):
        for label, v in series:
            ax.plot(t, v, label=label)
        ax.set_ylabel(ylabel)
    return _finish(fig, axes, out)


# ------------------------------------------------------------------------------------------------
# Per-schema figures
# ------------------------------------------------------------------------------------------------

def plot_delta(d, stem, name):
    t = d["t"]
    written = []

    fig, axes = _figure(2, 3, f"{name}: tracking (Delta robot)")
    for i in range(3):
        _tracking(axes[0, i], t, d[f"theta{i + 1}"], d[f"theta_d{i + 1}"], f"theta{i + 1}", "rad")
    for i, c in enumerate("xyz"):
        _tracking(axes[1, i], t, d[c], d[f"{c}_d"], c, "m")
    written.append(_finish(fig, axes, f"{stem}_tracking.png"))

    written.append(_plot_errors(f"{stem}_errors.png", f"{name}: tracking errors", t, [
        ("|theta - theta_d| [rad]",
         [(f"e_theta{i}", d[f"theta{i}"] - d[f"theta_d{i}"]) for i in (1, 2, 3)]),
        ("|p - p_d| [m]", [(f"e_{c}", d[c] - d[f"{c}_d"]) for c in "xyz"]),
    ]))

    written.append(_plot_lines(f"{stem}_inputs.png", f"{name}: joint torques", t, [
        ("u [N m]", [(f"u{i}", d[f"u{i}"]) for i in (1, 2, 3)]),
    ]))

    fig, axes = _figure(2, 1, f"{name}: constraints")
    _log_abs(axes[0, 0], t, d["constraint_residual"], "constraint_residual")
    axes[0, 0].set_ylabel("|constraint residual|")
    for i in (1, 2, 3):
        axes[1, 0].plot(t, d[f"lambda{i}"], label=f"lambda{i}")
    axes[1, 0].set_ylabel("multipliers")
    written.append(_finish(fig, axes, f"{stem}_constraints.png"))
    return written


def plot_arm(d, stem, name, n):
    t = d["t"]
    written = []

    fig, axes = _figure(2, 2, f"{name}: tracking ({n}-link arm on a wall)")
    _tracking(axes[0, 0], t, d["x"], d["x_d"], "x", "m")
    _tracking(axes[0, 1], t, d["y"], d["y_d"], "y", "m")
    _tracking(axes[1, 0], t, d["lambda"], d["lambda_d"], "lambda", "N")
    ax = axes[1, 1]
    ax.plot(t, d["phi"], label="phi")
    ax.set_ylabel("phi (wall constraint)")
    written.append(_finish(fig, axes, f"{stem}_tracking.png"))

    written.append(_plot_errors(f"{stem}_errors.png", f"{name}: tracking errors", t, [
        ("|p - p_d| [m]", [("e_x", d["x"] - d["x_d"]), ("e_y", d["y"] - d["y_d"])]),
        ("|lambda - lambda_d| [N]", [("e_lambda", d["lambda"] - d["lambda_d"])]),
    ]))

    written.append(_plot_lines(f"{stem}_inputs.png", f"{name}: joint torques", t, [
        ("u [N m]", [(f"u{i}", d[f"u{i}"]) for i in range(1, n + 1)]),
    ]))

    fig, axes = _figure(2, 1, f"{name}: constraint")
    _log_abs(axes[0, 0], t, d["phi"], "phi")
    axes[0, 0].set_ylabel("|phi|")
    axes[1, 0].plot(t, d["lambda"], label="lambda")
    axes[1, 0].plot(t, d["lambda_d"], "--", label="lambda desired")
    axes[1, 0].set_ylabel("multiplier [N]")
    written.append(_finish(fig, axes, f"{stem}_constraints.png"))
    return written


def plot_pkm(d, stem, name):
    t = d["t"]
    written = []

    fig, axes = _figure(3, 1, f"{name}: tracking (redundant slider PKM)")
    for ax, (c, unit) in zip(axes[:, 0], (("y", "m"), ("z", "m"), ("beta", "rad"))):
        _tracking(ax, t, d[c], d[f"{c}_d"], c, unit)
    written.append(_finish(fig, axes, f"{stem}_tracking.png"))

    written.append(_plot_errors(f"{stem}_errors.png", f"{name}: tracking errors", t, [
        ("|p - p_d| [m]", [("e_y", d["y"] - d["y_d"]), ("e_z", d["z"] - d["z_d"])]),
        ("|beta - beta_d| [rad]", [("e_beta", d["beta"] - d["beta_d"])]),
    ]))

    written.append(_plot_lines(f"{stem}_inputs.png", f"{name}: inputs", t, [
        ("slider forces F [N]", [(f"F{i}", d[f"F{i}"]) for i in (1, 2, 3, 4)]),
        ("generalized forces tau", [(f"tau{i}", d[f"tau{i}"]) for i in (1, 2, 3)]),
    ]))

    written.append(_plot_lines(f"{stem}_sliding.png", f"{name}: sliding variables", t, [
        ("s", [(f"s{i}", d[f"s{i}"]) for i in (1, 2, 3)]),
    ]))
    return written


def plot_metrics(d, header, stem, name):
    import matplotlib.pyplot as plt

    index = header[0]
    metrics = [h for h in header[1:]]
    labels = [f"#{int(i)}" for i in d[index]]
    ncols = min(4, len(metrics))
    nrows = -(-len(metrics) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 2.4 * nrows + 0.8),
                             squeeze=False)
    fig.suptitle(f"{name}: metrics per run ({index})")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, metric in zip(axes.flat, metrics):
        ax.bar(labels, d[metric], color=[colors[k % len(colors)] for k in range(len(labels))])
        ax.set_title(metric, fontsize="small")
        ax.tick_params(labelsize="small")
        ax.grid(True, axis="y", alpha=0.3)
    for ax in list(axes.flat)[len(metrics):]:
        ax.set_visible(False)
    fig.tight_layout()
    path = f"{stem}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def plot_file(path, out_dir):
    header, data = read_csv(path)
    schema = detect_schema(header)
    if schema is None:
        shown = ",".join(header[:30]) + (",..." if len(header) > 30 else "")
        raise PlotError(f"unrecognised CSV schema (header: {shown})\n{SCHEMA_HELP}")

    name = os.path.splitext(os.path.basename(path))[0]
    target = out_dir if out_dir is not None else (os.path.dirname(path) or ".")
    os.makedirs(target, exist_ok=True)
    stem = os.path.join(target, name)

    if schema == "metrics":
        return schema, plot_metrics(data, header, stem, name)

    t = data["t"]
    if t.size >= 2 and not (t[1:] >= t[:-1]).all():
        print(f"plot.py: warning: {path}: column 't' is not monotonic", file=sys.stderr)

    if schema == "delta":
        return schema, plot_delta(data, stem, name)
    if schema == "pkm":
        return schema, plot_pkm(data, stem, name)
    return schema, plot_arm(data, stem, name, arm_dof(set(header)))


def build_parser():
    parser = argparse.ArgumentParser(
        prog="plot.py",
        description="Plot daectl example CSV output (Delta robot, arm on a wall, slider PKM, "
                    "controller metrics) into PNG files.",
        epilog=SCHEMA_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("csv", nargs="+", metavar="CSV", help="CSV file(s) written by an example")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="directory for the PNG files (default: next to each CSV)")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)  # --help / bad arguments: exit 0 / 2
    _ensure_plot_modules()

    import matplotlib
    matplotlib.use("Agg")

    failures = 0
    for path in args.csv:
        try:
            schema, written = plot_file(path, args.out)
        except PlotError as e:
            print(f"plot.py: error: {path}: {e}", file=sys.stderr)
            failures += 1
            continue
        for png in written:
            print(f"plot.py: {path} ({schema}) -> {png}")
    if failures:
        print(f"plot.py: {failures} of {len(args.csv)} file(s) could not be plotted",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
