#!/usr/bin/env python3
"""Writes the benchmark suites: public.json, smoke.json, holdout.json and size_sweep.json from
the tables below, or a fresh seeded suite.

Boxes were picked from each map's bounds (`atlas_bench_scenarios --info MAP`) and checked with
`atlas_bench_scenarios --suite public.json --dry-run`, which prints the overlap r of each pair.
Run it again after editing the table: /usr/bin/python3 make_suites.py

  /usr/bin/python3 make_suites.py --fresh SEED [--check PATH/atlas_bench_scenarios]
writes only fresh_SEED.json: the public crops with fresh moves, noise, dropout and jittered
boxes drawn from SEED; with --check the overlaps are checked with --dry-run and the pairs out
of range drawn again.
"""
import argparse
import json
import os
import random
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

# Full-height z ranges per map (occupied bounds, padded), metres.
Z = {
    "fr_079.bt": (-0.5, 3.0),
    "geb079.bt": (-0.4, 2.9),
    "fr_078_tidyup.bt": (-1.1, 2.4),
    "freiburg1_360.bt": (-0.3, 4.3),
    "fr_campus.bt": (-8.5, 20.0),
    "new_college.bt": (7.5, 41.0),
}


# Known x-y bounds per map (atlas_bench_scenarios --info), metres: jittered boxes stay inside.
XY = {
    "fr_079.bt": (-9.75, -10.0, 33.95, 8.2),
    "geb079.bt": (-8.0, -7.52, 30.96, 7.44),
    "fr_078_tidyup.bt": (-10.45, -8.35, 2.35, 5.65),
    "freiburg1_360.bt": (-3.78, -4.74, 3.52, 3.16),
    "fr_campus.bt": (-69.8, -134.0, 222.8, 33.2),
    "new_college.bt": (-13.6, -22.8, 147.6, 227.0),
}


def box(map_name, x0, y0, x1, y1):
    z0, z1 = Z[map_name]
    return [x0, y0, z0, x1, y1, z1]


def crop(name, map_name, scene_xy, model_xy, xyz, rpy, noise=0.0, dropout=0.0, seed=1,
         tags=(), note="", overlapping=True, model_map=None):
    s = {
        "name": name,
        "map": map_name,
        "scene_box": box(map_name, *scene_xy),
        "model_box": box(model_map or map_name, *model_xy),
        "move": {"xyz": list(xyz), "rpy_deg": list(rpy)},
    }
    if model_map:
        s["model_map"] = model_map
    if noise:
        s["noise_sigma"] = noise
    if dropout:
        s["dropout"] = dropout
    if noise or dropout:
        s["seed"] = seed
    if not overlapping:
        s["overlapping"] = False
    if tags:
        s["tags"] = list(tags)
    if note:
        s["note"] = note
    return s


F79, G79, F78, F1, CAMPUS, NC = ("fr_079.bt", "geb079.bt", "fr_078_tidyup.bt",
                                 "freiburg1_360.bt", "fr_campus.bt", "new_college.bt")

