#!/usr/bin/env bash
# Installs the Debian 12 packages octoatlas needs to build, run and test.
# Only packages that are missing are installed, so a second run is quick.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache
  libgtest-dev libgmock-dev libbenchmark-dev
  liboctomap-dev octomap-tools libpcl-dev libeigen3-dev libboost-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libsqlite3-dev graphviz libgraphviz-dev zlib1g-dev libpng-dev
  libcli11-dev libspdlog-dev nlohmann-json3-dev libyaml-cpp-dev
  libssl-dev openssl libceres-dev
  libpq-dev postgresql
)
# Benchmarks also compare against Open3D (the peer) and plot results.
if [[ "${ATLAS_WITH_BENCH_DEPS:-0}" == "1" ]]; then
  packages+=(python3-open3d python3-matplotlib python3-numpy)
fi
# The libFuzzer targets (deploy/fuzz.sh) need clang and its sanitizer runtimes.
if [[ "${ATLAS_WITH_FUZZ_DEPS:-0}" == "1" ]]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
if [[ "$(id -u)" != "0" ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
