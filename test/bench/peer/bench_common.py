"""Shared by the benchmark's Python tools: reading the scored result CSVs.

The CSVs come from the harness (atlas_bench_align for ours, atlas_bench_score for the peer's
answers), which is the one place the success rule is written (test/bench/harness/bench_metrics.h):
the tools here only count and show what the CSV says. rot_tol_deg and trans_tol_m carry the
tolerances each row was judged with; trans_err_m is the error at the model frame's origin,
centroid_err_m the one at the model's occupied centroid (the one judged).
"""
import csv

import numpy as np

FLAGS = ("overlapping", "reported_match", "pose_ok", "success", "false_accept_nomatch",
         "false_accept_wrong_pose")
NUMBERS = ("resolution", "overlap", "noise_sigma", "dropout", "yaw_deg", "rot_err_deg",
           "trans_err_m", "t_err", "time_s", "cpu_s", "centroid_err_m", "rot_tol_deg",
           "trans_tol_m", "extent_m", "occupied_voxels")


def percentile(values, q):
    """Linear interpolation, numpy's default; 0 for no values (as bench_metrics.cc)."""
    return float(np.percentile(values, q)) if len(values) else 0.0


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for key in FLAGS:
            r[key] = r[key] == "1"
        for key in NUMBERS:
            r[key] = float(r[key]) if r.get(key) not in (None, "", "nan") else float("nan")
        r["tag_list"] = [t for t in (r.get("tags") or "").split(";") if t]
    return rows


def summarize(rows):
    """Counts and medians over scored rows (those atlas_bench_align prints, and more)."""
    over = [r for r in rows if r["overlapping"]]
    non = [r for r in rows if not r["overlapping"]]
    ok = [r for r in over if r["success"]]
    outdoor = [r for r in over if "outdoor" in r["tag_list"]]
    times = [r["time_s"] for r in rows]
    return {
        "scenarios": len(rows),
        "overlapping": len(over),
        "successes": len(ok),
        "success_rate": len(ok) / len(over) if over else 0.0,
        "pose_ok": sum(r["pose_ok"] for r in over),
        "non_overlapping": len(non),
        "correct_rejects": sum(not r["reported_match"] for r in non),
        "false_accept_nomatch": sum(r["false_accept_nomatch"] for r in non),
        "false_accept_wrong_pose": sum(r["false_accept_wrong_pose"] for r in over),
        "outdoor": len(outdoor),
        "outdoor_successes": sum(r["success"] for r in outdoor),
        "median_time_s": percentile(times, 50),
        "p90_time_s": percentile(times, 90),
        "max_time_s": max(times) if times else 0.0,
        "total_time_s": float(sum(times)),
        "total_cpu_s": float(sum(r["cpu_s"] for r in rows)),
        "median_rot_err_deg_success": percentile([r["rot_err_deg"] for r in ok], 50),
        "median_trans_err_m_success": percentile([r["trans_err_m"] for r in ok], 50),
        "median_centroid_err_m_success": percentile([r["centroid_err_m"] for r in ok], 50),
    }
