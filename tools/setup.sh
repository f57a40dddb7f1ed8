#!/usr/bin/env bash
# Installs every Debian 12 package that Berann's build, tests, demo and benchmarks need.
# Idempotent and non-interactive; run as root (or with sudo available). Says what it installs.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libglm-dev libegl-dev libgles-dev libegl-mesa0 libgles2 libgl1-mesa-dri
  libgeographiclib-dev nlohmann-json3-dev libcli11-dev libpng-dev
  libfreetype-dev fonts-dejavu-core
  libdraco-dev libosmium2-dev libprotozero-dev libbz2-dev libexpat1-dev zlib1g-dev liblz4-dev
  libproj-dev libcitygml-dev libglu1-mesa-dev libpolyclipping-dev libboost-dev libminizip-dev libcgal-dev
  libgpiod-dev gpiod libwayland-dev libgbm-dev libdrm-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev ffmpeg gpsd gpsd-clients
  wayland-protocols weston
  libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox can-utils clang-format
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
