#!/usr/bin/env bash
# Builds the alignment benchmark harness (Release), generates a suite's scenarios, runs our
# aligner and the Open3D peer on them, scores both with the harness's one rule, and writes
# under ./out/bench/:
#   scenarios/<name>/...   the generated pairs with truth.json
#   ours.{csv,json,log}    atlas_bench_align results
#   peer.answers.jsonl     the peer's raw answers; peer.{csv,json} as scored by atlas_bench_score
#   summary.md             side-by-side summary           plot.png  error and time vs overlap
#   size_sweep.png         time against map extent (the size_sweep suite)
#
# usage: deploy/bench_align.sh [--suite public|smoke|holdout|size_sweep|fresh|PATH.json]
#                              [--seed N] [--method NAME] [--budget S] [--threads N]
#                              [--params SETS.json] [--filter REGEX] [--no-peer] [--no-ours]
#                              [--regenerate]
# --suite fresh --seed N runs test/bench/suites/fresh_N.json, written first by
# make_suites.py --fresh N (overlaps checked with atlas_bench_scenarios --dry-run) when missing.
# --suite size_sweep runs with --budget 600 unless given: its times are of the whole pipeline.
# Environment: ATLAS_BUILD_DIR (default <repo>/build), ATLAS_JOBS (default 2).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${ATLAS_BUILD_DIR:-$repo/build}"
jobs="${ATLAS_JOBS:-2}"
out="$PWD/out/bench"
cmdline="deploy/bench_align.sh $*"
suite="public" seed="" method="" budget="" threads="2" params="" filter=".*"
run_peer=1 run_ours=1 regenerate=0
while (($#)); do
  case "$1" in
    --suite) suite="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --method) method="$2"; shift 2 ;;
    --budget) budget="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --params) params="$2"; shift 2 ;;
    --filter) filter="$2"; shift 2 ;;
    --no-peer) run_peer=0; shift ;;
    --no-ours) run_ours=0; shift ;;
    --regenerate) regenerate=1; shift ;;
    -h|--help) sed -n '2,19p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "bench_align: unknown argument $1" >&2; exit 2 ;;
  esac
done
suites_dir="$repo/test/bench/suites"
case "$suite" in
  public|smoke|holdout|size_sweep) suite_file="$suites_dir/$suite.json" ;;
  fresh)
    [[ "$seed" =~ ^[0-9]+$ ]] || { echo "bench_align: --suite fresh needs --seed N" >&2; exit 2; }
    suite_file="$suites_dir/fresh_$seed.json" ;;
  *) suite_file="$(cd "$(dirname "$suite")" && pwd)/$(basename "$suite")" ;;
esac
# A pair cut short by the time budget would time the budget, not the map size.
[[ "$suite" == size_sweep && -z "$budget" ]] && budget=600
python=/usr/bin/python3
peer_dir="$repo/test/bench/peer"

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DATLAS_BUILD_TESTS=ON \
  -DATLAS_BUILD_BENCH=ON "${launcher[@]}" >/dev/null
targets=(atlas_bench_scenarios)
((run_ours)) && targets+=(atlas_bench_align)
((run_peer)) && targets+=(atlas_bench_score)
cmake --build "$build_dir" --target "${targets[@]}" -j "$jobs"
bin="$build_dir/test/bench/harness"

if [[ "$suite" == fresh && ! -f "$suite_file" ]]; then
  echo "== writing $suite_file"
  "$python" "$suites_dir/make_suites.py" --fresh "$seed" --check "$bin/atlas_bench_scenarios"
fi
[[ -f "$suite_file" ]] || { echo "bench_align: no suite $suite_file" >&2; exit 2; }

mkdir -p "$out"
scenarios="$out/scenarios"
# Scenarios are regenerated when the suite file is newer than the last generation (or asked).
# A --filter run generates just the scenarios it picks, every time.
stamp="$scenarios/.generated-$(basename "$suite_file" .json)"
if ((regenerate)) || [[ "$filter" != ".*" || ! -f "$stamp" || "$suite_file" -nt "$stamp" ]]; then
  echo "== generating $(basename "$suite_file") into $scenarios"
  "$bin/atlas_bench_scenarios" --suite "$suite_file" --out "$scenarios" --filter "$filter"
  # Fresh suites of different seeds share scenario names: writing one spoils the others.
  if [[ "$(basename "$suite_file")" == fresh_* ]]; then rm -f "$scenarios"/.generated-fresh_*; fi
  [[ "$filter" == ".*" ]] && touch "$stamp"
fi

if ((run_ours)); then
  echo "== ours"
  args=(--scenarios "$scenarios" --suite "$suite_file" --filter "$filter" --threads "$threads"
        --out "$out/ours")
  [[ -n "$method" ]] && args+=(--method "$method")
  [[ -n "$budget" ]] && args+=(--budget "$budget")
  [[ -n "$params" ]] && args+=(--params "$params")
  "$bin/atlas_bench_align" "${args[@]}" 2>&1 | tee "$out/ours.log"
fi
if ((run_peer)); then
  echo "== peer (Open3D)"
  "$python" "$peer_dir/open3d_peer.py" --scenarios "$scenarios" --suite "$suite_file" \
    --filter "$filter" --threads "$threads" --out "$out/peer" 2>&1 | tee "$out/peer.log"
  echo "== scoring the peer's answers"
  "$bin/atlas_bench_score" --scenarios "$scenarios" --answers "$out/peer.answers.jsonl" \
    --out "$out/peer" 2>&1 | tee -a "$out/peer.log"
fi

# Summary and plot from the results of this run (a skipped side is left out).
csvs=()
((run_ours)) && csvs+=(--ours "$out/ours.csv")
((run_peer)) && csvs+=(--peer "$out/peer.csv")
"$python" "$peer_dir/summarize.py" "${csvs[@]}" \
  --command "$cmdline" > "$out/summary.md"
"$python" "$peer_dir/plot.py" "${csvs[@]}" --out "$out/plot.png" \
  --sweep-out "$out/size_sweep.png"
echo "== wrote $out/summary.md and $out/plot.png"
sed -n '/^| /,/^$/p' "$out/summary.md" | head -22
