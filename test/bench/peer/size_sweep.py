"""Time against map size, from the rows of the size-sweep suite (tag size_sweep, side_<N>m).

Used by summarize.py (a table and log-log fits) and plot.py (a figure). The sweep's pairs are
two overlapping square boxes of side N m cut from the outdoor maps (make_suites.py); extent_m
is the larger horizontal side of the pair's occupied data, measured when it was generated.
"""
import math
import re

import numpy as np

import bench_common

SIDE = re.compile(r"^side_(\d+(?:\.\d+)?)m$")


def sweep_rows(rows):
    return [r for r in rows if "size_sweep" in r["tag_list"]]


def side_of(row):
    for tag in row["tag_list"]:
        m = SIDE.match(tag)
        if m:
            return float(m.group(1))
    return float("nan")


def stage_times(row):
    out = {}
    for item in (row["stages"] or "").split(";"):
        if "=" in item:
            k, v = item.split("=", 1)
            out[k] = float(v)
    return out


def stage_names(rows):
    names = {}
    for r in rows:
        for k in stage_times(r):
            names.setdefault(k, None)
    return list(names)


def log_log_slope(xs, ys):
    """Least-squares slope of log y against log x over the positive pairs; nan if under two."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len({p[0] for p in pts}) < 2:
        return float("nan")
    return float(np.polyfit([p[0] for p in pts], [p[1] for p in pts], 1)[0])


def columns(rows):
    """(label, value of a row) for every timed quantity of the sweep."""
    cols = [("wall s", lambda r: r["time_s"]), ("CPU s", lambda r: r["cpu_s"])]
    for name in stage_names(rows):
        cols.append(("%s s" % name, lambda r, n=name: stage_times(r).get(n, 0.0)))
    return cols


def print_sweep(name, rows):
    sweep = sweep_rows(rows)
    if not sweep:
        return
    median = lambda values: bench_common.percentile(values, 50)  # noqa: E731
    cols = columns(sweep)
    sides = sorted({side_of(r) for r in sweep})
    print("\n## Time against map extent (size sweep), %s\n" % name)
    print("Pairs of two overlapping square boxes of the given side; medians over the pairs of "
          "each side. Extent: the larger horizontal side of the pair's occupied data. The last "
          "row is the least-squares slope of log(time) against log(extent) over all pairs "
          "(1 = linear).\n")
    print("| side m | pairs | right | extent m | occupied voxels | " +
          " | ".join(c for c, _ in cols) + " |")
    print("|---|---|---|---|---|" + "---|" * len(cols))
    for side in sides:
        group = [r for r in sweep if side_of(r) == side]
        print("| %g | %d | %d | %.0f | %.0f k | %s |" % (
            side, len(group), sum(r["success"] for r in group),
            median([r["extent_m"] for r in group]),
            median([r["occupied_voxels"] for r in group]) / 1000.0,
            " | ".join("%.3f" % median([fn(r) for r in group]) for _, fn in cols)))
    extents = [r["extent_m"] for r in sweep]
    print("| slope vs extent | | | | %.2f | %s |" % (
        log_log_slope(extents, [r["occupied_voxels"] for r in sweep]),
        " | ".join("%.2f" % log_log_slope(extents, [fn(r) for r in sweep]) for _, fn in cols)))
    print("\nSlope of log(wall time) against log(occupied voxels): %.2f.\n" % log_log_slope(
        [r["occupied_voxels"] for r in sweep], [r["time_s"] for r in sweep]))


def plot_sweep(rows, path):
    """Writes a log-log figure of time against extent; False when there is no sweep row."""
    sweep = sweep_rows(rows)
    if not sweep:
        return False
    import matplotlib.pyplot as plt  # the caller has chosen the backend

    fig, axes = plt.subplots(1, 2, figsize=(14, 5))
    extents = np.array([r["extent_m"] for r in sweep])
    for label, key, color in (("wall", "time_s", "tab:blue"), ("CPU", "cpu_s", "tab:green")):
        ys = np.array([r[key] for r in sweep])
        slope = log_log_slope(extents, ys)
        axes[0].scatter(extents, ys, color=color, s=30,
                        label="%s time (slope %.2f)" % (label, slope))
    x0 = extents.min()
    y0 = bench_common.percentile([r["time_s"] for r in sweep if r["extent_m"] == x0], 50)
    xs = np.array([x0, extents.max()])
    axes[0].plot(xs, y0 * xs / x0, ls="--", color="gray", lw=1, label="linear from the smallest")
    axes[0].set(xscale="log", yscale="log", xlabel="pair extent (m)", ylabel="time (s)",
                title="time per pair against map extent")
    sides = sorted({side_of(r) for r in sweep})
    for label, fn in columns(sweep)[2:]:
        med = [bench_common.percentile([fn(r) for r in sweep if side_of(r) == s], 50)
               for s in sides]
        axes[1].plot(sides, [max(m, 1e-4) for m in med], marker="o", label=label)
    axes[1].set(xscale="log", yscale="log", xlabel="box side (m)", ylabel="median time (s)",
                title="stages, median per box side")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True