scenarios = [
    {
        "name": "thesis_fr079_t1",
        "kind": "file_pair",
        "scene": "fr_079_t1/scene.ot",
        "model": "fr_079_t1/model.ot",
        "move": {"xyz": [12.0, 6.0, 0.5], "rpy_deg": [5.0, 5.0, 60.0]},
        "tags": ["thesis", "corridor"],
        "note": "the thesis's own pair (Table 8.1, last row): T_err 0.21 in 2.4 s there",
    },
    # fr_079 (5 cm): the corridor runs along x at y in [-2, 1]; rooms on both sides. Pairs along
    # it carry the 16.5 m repeat trap.
    crop("fr079_west", F79, (-9.5, -9, 4, 8), (0, -9, 14, 8), (5, 3, 0.2), (2, -1, 45),
         tags=["corridor"]),
    crop("fr079_mid_noisy", F79, (4, -9, 18, 8), (12, -9, 26, 8), (-8, 10, 0.3), (3, 3, 120),
         noise=0.01, seed=11, tags=["corridor", "noise"]),
    crop("fr079_east_high_overlap", F79, (16, -9, 34, 8), (22, -9, 34, 8), (15, -5, 0),
         (0, 0, -90), tags=["corridor"]),
    crop("fr079_corridor_strip", F79, (-9.5, -3, 12, 2), (6, -3, 28, 2), (3, 4, 0), (0, 0, 180),
         tags=["corridor", "repeat"], note="corridor strips only: the repeat is all there is"),
    crop("fr079_corridor_repeat", F79, (0, -9, 16.5, 8), (12, -9, 30, 8), (-16.5, 0, 0),
         (0, 0, 0), tags=["corridor", "repeat"],
         note="model moved back 16.5 m along the corridor with no rotation: the repeat and "
              "the identity are both traps"),
    crop("fr079_low_overlap_degraded", F79, (-9.5, -9, 10, 8), (5, -9, 24, 8), (2, -3, 0.1),
         (1, -2, 10), noise=0.02, dropout=0.2, seed=12, tags=["corridor", "repeat", "noise",
                                                               "dropout"]),
    crop("fr079_tilt_far", F79, (0, -9, 14, 8), (8, -9, 22, 8), (-12, 15, 1.0), (5, -5, 250),
         dropout=0.1, seed=13, tags=["corridor", "tilt", "dropout"]),
    crop("fr079_far_translation", F79, (8, -9, 24, 8), (17, -9, 34, 8), (-20, -6, 0.4),
         (-4, 3, 330), noise=0.005, seed=14, tags=["corridor", "tilt"]),
    # geb079 (8 cm): the same building, coarser.
    crop("geb079_west_noisy", G79, (-8, -8, 8, 8), (3, -8, 19, 8), (4, -6, 0.1), (0, 0, 75),
         noise=0.02, seed=21, tags=["corridor", "noise"]),
    crop("geb079_east_dropout", G79, (8, -8, 22, 8), (16, -8, 31, 8), (10, 2, -0.2), (4, 0, -150),
         dropout=0.15, seed=22, tags=["corridor", "dropout"]),
    crop("geb079_long_low_overlap", G79, (-8, -8, 14, 8), (8, -8, 31, 8), (20, -10, 0.5),
         (0, 3, 300), tags=["corridor", "repeat"]),
    crop("geb079_corridor_repeat", G79, (0, -3, 16, 2), (12, -3, 31, 2), (-16.5, 0, 0), (0, 0, 0),
         tags=["corridor", "repeat"]),
    crop("geb079_high_overlap", G79, (-8, -8, 12, 8), (-1, -8, 16, 8), (1, 1, 0), (-2, 2, 170),
         noise=0.01, dropout=0.05, seed=23, tags=["corridor"]),
    # fr_078_tidyup (5 cm): lab and kitchen.
    crop("fr078_west_east", F78, (-10.5, -8.4, -1, 5.7), (-5, -8.4, 2.4, 5.7), (1, 2, 0),
         (0, 0, 200), noise=0.01, seed=31),
    crop("fr078_south_north_tilt", F78, (-10.5, -8.4, 2.4, 0), (-10.5, -3, 2.4, 5.7),
         (2, -7, 0.4), (-3, 2, 33), dropout=0.1, seed=32, tags=["tilt", "dropout"]),
    crop("fr078_degraded", F78, (-10.5, -8.4, -3, 5.7), (-6, -8.4, 2.4, 5.7), (-3, 3, 0),
         (0, 0, -60), noise=0.02, dropout=0.2, seed=33, tags=["noise", "dropout"]),
    crop("fr078_high_overlap", F78, (-10.5, -8.4, 0, 5.7), (-10.5, -5, 2.4, 5.7), (6, 0, 0.2),
         (1, 1, 95), tags=[]),
    # freiburg1_360 (2 cm): one office room, dense.
    crop("fr1_360_x_split", F1, (-3.8, -4.5, 1, 3.2), (-1, -4.5, 3.4, 3.2), (1, 2, 0.1),
         (0, 0, 90), noise=0.005, seed=41, tags=["dense"]),
    crop("fr1_360_y_split_degraded", F1, (-3.8, -4.5, 3.4, 0.5), (-3.8, -1.5, 3.4, 3.2),
         (-2, 1, 0.3), (2, 2, 215), noise=0.01, dropout=0.1, seed=42,
         tags=["dense", "noise", "dropout"]),
    # fr_campus (20 cm, outdoor): buildings, trees, slopes.
    crop("campus_northwest", CAMPUS, (-70, -60, 0, 10), (-25, -60, 45, 10), (10, -20, 0.5),
         (0, 0, 135), noise=0.02, seed=51, tags=["outdoor", "noise"]),
    crop("campus_south_tilt", CAMPUS, (40, -135, 110, -60), (80, -135, 150, -60), (-15, 8, 1.0),
         (3, -4, -30), dropout=0.2, seed=52, tags=["outdoor", "tilt", "dropout"]),
    crop("campus_east", CAMPUS, (100, -100, 170, -30), (140, -100, 223, -30), (0, 20, 0),
         (0, 0, 270), noise=0.02, dropout=0.1, seed=53, tags=["outdoor", "noise", "dropout"]),
    crop("campus_north", CAMPUS, (-70, -10, 20, 34), (0, -10, 90, 34), (18, -12, 0), (0, 0, 15),
         tags=["outdoor"]),
    crop("campus_center_high_overlap", CAMPUS, (0, -70, 70, 0), (15, -70, 80, 0), (-5, 5, 0.3),
         (-2, 1, 60), tags=["outdoor"]),
    # new_college (20 cm, outdoor): quad, cloister corridor, garden.
    crop("nc_quad", NC, (-14, 150, 60, 227), (30, 150, 110, 227), (5, 5, 0.2), (0, 0, 100),
         tags=["outdoor"]),
    crop("nc_long_path", NC, (-14, -23, 60, 60), (-14, 30, 60, 110), (3, -15, 0), (2, 0, 45),
         noise=0.02, dropout=0.1, seed=61, tags=["outdoor", "noise", "dropout"]),
    crop("nc_garden_tilt", NC, (-14, 90, 60, 160), (-14, 130, 148, 200), (-10, 10, 0.5),
         (0, 3, 200), tags=["outdoor", "tilt"]),
    # Non-overlapping pairs: the right answer is "no match".
    crop("nomatch_fr079_repeat", F79, (0, -9, 8, 8), (16.5, -9, 24.5, 8), (3, 1, 0), (0, 0, 20),
         overlapping=False, tags=["nomatch", "corridor", "repeat"],
         note="disjoint crops exactly one corridor repeat (16.5 m) apart: look alike"),
    crop("nomatch_fr079_ends", F79, (-9.5, -9, 7, 8), (17.5, -9, 34, 8), (-4, 6, 0.2),
         (0, 0, 130), overlapping=False, tags=["nomatch", "corridor"]),
    crop("nomatch_geb079_ends", G79, (-8, -8, 6, 8), (14, -8, 31, 8), (2, 2, 0), (0, 2, -75),
         overlapping=False, tags=["nomatch", "corridor"]),
    crop("nomatch_fr078_halves", F78, (-10.5, -8.4, -5, 5.7), (-3, -8.4, 2.4, 5.7), (1, 1, 0),
         (0, 0, 45), overlapping=False, tags=["nomatch"]),
    crop("nomatch_fr079_vs_fr078", F79, (0, -9, 12, 8), (-10.5, -8.4, 2.4, 5.7), (0, 0, 0),
         (0, 0, 0), overlapping=False, model_map=F78, tags=["nomatch", "two_maps"]),
    crop("nomatch_campus_far", CAMPUS, (-70, -60, 0, 10), (100, -100, 170, -30), (5, 5, 0),
         (0, 0, 90), overlapping=False, tags=["nomatch", "outdoor"]),
    crop("nomatch_campus_vs_newcollege", CAMPUS, (0, -70, 70, 0), (-14, 150, 60, 227), (0, 0, 0),
         (0, 0, 0), overlapping=False, model_map=NC, tags=["nomatch", "outdoor", "two_maps"]),
]

