#!/usr/bin/env bash
# Installs what is missing, builds, runs the whole test suite through CTest, then builds the
# libFuzzer targets (preset `fuzz`: clang, ASan, UBSan, in ./build-fuzz) and fuzzes each for a
# short bounded time from the seed corpus (deploy/fuzz.sh). Arguments go to ctest.
#   ATLAS_TEST_FUZZ_SECONDS  seconds per fuzz target (default 20; 0 skips the fuzz build and runs)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fuzz_seconds="${ATLAS_TEST_FUZZ_SECONDS:-20}"
if [[ ! "$fuzz_seconds" =~ ^[0-9]+$ ]]; then
  echo "test.sh: ATLAS_TEST_FUZZ_SECONDS must be a whole number of seconds, not '$fuzz_seconds'" >&2
  exit 2
fi
# clang and its sanitizer runtimes are installed up front with the rest.
if ((fuzz_seconds > 0)); then export ATLAS_WITH_FUZZ_DEPS=1; fi
"$repo/deploy/install_deps.sh"
"$repo/deploy/build.sh" -DATLAS_BUILD_TESTS=ON
build_dir="${ATLAS_BUILD_DIR:-$repo/build}"
(cd "$build_dir" && ctest --output-on-failure -j "${ATLAS_TEST_JOBS:-2}" "$@")
if ((fuzz_seconds > 0)); then
  fuzz_start=$SECONDS
  # A crash, leak, UBSan report, slow input or memory blow-up fails the run (fuzz.sh exits 1).
  "$repo/deploy/fuzz.sh" "$fuzz_seconds"
  echo "test.sh: fuzz build and runs took $((SECONDS - fuzz_start)) s"
fi
