#!/usr/bin/env bash
# Installs the Debian 12 packages platoon needs to build, test, benchmark, plot and fuzz.
set -euo pipefail
packages=(
  build-essential cmake ninja-build
  libeigen3-dev libboost-dev libnlopt-cxx-dev libcli11-dev nlohmann-json3-dev
  libtomlplusplus-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox python3-numpy python3-scipy
  pybind11-dev python3-dev python3-pytest python3-matplotlib
  libopenmpi-dev openmpi-bin
  libcmark-gfm-dev libcmark-gfm-extensions-dev chromium
  clang libclang-rt-14-dev
  libsundials-dev
  libcpp-httplib-dev
  python3-pandas python3-xarray python3-tqdm python3-nbclient python3-ipykernel
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The explorer's page (`platoon explore`): uPlot, embedded in the executable at build time, and
# puppeteer-core for its browser tests, at the versions of web/package-lock.json. Debian's npm
# only where no npm is installed (a newer node may be).
if ! command -v npm >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends npm
fi
(cd "$(dirname "$0")/../web" && npm ci --no-audit --no-fund)