SMOKE = ["fr079_west", "geb079_west_noisy", "fr078_west_east", "nomatch_fr079_repeat"]


def write(name, items, description):
    suite = {"name": name, "description": description, "data_dir": "../../data",
             "scenarios": items}
    path = os.path.join(HERE, name + ".json")
    with open(path, "w") as f:
        json.dump(suite, f, indent=1)
        f.write("\n")
    return path


def draw_move_and_degradation(rng, h):
    """A fresh move (any yaw, roll and pitch up to 5 deg, x-y up to 20 m, z up to 1 m) and a
    fresh noise (up to 2 cm) and dropout (up to 20 %) with their seed, into scenario h."""
    h["move"] = {"xyz": [round(rng.uniform(-20, 20), 2), round(rng.uniform(-20, 20), 2),
                         round(rng.uniform(-1, 1), 2)],
                 "rpy_deg": [round(rng.uniform(-5, 5), 1), round(rng.uniform(-5, 5), 1),
                             round(rng.uniform(0, 360), 1)]}
    noise = rng.choice([0.0, 0.0, 0.01, 0.02])
    dropout = rng.choice([0.0, 0.0, 0.1, 0.2])
    if noise:
        h["noise_sigma"] = noise
    if dropout:
        h["dropout"] = dropout
    if noise or dropout:
        h["seed"] = rng.randrange(1, 1000)


