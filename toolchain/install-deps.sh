#!/usr/bin/env bash
# Installs the Debian packages for the cross builds (toolchain/*.cmake) and their QEMU runs.
# Idempotent: runs apt-get update/install only when a package is missing.
#   cortex-m4f.cmake, cortex-m7.cmake: gcc-arm-none-eabi, libnewlib-arm-none-eabi,
#                                      libstdc++-arm-none-eabi-newlib, qemu-system-arm
#   aarch64-linux-gnu.cmake:           g++-aarch64-linux-gnu, qemu-user
#   both (header-only Eigen, GoogleTest sources for cross builds): libeigen3-dev, libgtest-dev
set -euo pipefail

packages=(
  gcc-arm-none-eabi
  libnewlib-arm-none-eabi
  libstdc++-arm-none-eabi-newlib
  qemu-system-arm
  g++-aarch64-linux-gnu
  qemu-user
  libeigen3-dev
  libgtest-dev
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2
  exit 1
fi
"${as_root[@]}" apt-get update
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
