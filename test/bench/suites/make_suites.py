#!/usr/bin/env python3
"""Writes public.json and smoke.json (the benchmark suites) from the table below.

Boxes were picked from each map's bounds (`atlas_bench_scenarios --info MAP`) and checked with
`atlas_bench_scenarios --suite public.json --dry-run`, which prints the overlap r of each pair.
Run it again after editing the table: /usr/bin/python3 make_suites.py
"""
import json
import os
import random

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
    with open(os.path.join(HERE, name + ".json"), "w") as f:
        json.dump(suite, f, indent=1)
        f.write("\n")


write("public", scenarios,
      "Public alignment suite: crops of the real maps in test/data, moved by known transforms; "
      "written by make_suites.py")
write("smoke", [s for s in scenarios if s["name"] in SMOKE],
      "Quick tuning subset of public.json (same scenarios, same seeds)")


def holdout(items, seed=2026):
    """The public crops (file pairs and no-match pairs left out) with fresh seeded moves, noise
    and dropout: a check that defaults tuned on public.json hold for poses they were not tuned
    on. Moves within the public suite's ranges: any yaw, roll and pitch up to 5 deg, x-y up to
    20 m, z up to 1 m, noise up to 2 cm, dropout up to 20 %."""
    rng = random.Random(seed)
    out = []
    for s in items:
        if s.get("kind") == "file_pair" or s.get("overlapping") is False:
            continue
        h = {k: v for k, v in s.items() if k not in ("noise_sigma", "dropout", "seed", "note")}
        h["name"] = s["name"] + "_h"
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
        h["tags"] = [t for t in s.get("tags", []) if t in ("outdoor",)] + ["holdout"]
        out.append(h)
    return out


write("holdout", holdout(scenarios),
      "Held-out poses: the public suite's overlapping crops with fresh seeded moves, noise and "
      "dropout (written by make_suites.py); not used for tuning")
print(len(scenarios), "public scenarios,", sum(1 for s in scenarios if s.get("overlapping") is False),
      "non-overlapping")
