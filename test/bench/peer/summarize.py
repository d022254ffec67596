#!/usr/bin/python3
"""Side-by-side summary (markdown) of our aligner and the peer from their scored result CSVs.

  /usr/bin/python3 summarize.py [--ours ours.csv] [--peer peer.csv] [--command CMD] > summary.md

The CSVs are scored by the harness (atlas_bench_align, atlas_bench_score); this only counts and
shows what they say. The rule's wording comes from the JSON written beside each CSV.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_common  # noqa: E402
import size_sweep  # noqa: E402


def verdict(r):
    if r is None:
        return "-"
    if r["success"]:
        return "ok"
    if r["false_accept_nomatch"]:
        return "FALSE ACCEPT"
    if r["false_accept_wrong_pose"]:
        return "WRONG POSE"
    if not r["overlapping"]:
        return "rejected"
    return "missed"


def cell(r):
    if r is None:
        return "-"
    if not r["overlapping"]:
        return "%s, %.1f s" % (verdict(r), r["time_s"])
    return "%s: %.2f deg, %.3f m (origin %.3f m), %.1f s" % (
        verdict(r), r["rot_err_deg"], r["centroid_err_m"], r["trans_err_m"], r["time_s"])


def key_values(text):
    """'a=1;b=2' (the stages and scores columns) -> {'a': 1.0, 'b': 2.0}."""
    out = {}
    for item in (text or "").split(";"):
        if "=" in item:
            k, v = item.split("=", 1)
            try:
                out[k] = float(v)
            except ValueError:
                pass
    return out


def rule_text(csv_path):
    """The scorer's wording of the rule, from PREFIX.json beside PREFIX.csv."""
    path = os.path.splitext(csv_path)[0] + ".json"
    try:
        with open(path) as f:
            return json.load(f).get("notes", "")
    except (OSError, ValueError):
        return ""


def print_time_by_map(name, rows):
    """How time grows with map size: per source map, medians over its pairs, by voxel count."""
    def median(values):
        return bench_common.percentile(values, 50)

    print("\n## Time against map size, %s\n" % name)
    print("Medians per source map over all its pairs (non-overlapping ones included).\n")
    print("| map | res | pairs | occupied voxels, scene + model | extent m | wall s | CPU s "
          "| yaw_search s |")
    print("|---|---|---|---|---|---|---|---|")
    by_map = {}
    for r in rows:
        by_map.setdefault(r["map"], []).append(r)
    table = []
    for map_name, group in by_map.items():
        voxels = median([r["occupied_voxels"] for r in group])
        yaw = median([key_values(r["stages"]).get("yaw_search", 0.0) for r in group])
        table.append((voxels, "| %s | %g m | %d | %.0f k | %.0f | %.2f | %.2f | %.2f |" % (
            map_name, group[0]["resolution"], len(group), voxels / 1000.0,
            median([r["extent_m"] for r in group]), median([r["time_s"] for r in group]),
            median([r["cpu_s"] for r in group]), yaw)))
    for _, line in sorted(table):
        print(line)


def ratio(peer, ours):
    return "%.1f x" % (peer / ours) if ours > 0 else "-"


