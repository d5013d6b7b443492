"""Figures of daectl's studies: sweep databases (docs/sweeps.md) and tuning histories
(docs/tuning.md). scripts/plot.py is the entry point: it hands this module every input that is a
sweep or tuning database, `variants.csv` or `history.csv`, or a folder holding one.

  sweep     DIR/sweep.sqlite (tables sweep, variants) or DIR/variants.csv (its export)
              <name>_cdf.png               empirical CDF of each performance metric (ok variants;
                                           the failed ones counted in the legend)
              <name>_cdf_solver.png        the same for the IDA counters and the wall time
              <name>_scatter_<key>.png     each metric against each varied key (the columns between
                                           `variant` and `status`: the schema's varied keys)
              <name>_worst_*.png           the worst variants' trajectories (DIR/worst/), drawn by
                                           plot.py's Delta, arm and PKM figures
  several   <a>_vs_<b>_cdf.png, _cdf_solver.png, _scatter_<key>.png: the sweeps on shared axes
  tuning    DIR/tune.sqlite (tables tune, evaluations) or DIR/history.csv
              <name>_convergence.png       objective of each evaluation (feasible / infeasible /
                                           failed) and the best feasible one so far, the stages
              <name>_gains.png             each gain and each constraint's worst case per evaluation

<name> is the study's folder (out/sweep_dsc_smc -> sweep_dsc_smc).
"""

import csv
import math
import os
import re
import sqlite3

import numpy as np

import plot as P

SQLITE_MAGIC = b"SQLite format 3\x00"
SWEEP_FIXED = ("variant", "status", "message", "failure_time_s", "wall_time_s")
TUNE_FIXED = ("evaluation", "stage", "objective", "penalised_objective", "status", "reason", "failed_plants",
              "wall_time_s")
FAILED_COLOR = "#d62728"
INFEASIBLE_COLOR = "#ff7f0e"
FEASIBLE_COLOR = "#1f77b4"


class Study:
    """A sweep or a tuning read from one file: its columns and rows, normalised."""

    def __init__(self, kind, path):
        self.kind = kind  # "sweep" or "tune"
        self.path = path
        folder = os.path.dirname(os.path.abspath(path))
        self.folder = folder
        base = os.path.basename(path)
        generic = base in ("sweep.sqlite", "variants.csv", "tune.sqlite", "history.csv")
        self.name = os.path.basename(folder) if generic else os.path.splitext(base)[0]
        self.spec_text = ""
        self.spec = {}


# ------------------------------------------------------------------------------------------------
# Recognising and reading the inputs
# ------------------------------------------------------------------------------------------------

def resolve_input(path):
    """The file to read for a command-line argument: a folder stands for its sweep.sqlite or
    tune.sqlite. Returns (path, kind) with kind "sweep_db", "tune_db", "sweep_csv", "tune_csv" or
    None (an ordinary CSV for plot.py). Raises PlotError for a database that is not a study's."""
    if os.path.isdir(path):
        found = [os.path.join(path, f) for f in ("sweep.sqlite", "tune.sqlite") if os.path.isfile(os.path.join(path, f))]
        if not found:
            raise P.PlotError("a folder without sweep.sqlite or tune.sqlite (give the CSV files themselves)")
        if len(found) > 1:
            raise P.PlotError("holds both sweep.sqlite and tune.sqlite: name the one to plot")
        path = found[0]
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError as e:
        raise P.PlotError(f"cannot read file: {e.strerror or e}") from None
    if head.startswith(SQLITE_MAGIC):
        return path, _database_kind(path)
    if os.path.splitext(path)[1].lower() in (".sqlite", ".sqlite3", ".db"):
        raise P.PlotError("not an SQLite database (the file does not start with 'SQLite format 3'): "
                          "expected DIR/sweep.sqlite of daectl sweep or DIR/tune.sqlite of daectl tune")
    first = head.split(b"\n", 1)[0].decode("utf-8", "replace").strip()
    columns = [c.strip() for c in next(csv.reader([first]))] if first else []
    if columns and columns[0] == "variant" and all(c in columns for c in SWEEP_FIXED):
        return path, "sweep_csv"
    if columns and columns[0] == "evaluation" and all(c in columns for c in TUNE_FIXED):
        return path, "tune_csv"
    return path, None


def _connect(path):
    uri = "file:" + os.path.abspath(path).replace("%", "%25").replace("?", "%3f").replace("#", "%23") + "?mode=ro"
    try:
        return sqlite3.connect(uri, uri=True)
    except sqlite3.Error as e:
        raise P.PlotError(f"cannot open the database: {e}") from None


def _tables(con):
    try:
        return {r[0] for r in con.execute("SELECT name FROM sqlite_schema WHERE type = 'table'")}
    except sqlite3.Error as e:
        raise P.PlotError(f"not a readable SQLite database: {e}") from None