def holdout(items, seed=2026):
    """The public crops (file pairs and no-match pairs left out) with fresh seeded moves, noise
    and dropout: a check that defaults tuned on public.json hold for poses they were not tuned
    on. Moves within the public suite's ranges (draw_move_and_degradation)."""
    rng = random.Random(seed)
    out = []
    for s in items:
        if s.get("kind") == "file_pair" or s.get("overlapping") is False:
            continue
        h = {k: v for k, v in s.items() if k not in ("noise_sigma", "dropout", "seed", "note")}
        h["name"] = s["name"] + "_h"
        draw_move_and_degradation(rng, h)
        h["tags"] = [t for t in s.get("tags", []) if t in ("outdoor",)] + ["holdout"]
        out.append(h)
    return out


# --- Time against map size: pairs of two overlapping boxes of one side, on the outdoor maps.
SWEEP_SIDES = (10, 20, 40, 80, 150)
# (map, x-y centre of the pair, axis the model box is shifted along), dense parts of each map.
SWEEP_PLACES = ((CAMPUS, (67, -8), 0), (CAMPUS, (10, -62), 0), (NC, (15, 170), 1))


def sweep_pair(map_name, centre, axis, side, rng):
    """Scene and model boxes of `side` m, the model shifted by side/2 along `axis` (they share
    half a box), the pair moved to lie inside the map; a seeded move, no noise."""
    lo = list(XY[map_name][:2])
    hi = list(XY[map_name][2:])
    size = [side, side]
    size[axis] = 1.5 * side
    start = []
    for i in range(2):
        if size[i] > hi[i] - lo[i]:
            return None
        start.append(min(max(centre[i] - size[i] / 2, lo[i]), hi[i] - size[i]))
    scene = [start[0], start[1], start[0] + side, start[1] + side]
    model = list(scene)
    model[axis] += side / 2
    model[axis + 2] += side / 2
    return scene, model, sweep_move(rng)


