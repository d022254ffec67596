#!/usr/bin/env bash
# Builds the libFuzzer targets (CMake preset `fuzz`: clang, ASan, UBSan, in ./build-fuzz) and
# fuzzes each for a fixed time, starting from seeds written from the real maps of test/data.
#   deploy/fuzz.sh [SECONDS_PER_TARGET [TARGET...]]    (default 60 s; targets: octree_decode
#   upload_header region_query config)
# An input that crashes, leaks, times out (> 10 s) or needs more than 2 GiB stops its target and
# is saved as build-fuzz/test/fuzz/artifacts/TARGET/{crash,leak,timeout,oom}-*; the end of that
# target's log is printed and the script exits 1 (after running the other targets). A failed
# build exits non-zero at once. Replay an input with: build-fuzz/test/fuzz/fuzz_TARGET FILE
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
all_targets=(octree_decode upload_header region_query config)
seconds="${1:-60}"
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then targets=("${all_targets[@]}"); fi
if [[ ! "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: SECONDS_PER_TARGET must be a positive whole number, not '$seconds'" >&2
  exit 2
fi
for target in "${targets[@]}"; do
  if [[ " ${all_targets[*]} " != *" $target "* ]]; then
    echo "fuzz.sh: no fuzz target '$target' (targets: ${all_targets[*]})" >&2
    exit 2
  fi
done

ATLAS_WITH_FUZZ_DEPS=1 "$repo/deploy/install_deps.sh"
cd "$repo"
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$repo}"
  # The preset keeps line tables for the sanitizer reports; with debug information ccache would
  # also hash the build directory, so no other checkout (a fresh CI clone) could reuse the
  # objects. Their only cost: the recorded compile directory may name another checkout.
  export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
fi
build_start=$SECONDS
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build --preset fuzz -j "${ATLAS_JOBS:-$(nproc)}"
echo "fuzz.sh: build took $((SECONDS - build_start)) s"

fuzz_dir="$repo/build-fuzz/test/fuzz"
"$fuzz_dir/atlas_fuzz_seeds" "$repo/test/data" "$repo/deploy/atlasd.example.yaml" \
  "$fuzz_dir/seeds" "$fuzz_dir/corpus"
failed=0
summary=()
for target in "${targets[@]}"; do
  mkdir -p "$fuzz_dir/artifacts/$target"
  log="$fuzz_dir/artifacts/$target/last_run.log"
  echo "fuzz.sh: $target for ${seconds} s"
  status=ok
  "$fuzz_dir/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$fuzz_dir/artifacts/$target/" \
    "$fuzz_dir/corpus/$target" "$fuzz_dir/seeds/$target" >"$log" 2>&1 || status=FAILED
  if [[ "$status" != ok ]]; then
    failed=1
    echo "fuzz.sh: $target FAILED; the end of $log:"
    tail -n 60 "$log"
  fi
  # libFuzzer's last status line ("#RUNS DONE cov: N ft: N corp: ...") and its final stats. The
  # status line may follow the target's own output on the same line, so it is matched anywhere.
  last=$(grep -oE '#[0-9]+[[:space:]]+(INITED|NEW|REDUCE|pulse|DONE) .*' "$log" | tail -1 || true)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  summary+=("$target: $status, runs ${runs:-?}, last: ${last:-none} (log: $log)")
done
printf '%s\n' "${summary[@]}"
exit "$failed"
