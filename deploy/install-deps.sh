#!/usr/bin/env bash
# Installs every Debian 12 package drc needs to build, test and run. Idempotent; run as root.
set -euo pipefail

if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi

packages=(
  build-essential cmake ninja-build pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libopencv-dev libspdlog-dev libsqlite3-dev sqlite3 libcli11-dev nlohmann-json3-dev
  libtorch-dev libopenblas0-pthread
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  prometheus-cpp-dev libncurses-dev libevdev-dev
  gnuplot-nox openssl libssl-dev clang-format
  clang libclang-rt-14-dev llvm
  libhdf5-dev python3-h5py python3-torch python3-numpy tmux
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${missing[@]}"