def sweep_move(rng):
    return ([round(rng.uniform(-10, 10), 2), round(rng.uniform(-10, 10), 2),
             round(rng.uniform(-0.5, 0.5), 2)],
            [round(rng.uniform(-3, 3), 1), round(rng.uniform(-3, 3), 1),
             round(rng.uniform(0, 360), 1)])


def size_sweep(seed=300):
    rng = random.Random(seed)
    out = []
    for side in SWEEP_SIDES:
        for i, (map_name, centre, axis) in enumerate(SWEEP_PLACES):
            pair = sweep_pair(map_name, centre, axis, side, rng)
            if pair is None:
                continue
            scene, model, (xyz, rpy) = pair
            name = "sweep_%03dm_%s%d" % (side, "campus" if map_name == CAMPUS else "nc", i)
            out.append(crop(name, map_name, [round(v, 2) for v in scene],
                            [round(v, 2) for v in model], xyz, rpy,
                            tags=["size_sweep", "side_%dm" % side, "outdoor"]))
    # The largest pairs the maps allow: each map's whole x-y extent, as two boxes sharing about
    # half of the short side (fr_campus 293 x 110 m boxes, new_college 100 x 250 m boxes).
    x0, y0, x1, y1 = XY[CAMPUS]
    xyz, rpy = sweep_move(rng)
    out.append(crop("sweep_290m_campus", CAMPUS, (x0, y0, x1, y0 + 110), (x0, y1 - 110, x1, y1),
                    xyz, rpy, tags=["size_sweep", "side_290m", "outdoor"],
                    note="the whole map: 293 m along x, 110 m boxes along y"))
    x0, y0, x1, y1 = XY[NC]
    xyz, rpy = sweep_move(rng)
    out.append(crop("sweep_250m_nc", NC, (x0, y0, x0 + 100, y1), (x1 - 100, y0, x1, y1), xyz, rpy,
                    tags=["size_sweep", "side_250m", "outdoor"],
                    note="the whole map: 250 m along y, 100 m boxes along x"))
    return out


# --- Fresh seeded suites.
OVERLAP_RANGE = (0.08, 0.40)  # clean overlap r of the public suite's overlapping pairs
JITTER = 0.08  # each box edge moves by up to this share of the box's length on that axis


def jitter_box(b, map_name, rng):
    """Moves each x-y edge of box b by up to JITTER of its length, kept inside the map."""
    x0, y0, x1, y1 = XY[map_name]
    out = list(b)
    for lo_i, hi_i, lo, hi in ((0, 3, x0, x1), (1, 4, y0, y1)):
        j = JITTER * (b[hi_i] - b[lo_i])
        out[lo_i] = round(min(max(b[lo_i] + rng.uniform(-j, j), min(b[lo_i], lo)), hi - 1), 2)
        out[hi_i] = round(max(min(b[hi_i] + rng.uniform(-j, j), max(b[hi_i], hi)), lo + 1), 2)
    return out


def fresh_scenario(s, rng):
    """Public crop s with fresh boxes, move, noise and dropout."""
    h = {k: v for k, v in s.items() if k not in ("noise_sigma", "dropout", "seed", "note")}
    h["name"] = s["name"] + "_f"
    h["scene_box"] = jitter_box(s["scene_box"], s["map"], rng)
    h["model_box"] = jitter_box(s["model_box"], s.get("model_map", s["map"]), rng)
    draw_move_and_degradation(rng, h)
    keep = ("outdoor", "nomatch", "two_maps")
    h["tags"] = [t for t in s.get("tags", []) if t in keep] + ["fresh"]
    return h


