#!/usr/bin/env bash
# Installs llctrack's build dependencies (Debian 12 packages) when missing,
# then configures and builds into ./build (Release). Safe to rerun.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config libeigen3-dev libopencv-dev libosmesa6-dev libglm-dev
          libcli11-dev nlohmann-json3-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
          libnanoflann-dev libyaml-cpp-dev libexpat1-dev ffmpeg parallel)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "bootstrap: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${LLCTRACK_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