def _database_kind(path):
    con = _connect(path)
    try:
        tables = _tables(con)
    finally:
        con.close()
    listed = ", ".join(sorted(tables)) if tables else "none"
    for kind, needed in (("sweep_db", ("sweep", "variants")), ("tune_db", ("tune", "evaluations"))):
        present = [t for t in needed if t in tables]
        if len(present) == len(needed):
            return kind
        if present:
            what = "sweep" if kind == "sweep_db" else "tuning"
            missing = ", ".join(t for t in needed if t not in tables)
            raise P.PlotError(f"a {what} database without its table(s) {missing} (tables: {listed}); "
                              f"daectl {'sweep' if what == 'sweep' else 'tune'} writes {' and '.join(needed)}")
    raise P.PlotError(f"not a sweep or tuning database (tables: {listed}): daectl sweep writes the tables "
                      "sweep and variants, daectl tune the tables tune and evaluations")


def _query(con, sql):
    try:
        cur = con.execute(sql)
        return [d[0] for d in cur.description], cur.fetchall()
    except sqlite3.Error as e:
        raise P.PlotError(f"{e} (in: {sql})") from None


def _read_csv_rows(path):
    """Header and rows of a CSV written by daectl (NULL as an empty field): numbers as floats,
    empty fields as None, other text as str."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise P.PlotError(f"cannot read file: {getattr(e, 'strerror', None) or e}") from None
    if not rows:
        raise P.PlotError("file is empty (no header line)")
    header = [h.strip() for h in rows[0]]
    out = []
    for n, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise P.PlotError(f"line {n}: {len(row)} fields but the header has {len(header)}")
        cells = []
        for cell in row:
            if cell == "":
                cells.append(None)
                continue
            try:
                cells.append(float(cell))
            except ValueError:
                cells.append(cell)
        out.append(cells)
    return header, out


def _column(header, rows, name):
    j = header.index(name)
    return [r[j] for r in rows]


def _floats(values):
    return np.array([float(v) if isinstance(v, (int, float)) else np.nan for v in values], dtype=float)


def _load_spec(study, text):
    study.spec_text = text or ""
    try:
        import tomllib
        study.spec = tomllib.loads(study.spec_text)
    except Exception:  # an older Python without tomllib, or a spec it cannot read: labels only
        study.spec = {}


def _spec_get(spec, dotted, default=None):
    node = spec
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def load_sweep(path, kind):
    s = Study("sweep", path)
    if kind == "sweep_db":
        con = _connect(path)
        try:
            info_cols, info = _query(con, "SELECT * FROM sweep")
            header, rows = _query(con, "SELECT * FROM variants ORDER BY variant")
        finally:
            con.close()
        if not info:
            raise P.PlotError("the table sweep has no row (a database daectl sweep did not finish creating)")
        meta = dict(zip(info_cols, info[0]))
        _load_spec(s, meta.get("spec"))
        s.source = meta.get("source")
        s.planned = meta.get("variants")
    else:
        header, rows = _read_csv_rows(path)
        db = os.path.join(s.folder, "sweep.sqlite")
        s.source, s.planned = None, None
        if os.path.isfile(db):  # the database beside the export: its spec gives the labels
            try:
                con = _connect(db)
                _, info = _query(con, "SELECT spec, source, variants FROM sweep")
                con.close()
                if info:
                    _load_spec(s, info[0][0])
                    s.source, s.planned = info[0][1], info[0][2]
            except P.PlotError:
                pass
    missing = [c for c in SWEEP_FIXED if c not in header]
    if missing:
        raise P.PlotError(f"the variants table lacks the column(s) {', '.join(missing)} (docs/sweeps.md, \"Database\")")
    i_variant, i_status, i_wall = header.index("variant"), header.index("status"), header.index("wall_time_s")
    if not i_variant < i_status < i_wall:
        raise P.PlotError("the variants table's columns are not in the order of docs/sweeps.md "
                          "(variant, the varied keys, status, message, failure_time_s, wall_time_s, the metrics)")
    # The schema: the varied keys are the columns between `variant` and `status`, the metrics
    # those after `wall_time_s` (src/sweep/database.cpp); no name is guessed.
    s.varied = header[i_variant + 1:i_status]
    s.metrics = header[i_wall + 1:]
    if not rows:
        raise P.PlotError("the sweep has no variant recorded yet")
    s.n = len(rows)
    s.variant = _floats(_column(header, rows, "variant")).astype(int)
    s.status = [str(v) for v in _column(header, rows, "status")]
    s.ok = np.array([st == "ok" for st in s.status])
    s.failed_messages = [m for m, st in zip(_column(header, rows, "message"), s.status) if st != "ok"]
    if not s.ok.any():
        first = str(s.failed_messages[0] or "no message")[:160]
        raise P.PlotError(f"every one of the {s.n} recorded variants failed: no metric to plot "
                          f"(variant {int(s.variant[0])}: {first}; the reasons are in the variants table's message column)")
    s.values = {c: _floats(_column(header, rows, c)) for c in s.varied + s.metrics}
    s.controller = _spec_get(s.spec, "controller.kind")
    s.model = _spec_get(s.spec, "plant.model")
    s.transient = _spec_get(s.spec, "metrics.transient_s")
    s.label = P.run_label(s.controller) if s.controller else s.name
    s.notes = spec_key_notes(s.spec_text)
    return s


def load_tuning(path, kind):
    t = Study("tune", path)
    if kind == "tune_db":
        con = _connect(path)
        try:
            _, info = _query(con, "SELECT key, value FROM tune")
            header, rows = _query(con, "SELECT * FROM evaluations ORDER BY evaluation")
        finally:
            con.close()
        meta = dict(info)
        _load_spec(t, meta.get("resolved_spec"))
    else:
        header, rows = _read_csv_rows(path)
        db = os.path.join(t.folder, "tune.sqlite")
        if os.path.isfile(db):
            try:
                con = _connect(db)
                _, info = _query(con, "SELECT key, value FROM tune")
                con.close()
                _load_spec(t, dict(info).get("resolved_spec"))
            except P.PlotError:
                pass
    missing = [c for c in TUNE_FIXED if c not in header]
    if missing:
        raise P.PlotError(f"the evaluations table lacks the column(s) {', '.join(missing)} (docs/tuning.md, \"Outputs\")")
    if not rows:
        raise P.PlotError("the tuning has no evaluation recorded yet")
    i_stage, i_obj = header.index("stage"), header.index("objective")
    i_pen, i_status = header.index("penalised_objective"), header.index("status")
    # The schema (src/tune/tune_command.cpp): the gains between `stage` and `objective`, the
    # aggregated objective terms and constraints between `penalised_objective` and `status`.
    t.gains = header[i_stage + 1:i_obj]
    between = header[i_pen + 1:i_status]
    t.terms = [c for c in between if c.startswith(("worst.", "mean."))]
    t.constraints = [c for c in between if c.startswith("max.")]
    t.evaluation = _floats(_column(header, rows, "evaluation")).astype(int)
    t.stage = [str(v) for v in _column(header, rows, "stage")]
    t.status = [str(v) for v in _column(header, rows, "status")]
    t.values = {c: _floats(_column(header, rows, c)) for c in t.gains + t.terms + t.constraints +
                ["objective", "penalised_objective", "failed_plants"]}
    t.notes = spec_key_notes(t.spec_text)
    t.controller = _spec_get(t.spec, "controller.kind")
    return t


# ------------------------------------------------------------------------------------------------
# Units and labels
# ------------------------------------------------------------------------------------------------

def _pretty_unit(unit):
    unit = unit.strip()
    unit = re.sub(r"\bN m\b", "N·m", unit)
    unit = re.sub(r"\bkg m\^2\b", "kg·m²", unit)
    return unit.replace("^2", "²").replace("^3", "³")


def spec_key_notes(text):
    """{key path: (unit or None, description)} from the comments of a resolved spec
    (`filter_time_constant_s = 0.005  # [s] first-order filter time constant T`)."""
    notes, table, arrays = {}, "", {}
    for line in text.splitlines():
        s = line.strip()
        m = re.match(r"^(\[\[?)\s*([^\]]+?)\s*\]\]?", s)
        if m:
            name = m.group(2).replace('"', "")
            if m.group(1) == "[[":
                k = arrays.get(name, -1) + 1
                arrays[name] = k
                name = f"{name}[{k}]"
            table = name
            continue
        m = re.match(r'^("[^"]+"|[A-Za-z0-9_\-]+)\s*=\s*(.*?)\s+#\s*(.*)$', s)
        if not m:
            continue
        key = m.group(1).strip('"')
        path = f"{table}.{key}" if table else key
        comment = m.group(3).strip()
        um = re.match(r"^\[([^\]]*)\]\s*(.*)$", comment)
        unit, desc = (_pretty_unit(um.group(1)), um.group(2)) if um else (None, comment)
        notes.setdefault(path, (unit, desc.replace(" x ", " × ")))
    return notes


def key_unit(notes, path):
    """The unit of a scenario key: its comment in the resolved spec, else its name's suffix,
    else "–" (no unit: a ratio, a seed)."""
    base = re.sub(r"\[\d+\]$", "", path)  # a vector component: the vector's unit
    unit = notes.get(base, (None, ""))[0]
    if unit:
        return unit.split(" (")[0] if "(" in unit else unit
    return P.unit_from_suffix(base.rsplit(".", 1)[-1]) or "–"


def key_description(notes, path):
    return notes.get(re.sub(r"\[\d+\]$", "", path), (None, ""))[1]


_PREFIXES = ((1.0, ""), (1e-3, "m"), (1e-6, "µ"), (1e-9, "n"), (1e-12, "p"))
_SCALABLE = ("m", "rad", "s")


def display_scale(unit, values):
    """A factor and a prefixed unit that put the largest |value| in [1, 1000): 0.0017 rad -> mrad."""
    finite = np.abs(values[np.isfinite(values)]) if values.size else values
    if unit not in _SCALABLE or finite.size == 0 or finite.max() == 0 or finite.max() >= 1:
        return 1.0, unit
    top = finite.max()
    for factor, prefix in _PREFIXES:
        if top >= factor:
            return 1.0 / factor, prefix + unit
    return 1e12, "p" + unit


def metric_axis_label(metric, unit):
    return P.label(P.metric_description(metric), unit)


def nan_meaning(metric):
    return "never settled" if metric.startswith("settling_time") else "no sample in the window"


def log_ticks(ax, axis):
    """Readable labels on a log axis that spans few decades: 1, 2, 5 (or every integer) of each
    decade written out, instead of one lone 10^k."""
    import matplotlib.ticker as mticker
    lo, hi = (ax.get_xlim() if axis == "x" else ax.get_ylim())
    if not (lo > 0 and hi > lo) or hi / lo >= 1000:
        return
    target = ax.xaxis if axis == "x" else ax.yaxis
    for subs in ((1.0, 2.0, 5.0), tuple(float(k) for k in range(1, 10))):
        ticks = [m * 10.0 ** e for e in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1) for m in subs]
        if sum(lo <= t <= hi for t in ticks) >= 3:
            break
    target.set_major_locator(mticker.LogLocator(base=10, subs=subs))
    target.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
    target.set_minor_formatter(mticker.NullFormatter())


def _log_scale_wanted(values, ratio=10.0):
    v = values[np.isfinite(values)]
    return v.size > 1 and (v > 0).all() and v.max() / v.min() > ratio


def _fmt(v, unit=""):
    text = f"{v:.4g}"
    return f"{text} {unit}".strip() if unit and unit not in ("count", "1") else text


def _param_text(s, key, value):
    """A varied key's value: an integer key (every value whole) exactly, a real one to 4 digits."""
    column = s.values[key]
    column = column[np.isfinite(column)]
    if column.size and np.all(column == np.round(column)):
        return str(int(value))
    return f"{value:.4g}"