def clean_overlaps(binary, items):
    """{name: clean overlap r, or None if refused} from atlas_bench_scenarios --dry-run."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", dir=HERE, delete=False) as f:
        json.dump({"name": "fresh_check", "data_dir": "../../data", "scenarios": items}, f)
    try:
        done = subprocess.run([binary, "--suite", f.name, "--dry-run"], capture_output=True,
                              text=True)
    finally:
        os.unlink(f.name)
    overlaps = {s["name"]: None for s in items}
    for line in done.stdout.splitlines():
        fields = line.split()
        if len(fields) >= 4 and fields[0] in overlaps:
            overlaps[fields[0]] = float(fields[3])
    if done.returncode != 0 and not any(v is not None for v in overlaps.values()):
        sys.exit("make_suites: %s --dry-run failed: %s" % (binary, done.stderr.strip()))
    return overlaps


def in_range(s, r):
    if r is None:
        return False
    if s.get("overlapping") is False:
        return r == 0.0
    return OVERLAP_RANGE[0] <= r <= OVERLAP_RANGE[1]


def fresh(items, seed, binary=None, rounds=20):
    """Every public crop (the thesis's file pair left out) with fresh seeded boxes and moves.
    With `binary`, pairs whose clean overlap falls outside OVERLAP_RANGE (or, for no-match
    pairs, whose boxes meet) are drawn again, up to `rounds` times."""
    rng = random.Random(seed)
    sources = [s for s in items if s.get("kind") != "file_pair"]
    out = [fresh_scenario(s, rng) for s in sources]
    if binary is None:
        return out
    overlaps = clean_overlaps(binary, out)
    for _ in range(rounds):
        bad = [i for i, s in enumerate(out) if not in_range(s, overlaps[s["name"]])]
        if not bad:
            break
        print("drawing again: %s" % ", ".join(out[i]["name"] for i in bad), file=sys.stderr)
        for i in bad:
            out[i] = fresh_scenario(sources[i], rng)
        overlaps.update(clean_overlaps(binary, [out[i] for i in bad]))  # only the redrawn
    bad = [s["name"] for s in out if not in_range(s, overlaps[s["name"]])]
    if bad:
        sys.exit("make_suites: after %d rounds still out of range: %s" % (rounds, ", ".join(bad)))
    r = [overlaps[s["name"]] for s in out if s.get("overlapping") is not False]
    print("clean overlaps of the overlapping pairs: %.3f - %.3f" % (min(r), max(r)),
          file=sys.stderr)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fresh", type=int, metavar="SEED", help="write only fresh_SEED.json")
    p.add_argument("--check", metavar="ATLAS_BENCH_SCENARIOS",
                   help="check the fresh suite's overlaps with this binary's --dry-run")
    args = p.parse_args()
    if args.fresh is not None:
        items = fresh(scenarios, args.fresh, args.check)
        path = write("fresh_%d" % args.fresh, items,
                     "Fresh seeded suite (seed %d): the public crops with jittered boxes and fresh "
                     "moves, noise and dropout, written by make_suites.py --fresh%s" % (
                         args.fresh, "" if args.check else "; overlaps not checked"))
        print("wrote %s: %d scenarios%s" % (path, len(items), "" if args.check else
                                            " (not checked: pass --check)"))
        return
    write("public", scenarios,
          "Public alignment suite: crops of the real maps in test/data, moved by known "
          "transforms; written by make_suites.py")
    write("smoke", [s for s in scenarios if s["name"] in SMOKE],
          "Quick tuning subset of public.json (same scenarios, same seeds)")
    write("holdout", holdout(scenarios),
          "Held-out poses: the public suite's overlapping crops with fresh seeded moves, noise "
          "and dropout (written by make_suites.py); not used for tuning")
    write("size_sweep", size_sweep(),
          "Time against map size: pairs of two overlapping square boxes of side 10-150 m cut "
          "from the outdoor maps, and the whole maps (290 and 250 m), seeded moves, no noise "
          "(written by make_suites.py)")
    print(len(scenarios), "public scenarios,",
          sum(1 for s in scenarios if s.get("overlapping") is False), "non-overlapping")


if __name__ == "__main__":
    main()
