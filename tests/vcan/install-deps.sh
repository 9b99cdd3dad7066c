#!/usr/bin/env bash
# Install the Debian packages that tests/vcan/run-in-vm.sh and tests/vcan/smoke.sh need.
# Idempotent: packages already installed are skipped, and `apt-get update` runs only when
# something has to be installed. Must run as root (or under sudo).
set -euo pipefail

# package: what it provides
#   qemu-system-x86  qemu-system-x86_64 (the guest, TCG)
#   busybox-static   the static busybox for the initramfs
#   cpio             packs the initramfs
#   kmod             depmod (modules.dep for the unpacked kernel)
#   xz-utils, zstd   decompress .ko.xz / .ko.zst modules
#   can-utils        candump / cansend / canplayer (run inside the guest's chroot)
#   iproute2         ip link (creates vcan0 inside the chroot)
#   python3-can      python-can for Debian's /usr/bin/python3
PACKAGES=(qemu-system-x86 busybox-static cpio kmod xz-utils zstd can-utils iproute2 python3-can)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages already installed (${PACKAGES[*]})"
  exit 0
fi

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=(sudo); else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
# Other sessions may be running apt at the same time: wait for the dpkg lock instead of failing.
APT_OPTS=(-o DPkg::Lock::Timeout=900)
"${SUDO[@]}" apt-get "${APT_OPTS[@]}" update
DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get "${APT_OPTS[@]}" install -y --no-install-recommends "${missing[@]}"