def table_lines(peer_stats):
    """(label, function of a run's summary) for the main table."""
    lines = [
        ("success (overlapping pairs)", lambda s: "%d / %d" % (s["successes"], s["overlapping"])),
        ("success rate", lambda s: "%.3f" % s["success_rate"]),
        ("outdoor success (tag outdoor)",
         lambda s: "%d / %d" % (s["outdoor_successes"], s["outdoor"])),
        ("outdoor success rate", lambda s: "%.3f" % (
            s["outdoor_successes"] / s["outdoor"] if s["outdoor"] else 0.0)),
        ("pose right (whatever reported)", lambda s: "%d / %d" % (s["pose_ok"], s["overlapping"])),
        ("false accepts, no-match pairs",
         lambda s: "%d / %d" % (s["false_accept_nomatch"], s["non_overlapping"])),
        ("false accepts, wrong pose", lambda s: "%d" % s["false_accept_wrong_pose"]),
        ("correct rejects", lambda s: "%d / %d" % (s["correct_rejects"], s["non_overlapping"])),
        ("median time (s)", lambda s: "%.2f" % s["median_time_s"]),
        ("p90 time (s)", lambda s: "%.2f" % s["p90_time_s"]),
        ("max time (s)", lambda s: "%.2f" % s["max_time_s"]),
        ("total time (s)", lambda s: "%.0f" % s["total_time_s"]),
        ("total CPU time (s, all threads)", lambda s: "%.0f" % s["total_cpu_s"]),
        ("median rot. error of successes (deg)",
         lambda s: "%.3f" % s["median_rot_err_deg_success"]),
        ("median centroid transl. error of successes (m)",
         lambda s: "%.3f" % s["median_centroid_err_m_success"]),
        ("median origin transl. error of successes (m)",
         lambda s: "%.3f" % s["median_trans_err_m_success"]),
    ]
    if peer_stats:
        lines += [
            ("speed: peer median time / this median time",
             lambda s: ratio(peer_stats["median_time_s"], s["median_time_s"])),
            ("speed: peer total time / this total time",
             lambda s: ratio(peer_stats["total_time_s"], s["total_time_s"])),
        ]
    return lines


def print_main_table(stats, peer_stats):
    header = ["", *[name for name, _ in stats]]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for label, fn in table_lines(peer_stats):
        print("| " + " | ".join([label, *[fn(s) for _, s in stats]]) + " |")


def print_per_scenario(runs):
    print("\n## Per scenario\n")
    print("Rotation error, translation error at the model's centroid (judged) and at its origin, "
          "wall time.\n")
    names = list(dict.fromkeys(r["scenario"] for _, rows in runs for r in rows))
    by = [{r["scenario"]: r for r in rows} for _, rows in runs]
    print("| scenario | r | " + " | ".join(name for name, _ in runs) + " |")
    print("|---|---|" + "---|" * len(runs))
    for n in names:
        any_row = next(b[n] for b in by if n in b)
        r_text = "%.3f" % any_row["overlap"] if any_row["overlapping"] else "no match"
        print("| %s | %s | %s |" % (n, r_text, " | ".join(cell(b.get(n)) for b in by)))


def load_runs(args):
    runs, rules = [], []
    if args.ours and os.path.exists(args.ours):
        ours = bench_common.read_rows(args.ours)
        for param_set in dict.fromkeys(r["param_set"] for r in ours):
            runs.append(("ours (%s)" % param_set, [r for r in ours if r["param_set"] == param_set]))
        rules.append(rule_text(args.ours))
    if args.peer and os.path.exists(args.peer):
        runs.append(("peer (Open3D)", bench_common.read_rows(args.peer)))
        rules.append(rule_text(args.peer))
    return runs, next((r for r in rules if r), "")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--ours")
    p.add_argument("--peer")
    p.add_argument("--command", default="")
    args = p.parse_args()
    runs, rule = load_runs(args)
    if not runs:
        sys.exit("summarize: no result CSV found")

    print("# Alignment benchmark summary\n")
    if args.command:
        print("Command: `%s`\n" % args.command)
    if rule:
        print("Scoring (the harness's rule): %s.\n" % rule)
    print("The peer reports a match when its ICP fitness is at or above the threshold in its "
          "notes (Open3D has no no-match answer); pose_ok counts right poses whatever was "
          "reported. Outdoor: the pairs tagged outdoor (20 cm campus and college maps).\n")
    stats = [(name, bench_common.summarize(rows)) for name, rows in runs]
    peer_stats = next((s for name, s in stats if name.startswith("peer")), None)
    print_main_table(stats, peer_stats)
    print_per_scenario(runs)
    for name, rows in runs:
        if name.startswith("ours"):
            print_time_by_map(name, rows)
            size_sweep.print_sweep(name, rows)


if __name__ == "__main__":
    main()
