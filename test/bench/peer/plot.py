#!/usr/bin/python3
"""Plots error and time against overlap for our aligner and the peer, from the scored CSVs.

  /usr/bin/python3 plot.py [--ours ours.csv] [--peer peer.csv] --out plot.png
                           [--sweep-out size_sweep.png]

Four panels over overlap r (truth.json's definition): rotation error, translation error at the
model's centroid (the one judged) and at its origin (log scales; the tolerances the rows were
judged with dashed), and time. Filled markers are successes, open markers failures;
non-overlapping pairs sit at r = 0 in the time panel (a red cross: a match wrongly reported).
With --sweep-out, rows of the size-sweep suite also get a figure of time against map extent.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_common  # noqa: E402
import size_sweep  # noqa: E402

STYLE = {"ours": ("tab:blue", "o"), "peer": ("tab:orange", "s")}
FLOOR = 1e-3  # log axes: exact zeros drawn at the floor
ERRORS = (("rot_err_deg", "rotation error (deg)"),
          ("centroid_err_m", "translation error at the model centroid (m)"),
          ("trans_err_m", "translation error at the model origin (m)"))


def scatter_run(axes, label, rows):
    sets = sorted({r["param_set"] for r in rows})
    for param_set in sets:
        subset = [r for r in rows if r["param_set"] == param_set]
        name = label if len(sets) == 1 else "%s/%s" % (label, param_set)
        color, marker = STYLE[label]
        for ok in (True, False):
            pts = [r for r in subset if r["overlapping"] and r["success"] == ok]
            kw = dict(marker=marker, s=36, label="%s %s" % (name, "success" if ok else "fail"))
            if ok:
                kw["color"] = color
            else:
                kw.update(facecolors="none", edgecolors=color)
            x = [r["overlap"] for r in pts]
            for ax, (key, _) in zip(axes, ERRORS):
                ax.scatter(x, [max(FLOOR, r[key]) for r in pts], **kw)
            axes[3].scatter(x, [r["time_s"] for r in pts], **kw)
        non = [r for r in subset if not r["overlapping"]]
        fa = [r for r in non if r["false_accept_nomatch"]]
        axes[3].scatter([0.0] * len(non), [r["time_s"] for r in non], marker=marker,
                        facecolors="none", edgecolors=color, s=36)
        if fa:
            axes[3].scatter([0.0] * len(fa), [r["time_s"] for r in fa], marker="x", color="red",
                            s=60, label="%s false accept (no-match pair)" % name)


def draw_tolerances(axes, rows):
    for tol in sorted({r["rot_tol_deg"] for r in rows if r["rot_tol_deg"] == r["rot_tol_deg"]}):
        axes[0].axhline(tol, ls="--", color="gray", lw=1)
    tols = sorted({r["trans_tol_m"] for r in rows if r["trans_tol_m"] == r["trans_tol_m"]})
    for i, tol in enumerate(tols):
        axes[1].axhline(tol, ls="--" if i == 0 else ":", color="gray", lw=1)
    tol_text = ", ".join("%g m" % t for t in tols)
    axes[0].set_title("rotation error (tolerance dashed)")
    axes[1].set_title("centroid translation error (judged; tolerances %s)" % tol_text)
    axes[2].set_title("translation error at the frame origin (not judged)")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--ours")
    p.add_argument("--peer")
    p.add_argument("--out", required=True)
    p.add_argument("--sweep-out", help="figure of time against map extent (size-sweep rows)")
    args = p.parse_args()
    runs = []
    if args.ours and os.path.exists(args.ours):
        runs.append(("ours", bench_common.read_rows(args.ours)))
    if args.peer and os.path.exists(args.peer):
        runs.append(("peer", bench_common.read_rows(args.peer)))
    if not runs:
        sys.exit("plot: no result CSV found")

    fig, grid = plt.subplots(2, 2, figsize=(14, 10))
    axes = grid.ravel()
    for label, rows in runs:
        scatter_run(axes, label, rows)
    draw_tolerances(axes, [r for _, rows in runs for r in rows])
    for ax, (_, ylabel) in zip(axes, ERRORS):
        ax.set(yscale="log", xlabel="overlap r", ylabel=ylabel)
    axes[3].set(yscale="log", xlabel="overlap r (0 = non-overlapping pair)", ylabel="time (s)",
                title="time per pair")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[3].legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("wrote", args.out)
    if args.sweep_out:
        ours = next((rows for label, rows in runs if label == "ours"), [])
        if size_sweep.plot_sweep(ours, args.sweep_out):
            print("wrote", args.sweep_out)


if __name__ == "__main__":
    main()