def _safe(name):
    return re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_")


# ------------------------------------------------------------------------------------------------
# Sweeps
# ------------------------------------------------------------------------------------------------

class _Label:
    def __init__(self, label):
        self.label = label


def _split_metrics(metrics):
    perf = [m for m in metrics if not P.is_cost(m)]
    cost = [m for m in metrics if P.is_cost(m)]
    return perf, cost


def _sweep_counts(s):
    ok = int(s.ok.sum())
    failed = s.n - ok
    text = f"{s.n} variants: {ok} ok, {failed} failed"
    if s.planned and s.planned != s.n:
        text = f"{s.n} of {s.planned} variants recorded: {ok} ok, {failed} failed"
    return text


def _legend_label(s, several):
    ok = int(s.ok.sum())
    text = f"{s.label}: {ok} ok, {s.n - ok} failed"
    return text if several else text + " variants"


def _grid_shape(n):
    ncols = min(4, n)
    return -(-n // ncols), ncols


def panel_cdf(ax, sweeps, metric, colors, several):
    """The empirical CDF of one metric over each sweep's ok variants; y is the share of the ok
    variants, so NaN values (e.g. never settled) are the part the curve never reaches."""
    unit = P.unit_from_suffix(metric)
    pooled = np.concatenate([s.values[metric][s.ok] for s in sweeps])
    factor, shown = display_scale(unit, pooled)
    log = _log_scale_wanted(pooled)
    notes = []
    for s, color in zip(sweeps, colors):
        v = s.values[metric][s.ok]
        n_ok = v.size
        finite = np.sort(v[np.isfinite(v)]) * factor
        if n_ok == 0:
            notes.append(f"{s.label}: no ok variant")
            continue
        if finite.size == 0:
            notes.append(f"{s.label}: NaN in all {n_ok} ({nan_meaning(metric)})")
            ax.plot([], [], color=color, label=_legend_label(s, several))
            continue
        y = np.arange(1, finite.size + 1) / n_ok
        xs = np.concatenate([[finite[0]], finite])
        ys = np.concatenate([[0.0], y])
        ax.step(xs, ys, where="post", color=color, lw=1.4, label=_legend_label(s, several))
        nan = n_ok - finite.size
        p50, p95 = np.percentile(finite, 50), np.percentile(finite, 95)
        worst = int(s.variant[s.ok][np.nanargmax(v)])
        prefix = f"{s.label}: " if several else ""
        if nan:
            notes.append(f"{prefix}{nan} of {n_ok} NaN ({nan_meaning(metric)}); the other {finite.size}:")
            prefix = "  "
        fmt = (lambda v, u="": f"{v:.6g}") if P.is_counter(metric) else _fmt  # counts written out
        if finite[0] == finite[-1]:
            stats = f"{prefix}all{'' if nan else ' ' + str(finite.size)}: {fmt(finite[0], shown)}"
        else:
            stats = f"{prefix}median {fmt(p50)}, p95 {fmt(p95)}, max {fmt(finite[-1])} (variant {worst})"
        notes.append(stats)
    ax.axhline(0.95, color="0.45", ls=":", lw=1.0, label="95 % of the ok variants")
    ax.set_ylim(-0.02, 1.04)
    if log:
        ax.set_xscale("log")
        log_ticks(ax, "x")
    elif pooled[np.isfinite(pooled)].size and np.ptp(pooled[np.isfinite(pooled)]) == 0:
        c = float(pooled[np.isfinite(pooled)][0]) * factor
        ax.set_xlim(c - max(abs(c), 1.0) * 0.05, c + max(abs(c), 1.0) * 0.05)
    ax.set_xlabel(metric_axis_label(metric, shown) + (" (log)" if log else ""))
    ax.set_ylabel("fraction of ok variants [0–1]")
    # The numbers above the panel, not over the curves.
    import textwrap
    lines = [w for n in notes for w in textwrap.wrap(n, 62, subsequent_indent="    ")]
    ax.set_title("\n".join([metric] + lines), fontsize="small")


def figure_cdfs(sweeps, metrics, stem, title, problems, written, suffix):
    if not metrics:
        return
    colors = P._colors()
    several = len(sweeps) > 1
    nrows, ncols = _grid_shape(len(metrics))
    legend = [_Label(_legend_label(s, several)) for s in sweeps]
    fig = P.Figure(nrows, ncols, title, width=4.3, height=3.2, runs=legend)
    for k, metric in enumerate(metrics):
        panel_cdf(fig.ax(k // ncols, k % ncols), sweeps, metric, colors, several)
    written.append(fig.save(f"{stem}_{suffix}.png", problems))


def panel_scatter(ax, sweeps, key, metric, colors, several, key_log):
    unit = P.unit_from_suffix(metric)
    pooled = np.concatenate([s.values[metric][s.ok] for s in sweeps])
    factor, shown = display_scale(unit, pooled)
    log = _log_scale_wanted(pooled)
    for s, color in zip(sweeps, colors):
        x, y = s.values[key], s.values[metric] * factor
        good = s.ok & np.isfinite(y)
        ax.plot(x[good], y[good], "o", ls="", ms=3.2, alpha=0.75, color=color, mec="none",
                label=_legend_label(s, several))
        failed = ~s.ok
        if failed.any():
            ax.plot(x[failed], np.zeros(failed.sum()), "x", ls="", ms=6, mew=1.5, color=FAILED_COLOR if not several else color,
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label=(f"{s.label}: " if several else "") + "failed variant (no metrics), on the x axis")
        nan = s.ok & ~np.isfinite(y)
        if nan.any():
            ax.plot(x[nan], np.ones(nan.sum()), "^", ls="", ms=5, color=color, mfc="none", transform=ax.get_xaxis_transform(),
                    clip_on=False, label=(f"{s.label}: " if several else "") + "NaN metric (e.g. never settled), at the top")
    ax.margins(y=0.1)  # room between the lowest point and the failed variants' x on the axis
    if log:
        ax.set_yscale("log")
        log_ticks(ax, "y")
    if key_log:
        ax.set_xscale("log")
        log_ticks(ax, "x")
    ax.set_ylabel(metric_axis_label(metric, shown))
    ax.set_title(metric, fontsize="small")


def figure_scatter(sweeps, key, stem, title, problems, written):
    s0 = sweeps[0]
    metrics = [m for m in s0.metrics if all(m in s.values for s in sweeps)]
    perf, cost = _split_metrics(metrics)
    metrics = perf + cost
    if not metrics:
        return
    colors = P._colors()
    several = len(sweeps) > 1
    entries = []
    for s in sweeps:
        dist = _spec_get(s.spec, "sweep.vary", {}) or {}
        entries.append(dist.get(key, {}) if isinstance(dist, dict) else {})
    # How the key was drawn, when every sweep drew it the same way.
    entry = entries[0] if all(e == entries[0] for e in entries) else {}
    xs = np.concatenate([s.values[key] for s in sweeps])
    key_log = entry.get("distribution") == "log_uniform" if isinstance(entry, dict) and entry else _log_scale_wanted(xs, 30)
    unit = key_unit(s0.notes, key)
    desc = key_description(s0.notes, key)
    if isinstance(entry, dict) and entry.get("distribution"):
        d = entry["distribution"]
        if d == "grid":
            drawn = f"grid {entry.get('values')}"
        elif d == "normal":
            drawn = f"normal({entry.get('mean')}, {entry.get('std')}²) in [{entry.get('low')}, {entry.get('high')}]"
        else:
            drawn = f"{d.replace('_', '-')} in [{entry.get('low')}, {entry.get('high')}]"
    else:
        drawn = ""
    nrows, ncols = _grid_shape(len(metrics))
    legend = [_Label(_legend_label(s, several)) for s in sweeps]
    about = "; ".join(p for p in (desc, drawn) if p)
    fig = P.Figure(nrows, ncols, f"{title}: each metric against {key}" + (f" ({about})" if about else ""),
                   width=4.0, height=3.0, runs=legend)
    grid = entry.get("values") if isinstance(entry, dict) and entry.get("distribution") == "grid" else None
    for k, metric in enumerate(metrics):
        ax = fig.ax(k // ncols, k % ncols)
        panel_scatter(ax, sweeps, key, metric, colors, several, key_log)
        if grid and len(grid) <= 8:  # a grid's values are the ticks
            ax.set_xticks([float(g) for g in grid])
            ax.set_xticklabels([f"{float(g):g}" for g in grid])
        ax.set_xlabel(P.label(key, unit) if unit != "–" else f"{key} [–]")
    written.append(fig.save(f"{stem}_scatter_{_safe(key)}.png", problems))


def _worst_runs(s, problems):
    """The worst variants that DIR/worst/ holds: a plot.py Run each, and their metrics as one table."""
    folder = os.path.join(s.folder, "worst")
    listing = os.path.join(folder, "worst.csv")
    if not os.path.isfile(listing):
        return [], None, "no worst/worst.csv beside the database (the spec's [sweep] worst = 0?)"
    header, rows = _read_csv_rows(listing)
    if not all(c in header for c in ("metric", "rank", "variant", "value", "folder")):
        return [], None, f"{listing}: not the worst.csv of daectl sweep (header {', '.join(header)})"
    picks = {}
    for r in rows:
        row = dict(zip(header, r))
        k = int(row["variant"])
        metric = str(row["metric"])
        # worst/ is made anew by each completed run: a value that differs from the database
        # means the folder belongs to another run of it.
        if metric in s.values:
            mine = s.values[metric][s.variant == k]
            if mine.size != 1 or not (np.isclose(mine[0], float(row["value"]), rtol=1e-12, atol=0)
                                      or (np.isnan(mine[0]) and np.isnan(float(row["value"])))):
                return [], None, f"{listing} is not that of this database (variant {k}, {metric}): not drawn"
        picks.setdefault(k, {"folder": str(row["folder"]), "why": []})["why"].append(f"{metric} #{int(row['rank'])}")
    colors = P._colors()
    runs, metric_rows = [], []
    for k, pick in picks.items():
        vdir = os.path.join(folder, pick["folder"])
        csvs = sorted(f for f in os.listdir(vdir) if f.endswith(".csv") and f != "metrics.csv") if os.path.isdir(vdir) else []
        if not csvs:
            problems.append(f"{s.name}: worst variant {k}: no trajectory CSV in {vdir}")
            continue
        table = P.read_csv(os.path.join(vdir, csvs[0]))
        run = P.Run(f"variant {k}", table, P.detect_schema(table), colors[len(runs) % len(colors)])
        run.label = f"variant {k} (worst: {', '.join(pick['why'])})"
        runs.append(run)
        mpath = os.path.join(vdir, "metrics.csv")
        if os.path.isfile(mpath):
            metric_rows.append((run.name, P.read_csv(mpath)))
    schemas = {r.schema for r in runs}
    if len(schemas) > 1:
        return [], None, "the worst variants' CSVs have different schemas: not drawn"
    metrics = None
    if metric_rows and len(metric_rows) == len(runs):
        names = [m for m in metric_rows[0][1].header[1:] if all(m in t.numeric for _, t in metric_rows)]
        numeric = {m: np.array([t[m][0] for _, t in metric_rows]) for m in names}
        metrics = P.Table(os.path.join(folder, "worst.csv"), ["variant"] + names, numeric,
                          {"variant": [n for n, _ in metric_rows]})
    return runs, metrics, None


class _StudyProgram(P.Program):
    def __init__(self, name, schema, runs, metrics, title):
        super().__init__(name, schema, runs, metrics)
        self._title = title

    @property
    def title(self):
        return self._title


def plot_sweep(s, out_dir, transient, problems):
    target = out_dir if out_dir is not None else s.folder
    os.makedirs(target, exist_ok=True)
    stem = os.path.join(target, s.name)
    model = f" on the {s.model}" if s.model else ""
    title = f"{s.name} — {s.label}{model}, {_sweep_counts(s)}"
    written = []
    perf, cost = _split_metrics(s.metrics)
    figure_cdfs([s], perf, stem, f"{title}: empirical CDF of each metric over the ok variants", problems, written, "cdf")
    figure_cdfs([s], cost, stem, f"{title}: IDA counters and wall time, CDF over the ok variants", problems, written,
                "cdf_solver")
    for key in s.varied:
        figure_scatter([s], key, stem, title, problems, written)
    runs, metrics, note = _worst_runs(s, problems)
    if runs:
        for run in runs:  # each variant's parameters in its legend entry (the keys' last names)
            k = int(run.name.split()[-1])
            row = s.variant == k
            values = ", ".join(f"{key.split('.')[-1]} = {_param_text(s, key, float(s.values[key][row][0]))}"
                               for key in s.varied)
            run.label = f"{run.label}: {values}" if values else run.label
        program = _StudyProgram(f"{s.name}_worst", runs[0].schema, runs, metrics,
                                f"{s.name} — {s.label}: the worst variants of the sweep")
        t_tr = transient if transient is not None else (s.transient if s.transient is not None else None)
        written.extend(P.plot_program(program, target, t_tr, problems))
    elif note:
        print(f"plot.py: note: {s.name}: {note}")
    if s.failed_messages:
        first = next(k for k, ok in zip(s.variant, s.ok) if not ok)
        text = str(s.failed_messages[0] or "no message")
        print(f"plot.py: note: {s.name}: {len(s.failed_messages)} failed variant(s), drawn as x on the scatter "
              f"plots' x axis; variant {int(first)}: {text[:160]}{'...' if len(text) > 160 else ''}")
    return written


def compare_name(sweeps):
    names = [s.name for s in sweeps]
    joined = "_vs_".join(names)
    return joined if len(names) <= 3 and len(joined) <= 100 else "sweeps_compare"


def plot_comparison(sweeps, out_dir, problems):
    target = out_dir if out_dir is not None else sweeps[0].folder
    os.makedirs(target, exist_ok=True)
    labels = [s.label for s in sweeps]
    if len(set(labels)) < len(labels):  # the same controller twice: name the folders
        for s in sweeps:
            s.label = f"{s.name} ({s.label})" if s.label != s.name else s.name
    stem = os.path.join(target, compare_name(sweeps))
    title = " vs ".join(s.label for s in sweeps)
    common = [m for m in sweeps[0].metrics if all(m in s.metrics for s in sweeps[1:])]
    perf, cost = _split_metrics(common)
    written = []
    figure_cdfs(sweeps, perf, stem, f"{title}: empirical CDF of each metric over each sweep's ok variants",
                problems, written, "cdf")
    figure_cdfs(sweeps, cost, stem, f"{title}: IDA counters and wall time, CDF over the ok variants",
                problems, written, "cdf_solver")
    keys = [k for k in sweeps[0].varied if all(k in s.varied for s in sweeps[1:])]
    for key in keys:
        figure_scatter(sweeps, key, stem, title, problems, written)
    return written


# ------------------------------------------------------------------------------------------------
# Tunings
# ------------------------------------------------------------------------------------------------

def _objective_unit(t):
    """The objective's unit: that of its one metric when J is that metric itself (weight 1)."""
    if len(t.terms) == 1:
        metric = t.terms[0].split(".", 1)[1]
        j, term = t.values["objective"], t.values[t.terms[0]]
        both = np.isfinite(j) & np.isfinite(term)
        if both.any() and np.allclose(j[both], term[both], rtol=1e-12, atol=0):
            return P.unit_from_suffix(metric), f"J = {t.terms[0]}"
    weights = _spec_get(t.spec, "tune.objective", {}) or {}
    parts = [f"{w:g}·{m}" for m, w in weights.items()] if isinstance(weights, dict) else []
    return None, "J = " + (" + ".join(parts) if parts else "the weighted sum of " + ", ".join(t.terms))


def _stage_spans(t):
    spans, start = [], 0
    for i in range(1, len(t.stage) + 1):
        if i == len(t.stage) or t.stage[i] != t.stage[start]:
            spans.append((t.stage[start], int(t.evaluation[start]), int(t.evaluation[i - 1])))
            start = i
    return spans


_STAGE_STYLE = {"start": ("0.85", "start: the default gains"), "global": ("#e8f0fa", "global stage"),
                "local": ("#eaf6ea", "local stage")}


def _algorithm_names(t):
    glob = _spec_get(t.spec, "tune.global")
    constraints = _spec_get(t.spec, "tune.constraints", {}) or {}
    local = None
    if t.spec:
        local = "COBYLA" if (constraints or len(t.gains) == 1) else "BOBYQA"
    names = {"crs2": "CRS2-LM", "esch": "ESCH", "none": "none"}
    return (names.get(glob, glob) if glob else None), local


def _shade_stages(ax, t, show_labels):
    glob, local = _algorithm_names(t)
    for stage, a, b in _stage_spans(t):
        color, text = _STAGE_STYLE.get(stage, ("0.95", stage))
        if stage == "global" and glob:
            text += f" ({glob})"
        if stage == "local" and local:
            text += f" ({local})"
        ax.axvspan(a - 0.5, b + 0.5, color=color, alpha=0.9 if stage != "start" else 0.5, lw=0, zorder=0,
                   label=f"{text}, evaluations {a}–{b}" if show_labels and a != b else (f"{text}, evaluation {a}" if show_labels else "_stage"))


def plot_tuning(t, out_dir, problems):
    target = out_dir if out_dir is not None else t.folder
    os.makedirs(target, exist_ok=True)
    stem = os.path.join(target, t.name)
    written = []
    ev = t.evaluation.astype(float)
    j = t.values["objective"].copy()
    status = np.array(t.status)
    feasible, infeasible, failed = status == "ok", status == "infeasible", status == "failed"
    unit, jtext = _objective_unit(t)
    factor, shown = display_scale(unit, j[feasible | infeasible]) if unit else (1.0, None)
    j *= factor
    best = np.full(j.size, np.nan)
    run = np.inf
    for i in range(j.size):
        if feasible[i] and np.isfinite(j[i]):
            run = min(run, j[i])
        best[i] = run if np.isfinite(run) else np.nan

    who = f" — {P.run_label(t.controller)}" if t.controller else ""
    counts = (f"{j.size} evaluations: {int(feasible.sum())} feasible, {int(infeasible.sum())} infeasible, "
              f"{int(failed.sum())} failed")
    final = float(np.nanmin(best)) if np.isfinite(best).any() else np.nan
    with np.errstate(invalid="ignore", divide="ignore"):
        gap = (best - final) / abs(final) if np.isfinite(final) and final != 0 else np.full(j.size, np.nan)
    gap = np.where(gap > 0, gap, np.nan)
    rows = 2 if np.isfinite(gap).sum() >= 2 else 1
    fig = P.Figure(rows, 1, f"{t.name}{who}: tuning convergence, {counts}", width=11.0, height=4.2 if rows == 1 else 3.4)
    ax = fig.ax(0, 0)
    _shade_stages(ax, t, True)
    ax.plot(ev[feasible], j[feasible], "o", ls="", ms=4, color=FEASIBLE_COLOR, label="feasible evaluation: J")
    if infeasible.any():
        ax.plot(ev[infeasible], j[infeasible], "s", ls="", ms=4, mfc="none", color=INFEASIBLE_COLOR,
                label="infeasible (a constraint violated): J")
    if failed.any():
        ax.plot(ev[failed], np.ones(failed.sum()), "x", ls="", ms=7, mew=1.6, color=FAILED_COLOR,
                transform=ax.get_xaxis_transform(), clip_on=False, label="failed (a run failed or J is NaN): at the top")
    if np.isfinite(best).any():
        ax.step(ev, best, where="post", color="black", lw=1.6, label="best feasible J so far")
        k = int(np.nanargmin(np.where(feasible, j, np.nan)))
        ax.plot(ev[k], j[k], "*", ms=14, color="gold", mec="black", label=f"best: evaluation {int(ev[k])}, "
                f"J = {_fmt(j[k], shown or '')}", zorder=6)
    start = np.array(t.stage) == "start"
    if start.any() and np.isfinite(j[start]).any():
        ax.plot(ev[start], j[start], "D", ls="", ms=7, color="0.3", label=f"default gains: J = {_fmt(j[start][0], shown or '')}",
                zorder=5)
    shown_j = j[(feasible | infeasible) & np.isfinite(j)]
    if _log_scale_wanted(shown_j, 5):
        ax.set_yscale("log")
        log_ticks(ax, "y")
    ax.set_xlim(ev.min() - 0.5, ev.max() + 0.5)
    ax.set_xlabel("evaluation [index, in the order evaluated]")
    ax.set_ylabel(f"objective {jtext} [{shown}]" if shown else f"objective [{jtext}]")
    ax.set_title("objective of each evaluation and the best feasible one so far", fontsize="medium")
    if rows == 2:
        ax = fig.ax(1, 0)
        _shade_stages(ax, t, False)
        ax.step(ev, gap, where="post", color="black", lw=1.6, label="best feasible J so far")
        ax.set_yscale("log")
        log_ticks(ax, "y")
        ax.set_xlim(ev.min() - 0.5, ev.max() + 0.5)
        ax.set_xlabel("evaluation [index, in the order evaluated]")
        ax.set_ylabel("(J_best − J*) / J* [–]")
        ax.set_title("how far the best feasible J so far is from the final best J* (relative; the line ends where "
                     "J* is found)", fontsize="medium")
    written.append(fig.save(f"{stem}_convergence.png", problems))

    # The gains the optimiser tried and each constraint's worst case.
    panels = t.gains + t.constraints
    if panels:
        fig = P.Figure(len(panels), 1, f"{t.name}{who}: the gains of each evaluation and the constraints' worst cases",
                       width=10.5, height=2.3)
        limits = _spec_get(t.spec, "tune.constraints", {}) or {}
        bounds = _spec_get(t.spec, "tune.gains", {}) or {}
        for r, col in enumerate(panels):
            ax = fig.ax(r, 0)
            _shade_stages(ax, t, r == 0)  # the stages named once, in the figure's legend
            v = t.values[col]
            is_gain = col in t.gains
            unit = key_unit(t.notes, col) if is_gain else P.unit_from_suffix(col.split(".", 1)[1])
            f, u = display_scale(unit, v)
            for mask, marker, color, text in ((feasible, "o", FEASIBLE_COLOR, "feasible"),
                                              (infeasible, "s", INFEASIBLE_COLOR, "infeasible"),
                                              (failed, "x", FAILED_COLOR, "failed")):
                if mask.any():
                    ax.plot(ev[mask], v[mask] * f, marker, ls="", ms=3.5, color=color,
                            mfc="none" if marker == "s" else color, label=text)
            good = np.where(feasible, t.values["objective"], np.nan)
            if np.isfinite(good).any() and is_gain:
                k = int(np.nanargmin(good))
                ax.plot(ev[k], v[k] * f, "*", ms=12, color="gold", mec="black", zorder=6,
                        label="best feasible evaluation (the tuned gains)")
            log = False
            if is_gain:
                b = bounds.get(col, {}) if isinstance(bounds, dict) else {}
                if isinstance(b, dict) and "low" in b:
                    for edge in ("low", "high"):
                        ax.axhline(b[edge] * f, color="0.35", ls="--", lw=0.9, label="bounds" if edge == "low" else "_b")
                    log = b.get("scale") == "log"
                else:
                    log = _log_scale_wanted(v, 30)
                short = P.metric_description(re.sub(r"\[\d+\]$", "", col.split(".")[-1]))
                ax.set_ylabel(f"{short} [{u}]")
                ax.set_title(f"gain {col}" + (" (log scale)" if log else ""), fontsize="small")
            else:
                metric = col.split(".", 1)[1]
                if metric in limits:
                    ax.axhline(limits[metric] * f, color=FAILED_COLOR, ls=":", lw=1.3, label="constraint limit")
                log = _log_scale_wanted(v, 30)
                ax.set_ylabel(P.label(P.metric_description(metric), u))
                ax.set_title(f"constraint: worst case over the plants of {metric}"
                             + (f" (limit {limits[metric]:g})" if metric in limits else ""), fontsize="small")
            if log:
                ax.set_yscale("log")
                log_ticks(ax, "y")
            ax.set_xlim(ev.min() - 0.5, ev.max() + 0.5)
            ax.set_xlabel("evaluation [index]")
        written.append(fig.save(f"{stem}_gains.png", problems))
    return written


def plot_study(study, out_dir, transient, problems):
    if study.kind == "sweep":
        return plot_sweep(study, out_dir, transient, problems)
    return plot_tuning(study, out_dir, problems)


def describe(study):
    if study.kind == "sweep":
        return f"sweep; {os.path.basename(study.path)}, {_sweep_counts(study)}"
    status = np.array(study.status)
    return (f"tuning; {os.path.basename(study.path)}, {len(status)} evaluations, "
            f"{int((status == 'ok').sum())} feasible")
