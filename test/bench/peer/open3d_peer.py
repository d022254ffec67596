#!/usr/bin/python3
"""The benchmark's peer: Open3D FPFH + RANSAC + point-to-plane ICP on the same scenarios.

  /usr/bin/python3 open3d_peer.py --scenarios DIR [--suite S.json] [--filter REGEX]
      [--voxel-factor 2.5] [--fitness 0.3] [--threads 2] [--out PREFIX]

Reads DIR/<scenario>/{scene.ply, model.ply, truth.json} (the occupied voxel centres written by
atlas_bench_scenarios, so no OctoMap reader is needed here) and writes its raw answers to
PREFIX.answers.jsonl, one JSON object per scenario (the format of
test/bench/harness/bench_scoring.h), line by line so an interrupted run keeps what it measured.
It does not judge them: `atlas_bench_score --scenarios DIR --answers PREFIX.answers.jsonl --out
PREFIX` scores them with the harness's one rule into the columns of atlas_bench_align
(deploy/bench_align.sh does it). Open3D has no "no match" answer: reported_match is ICP
fitness >= --fitness, as the notes say.
"""
import argparse
import json
import os
import re
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--scenarios", required=True, help="generated scenario directory")
    p.add_argument("--suite", help="suite JSON: picks and orders scenarios")
    p.add_argument("--filter", default=".*", help="regex on scenario names")
    p.add_argument("--voxel-factor", type=float, default=2.5,
                   help="down-sampling voxel = factor x map resolution")
    p.add_argument("--fitness", type=float, default=0.3,
                   help="ICP fitness at or above which the peer reports a match")
    p.add_argument("--ransac-iterations", type=int, default=100000)
    p.add_argument("--threads", type=int, default=2, help="OpenMP threads for Open3D")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="peer", help="output prefix (PREFIX.answers.jsonl)")
    return p.parse_args()


ARGS = parse_args()
os.environ["OMP_NUM_THREADS"] = str(ARGS.threads)  # before Open3D loads its OpenMP runtime

import numpy as np  # noqa: E402
import open3d as o3d  # noqa: E402

reg = o3d.pipelines.registration


def preprocess(pcd, voxel):
    down = pcd.voxel_down_sample(voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.0 * voxel, max_nn=30))
    fpfh = reg.compute_fpfh_feature(
        down, o3d.geometry.KDTreeSearchParamHybrid(radius=5.0 * voxel, max_nn=100))
    return down, fpfh


def align(scene, model, resolution):
    """Returns (T_scene_model, fitness, inlier_rmse, stages)."""
    voxel = ARGS.voxel_factor * resolution
    stages = []
    t0 = time.perf_counter()
    scene_down, scene_fpfh = preprocess(scene, voxel)
    model_down, model_fpfh = preprocess(model, voxel)
    stages.append(("preprocess", time.perf_counter() - t0))
    if len(scene_down.points) < 10 or len(model_down.points) < 10:
        return np.eye(4), 0.0, 0.0, stages, "too few points"
    t0 = time.perf_counter()
    distance = 1.5 * voxel
    ransac = reg.registration_ransac_based_on_feature_matching(
        model_down, scene_down, model_fpfh, scene_fpfh, True, distance,
        reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
         reg.CorrespondenceCheckerBasedOnDistance(distance)],
        reg.RANSACConvergenceCriteria(ARGS.ransac_iterations, 0.999))
    stages.append(("ransac", time.perf_counter() - t0))
    t0 = time.perf_counter()
    icp = reg.registration_icp(model_down, scene_down, voxel, ransac.transformation,
                               reg.TransformationEstimationPointToPlane(),
                               reg.ICPConvergenceCriteria(max_iteration=50))
    stages.append(("icp", time.perf_counter() - t0))
    return np.asarray(icp.transformation), icp.fitness, icp.inlier_rmse, stages, ""


def scenario_names():
    if ARGS.suite:
        with open(ARGS.suite) as f:
            names = [s["name"] for s in json.load(f)["scenarios"]]
    else:
        names = sorted(d for d in os.listdir(ARGS.scenarios)
                       if os.path.exists(os.path.join(ARGS.scenarios, d, "truth.json")))
    pattern = re.compile(ARGS.filter)
    return [n for n in names if pattern.search(n)]


def answer(name, notes):
    """Aligns one scenario and returns the raw answer (a dict of bench_scoring.h's format)."""
    d = os.path.join(ARGS.scenarios, name)
    with open(os.path.join(d, "truth.json")) as f:
        resolution = float(json.load(f)["resolution"])
    scene = o3d.io.read_point_cloud(os.path.join(d, "scene.ply"))
    model = o3d.io.read_point_cloud(os.path.join(d, "model.ply"))
    start = time.perf_counter()
    cpu_start = time.process_time()
    try:
        T_est, fitness, rmse, stages, reason = align(scene, model, resolution)
    except Exception as e:  # a failed peer run is an answer, not a crash
        T_est, fitness, rmse, stages, reason = np.eye(4), 0.0, 0.0, [], "exception: %s" % e
    seconds = time.perf_counter() - start
    cpu_seconds = time.process_time() - cpu_start
    reported = fitness >= ARGS.fitness
    if not reported and not reason:
        reason = "fitness %.3f below %.2f" % (fitness, ARGS.fitness)
    return {
        "runner": "peer", "param_set": "open3d", "method": "open3d_fpfh_ransac_icp",
        "scenario": name, "reported_match": bool(reported),
        "T_est": [float(v) for v in T_est.reshape(-1)], "time_s": seconds, "cpu_s": cpu_seconds,
        "stages": ";".join("%s=%.4g" % s for s in stages),
        "scores": "fitness=%.5g;inlier_rmse=%.5g" % (fitness, rmse), "reason": reason,
        "notes": notes,
    }


def main():
    if hasattr(o3d.utility, "random"):
        o3d.utility.random.seed(ARGS.seed)
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    notes = ("Open3D %s; reported_match = ICP fitness >= %.2f (Open3D has no no-match answer); "
             "voxel %.1f x resolution, FPFH radius 5 voxels, RANSAC mutual filter + edge/"
             "distance checkers, point-to-plane ICP" % (o3d.__version__, ARGS.fitness,
                                                        ARGS.voxel_factor))
    path = ARGS.out + ".answers.jsonl"
    print("%-34s %6s %7s %8s  %s" % ("scenario", "match", "time_s", "fitness", "stages"))
    with open(path, "w") as out:
        for name in scenario_names():
            a = answer(name, notes)
            out.write(json.dumps(a) + "\n")  # line by line: an interrupted run keeps its answers
            out.flush()
            print("%-34s %6s %7.2f %8s  [%s, cpu %.1f s] %s" % (
                name, "yes" if a["reported_match"] else "no", a["time_s"],
                a["scores"].split(";")[0].split("=")[1], a["stages"], a["cpu_s"], a["reason"]),
                flush=True)
    print("wrote %s (score it with atlas_bench_score)" % path)


if __name__ == "__main__":
    main()
