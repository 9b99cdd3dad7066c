#!/usr/bin/env bash
# Run a command against real SocketCAN (vcan0, vcan1) inside a QEMU guest.
#
#   tests/vcan/run-in-vm.sh [options] -- CMD [ARGS...]
#
# The guest boots Debian's own kernel (downloaded with apt-get, cached) with a tiny busybox
# initramfs that loads the virtio/9p/CAN modules, mounts the host's root filesystem read-only
# over 9p, mounts a writable host directory (--out) over a second 9p export at the same path,
# creates vcan0/vcan1 and chroots into the host root. CMD then runs there with the caller's
# working directory (same path), so host binaries (the project's build, can-utils,
# /usr/bin/python3 with python3-can) run against a real SocketCAN stack.
#
# CMD: one argument is a shell command line (run by bash -c); several arguments are run as
# an argv as given. CMD's stdout and stderr are pipes in the guest, written to files in a
# third 9p export and streamed to the caller's stdout and stderr (no kernel noise: the kernel
# console is a separate serial port); this script exits with CMD's exit status.
#
# Options:
#   --cache DIR      kernel/initramfs cache (default $WHEELLOAD_VM_CACHE or <repo>/build/vm-cache)
#   --timeout SEC    kill the VM after SEC seconds, exit 124 (default 600)
#   --out DIR        writable host directory, mounted read-write at the same path in the guest
#                    and exported to CMD as $WHEELLOAD_VM_OUT (default: a fresh mktemp dir,
#                    removed afterwards if empty, else its path is printed)
#   --env NAME[=VAL] pass an environment variable to CMD (repeatable). PATH, HOME, LANG, LC_*,
#                    TZ, PYTHON*, WHEELLOAD_*, GTEST_*, CTEST_* are passed through anyway.
#   --classic-can    give vcan0/vcan1 MTU 16 (classic CAN only) instead of 72 (CAN FD capable,
#                    set explicitly with `ip link set vcanN mtu 72`; classic frames work on it too)
#   --mem MB         guest memory (default 1024)      --smp N   guest CPUs (default 1)
#   --keep           keep the per-run folder (console log, generated scripts)
#   --quiet          no progress messages on stderr
# Environment: WHEELLOAD_VM_KERNEL=<ver> pins the kernel (e.g. 6.1.0-58-amd64);
#   WHEELLOAD_VM_DEBUG=1 prints the guest console log at the end and implies --keep.
#
# Exit status: CMD's status; 124 on timeout; 125 when the VM ended without reporting one
# (kernel panic, init failure: the console log tail is printed); 2 on usage or setup errors.
set -Eeuo pipefail

PROG=run-in-vm
# Unexpected failures under set -e name the command (status 2 is die(), already explained).
trap 'st=$?; [ $st -eq 2 ] || echo "$PROG: internal error: \"$BASH_COMMAND\" failed (status $st) at line $LINENO" >&2' ERR
SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$SCRIPT_DIR/../.." && pwd)

CACHE=${WHEELLOAD_VM_CACHE:-$REPO_ROOT/build/vm-cache}
TIMEOUT=600
OUT=
MEM=${WHEELLOAD_VM_MEM:-1024}
SMP=${WHEELLOAD_VM_SMP:-1}
CAN_MTU=72
NCAN=2
KEEP=0
QUIET=0
DEBUG=${WHEELLOAD_VM_DEBUG:-0}
EXTRA_ENV=()

# Modules the guest needs (resolved with their dependencies from modules.dep). Built-in ones
# are skipped. OPTIONAL_MODULES are included when the kernel has them.
REQUIRED_MODULES=(virtio virtio_ring virtio_pci_legacy_dev virtio_pci_modern_dev virtio_pci
  9pnet 9pnet_virtio fscache netfs 9p can can_raw can_dev vcan)
OPTIONAL_MODULES=(can_bcm can_gw can_isotp can_j1939 virtio_rng)
# Bump when the initramfs layout changes (the init script's text is hashed as well).
INITRD_FORMAT=2

msg() { [ "$QUIET" = 1 ] || echo "$PROG: $*" >&2; }
die() { echo "$PROG: error: $*" >&2; exit 2; }
usage() { # the comment block at the top of this file
  awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"
  exit "${1:-2}"
}

while [ $# -gt 0 ]; do
  case $1 in
    --cache) CACHE=${2:?--cache needs a directory}; shift 2 ;;
    --cache=*) CACHE=${1#*=}; shift ;;
    --timeout) TIMEOUT=${2:?--timeout needs seconds}; shift 2 ;;
    --timeout=*) TIMEOUT=${1#*=}; shift ;;
    --out) OUT=${2:?--out needs a directory}; shift 2 ;;
    --out=*) OUT=${1#*=}; shift ;;
    --env) EXTRA_ENV+=("${2:?--env needs NAME or NAME=VALUE}"); shift 2 ;;
    --env=*) EXTRA_ENV+=("${1#*=}"); shift ;;
    --mem) MEM=${2:?}; shift 2 ;;
    --smp) SMP=${2:?}; shift 2 ;;
    --classic-can) CAN_MTU=16; shift ;;
    --keep) KEEP=1; shift ;;
    --quiet|-q) QUIET=1; shift ;;
    -h|--help) usage 0 ;;
    --) shift; break ;;
    *) echo "$PROG: unknown option '$1' (the command goes after --; see --help)" >&2; exit 2 ;;
  esac
done
[ $# -gt 0 ] || { echo "$PROG: no command given (usage: $0 [options] -- CMD [ARGS...]; see --help)" >&2; exit 2; }
[[ $TIMEOUT =~ ^[0-9]+$ ]] && [ "$TIMEOUT" -gt 0 ] || die "--timeout must be a positive integer"
[[ $MEM =~ ^[0-9]+$ ]] || die "--mem must be an integer (MB)"
[[ $SMP =~ ^[0-9]+$ ]] || die "--smp must be an integer"
[ "$DEBUG" = 1 ] && KEEP=1

# ---------------------------------------------------------------------------------------------
# Host tools
need_cmd() { # need_cmd CMD PACKAGE
  command -v "$1" >/dev/null 2>&1 || [ -x "/usr/sbin/$1" ] || [ -x "/sbin/$1" ] ||
    die "'$1' not found: install the Debian package '$2' (tests/vcan/install-deps.sh does)"
}
sbin_cmd() { command -v "$1" 2>/dev/null || { [ -x "/usr/sbin/$1" ] && echo "/usr/sbin/$1"; } || echo "/sbin/$1"; }

need_cmd qemu-system-x86_64 qemu-system-x86
need_cmd timeout coreutils
need_cmd flock util-linux
need_cmd gzip gzip
BUSYBOX=/bin/busybox
[ -x "$BUSYBOX" ] || die "$BUSYBOX not found: install the Debian package 'busybox-static'"
if ldd "$BUSYBOX" >/dev/null 2>&1; then
  die "$BUSYBOX is dynamically linked: install the Debian package 'busybox-static'"
fi

# ---------------------------------------------------------------------------------------------
# The guest's /init (busybox sh). Static text: everything per run comes from the per-run host
# folder exported read-write as 9p tag wlctl (vm.conf, cmd.sh in; stdout, stderr out) and the
# token on the kernel command line.
read -r -d '' INIT_SCRIPT <<'INIT_EOF' || true
#!/bin/busybox sh
# /init of the wheelload vcan test VM (generated by tests/vcan/run-in-vm.sh).
export PATH=/bin
mount -t devtmpfs devtmpfs /dev 2>/dev/null
exec </dev/console >/dev/console 2>&1
mount -t proc proc /proc
mount -t sysfs sysfs /sys

TOKEN=none
for a in $(cat /proc/cmdline); do
  case $a in
    wl.token=*) TOKEN=${a#wl.token=} ;;
  esac
done

say() { echo "wl-init: $*"; }
fail() {
  say "FATAL: $*"
  echo "WHEELLOAD-VM-FAIL $TOKEN"
  sync
  poweroff -f
  sleep 10
  exit 1
}

while read -r m; do
  [ -n "$m" ] || continue
  insmod "/modules/$m" || fail "insmod $m"
done < /modules/order

R=/host
mount9p() { # mount9p TAG DIR OPTIONS: the virtio device may appear a moment after insmod
  i=0
  until mount -t 9p -o "trans=virtio,version=9p2000.L,$3" "$1" "$2"; do
    i=$((i + 1))
    [ $i -lt 20 ] || return 1
    sleep 0.1
  done
}
mkdir -p /ctl
mount9p wlctl /ctl "rw,msize=262144" || fail "cannot mount the run folder (9p tag wlctl)"
# cache=loose: the host root is read-only for the guest; caching halves python's start-up time.
mount9p hostroot $R "ro,msize=262144,cache=loose" || fail "cannot mount the host root (9p tag hostroot)"
[ -f /ctl/vm.conf ] && [ -f /ctl/cmd.sh ] || fail "run folder: no vm.conf / cmd.sh"
. /ctl/vm.conf

# A view of the host root that the tmpfs mounts below do not hide.
mkdir -p /hostview && mount -o bind $R /hostview || fail "bind mount of the host root"

mount -t proc proc $R/proc || fail "proc"
mount -t sysfs sysfs $R/sys || fail "sysfs"
mount -t devtmpfs devtmpfs $R/dev || fail "devtmpfs"
mkdir -p $R/dev/pts $R/dev/shm
ln -s /proc/self/fd $R/dev/fd
ln -s /proc/self/fd/0 $R/dev/stdin
ln -s /proc/self/fd/1 $R/dev/stdout
ln -s /proc/self/fd/2 $R/dev/stderr
mount -t devpts devpts $R/dev/pts
mount -t tmpfs -o mode=1777 tmpfs $R/dev/shm
mount -t tmpfs -o mode=1777 tmpfs $R/tmp || fail "tmpfs /tmp"
mount -t tmpfs -o mode=1777 tmpfs $R/var/tmp
mount -t tmpfs -o mode=0755 tmpfs $R/run

# The repository and the caller's cwd below one of those tmpfs mounts (a CI clone in /tmp, say):
# show the host's folders there again.
for d in "$WL_ROOT" "$WL_CWD"; do
  case $d in
    /tmp/*|/var/tmp/*|/run/*|/dev/shm/*)
      mountpoint -q "$R$d" 2>/dev/null && continue
      mkdir -p "$R$d" && mount -o bind "/hostview$d" "$R$d" || fail "bind $d" ;;
  esac
done
# The writable export at the same path as on the host.
mkdir -p "$R$WL_OUT" 2>/dev/null
mount9p wlout "$R$WL_OUT" "rw,msize=262144" || fail "cannot mount the writable export at $WL_OUT"

ip link set lo up
i=0
while [ $i -lt "$WL_NCAN" ]; do
  ip link add dev vcan$i type vcan || fail "ip link add vcan$i"
  # MTU 72 (CANFD_MTU): CAN FD and classic frames; 16 (CAN_MTU): classic only. Set either way,
  # so that no test depends on vcan's default.
  ip link set vcan$i mtu "${WL_CAN_MTU:-72}" || fail "mtu ${WL_CAN_MTU:-72} on vcan$i"
  ip link set vcan$i up || fail "ip link set vcan$i up"
  i=$((i + 1))
done

mkdir -p $R/tmp/.wheelload-vm && cp /ctl/cmd.sh $R/tmp/.wheelload-vm/cmd.sh || fail "copy cmd.sh"

# CMD's stdout/stderr: pipes (as under ctest), copied by cat to files the host is following.
mkfifo /wl.out /wl.err
cat /wl.out >> /ctl/stdout & C1=$!
cat /wl.err >> /ctl/stderr & C2=$!
say "running command"
# setsid: CMD gets its own process group, so that what it leaves running can be stopped.
setsid env -i chroot $R /bin/sh /tmp/.wheelload-vm/cmd.sh </dev/null >/wl.out 2>/wl.err &
P=$!
wait $P
rc=$?
if kill -TERM -$P 2>/dev/null; then
  say "stopping processes left running by the command"
  sleep 0.5
  kill -KILL -$P 2>/dev/null
fi
# The copies end when the last writer is gone; something that escaped the process group
# (setsid, a daemon) may still hold the pipes: give it 3 s, then stop every process left.
n=0
while { kill -0 $C1 || kill -0 $C2; } 2>/dev/null && [ $n -lt 30 ]; do sleep 0.1; n=$((n + 1)); done
if { kill -0 $C1 || kill -0 $C2; } 2>/dev/null; then
  say "stopping processes that left the command's process group"
  kill -KILL -1 2>/dev/null
fi
wait
sync
umount "$R$WL_OUT" 2>/dev/null
umount /ctl 2>/dev/null
echo "WHEELLOAD-VM-EXIT $TOKEN $rc"
poweroff -f
sleep 10
INIT_EOF

# ---------------------------------------------------------------------------------------------
# Kernel + initramfs, cached per kernel version
cached_versions() { # kernel versions with a folder in the cache, oldest first
  { ls -d "$CACHE"/*-amd64 2>/dev/null || true; } | sed 's|.*/||' | sort -V
}

resolve_kernel_version() {
  if [ -n "${WHEELLOAD_VM_KERNEL:-}" ]; then echo "$WHEELLOAD_VM_KERNEL"; return; fi
  local v
  v=$(apt-cache depends linux-image-amd64 2>/dev/null |
      sed -n 's/^[ |]*Depends: linux-image-\([0-9][^ ]*-amd64\)$/\1/p' | sed -n 1p) || true
  if [ -n "$v" ]; then echo "$v"; return; fi
  # apt lists missing or stale: fall back to the newest kernel already in the cache.
  v=$(cached_versions | tail -n1)
  if [ -n "$v" ] && [ -f "$CACHE/$v/vmlinuz" ]; then
    echo "$PROG: warning: apt-cache does not know linux-image-amd64; using cached kernel $v" >&2
    echo "$v"; return
  fi
  die "cannot resolve the kernel version from 'apt-cache depends linux-image-amd64': run 'apt-get update' (tests/vcan/install-deps.sh) or set WHEELLOAD_VM_KERNEL"
}

initrd_key() {
  { echo "format $INITRD_FORMAT"; echo "kernel $1"; echo "required ${REQUIRED_MODULES[*]}"
    echo "optional ${OPTIONAL_MODULES[*]}"; "$BUSYBOX" 2>&1 | sed -n 1p; printf '%s\n' "$INIT_SCRIPT"
  } | sha256sum | cut -d' ' -f1
}

# build_kernel VER KDIR: download, unpack, depmod, build the initramfs into KDIR.
cached_deb() { { ls "$CACHE"/linux-image-"${1}"_*.deb 2>/dev/null || true; } | sort -V | tail -n1; }

fetch_deb() { # fetch_deb VER: apt-get download into the cache; non-zero on failure
  local ver=$1 dl deb
  need_cmd apt-get apt
  msg "downloading linux-image-$ver"
  dl=$(mktemp -d "$CACHE/download.XXXXXX")
  # apt's download sandbox user (_apt) must be able to write there.
  [ "$(id -u)" -ne 0 ] || chmod 0777 "$dl"
  if (cd "$dl" && apt-get download "linux-image-$ver" >&2); then
    deb=$(ls "$dl"/linux-image-"${ver}"_*.deb | sed -n 1p)
    mv "$deb" "$CACHE/"
    rm -rf "$dl"
    return 0
  fi
  rm -rf "$dl"
  return 1
}

build_kernel() {
  local ver=$1 kdir=$2 deb scratch
  need_cmd dpkg dpkg
  need_cmd cpio cpio
  need_cmd depmod kmod
  deb=$(cached_deb "$ver")
  [ -n "$deb" ] || die "no linux-image-${ver}_*.deb in $CACHE"
  msg "building kernel + initramfs for $ver (once; cached in $kdir)"
  scratch=$(mktemp -d "$CACHE/scratch.XXXXXX")
  SCRATCH=$scratch   # removed by cleanup() if the build fails half-way
  dpkg -x "$deb" "$scratch/root"
  local moddir=$scratch/root/lib/modules/$ver
  [ -d "$moddir" ] || die "$deb has no lib/modules/$ver"
  [ -f "$scratch/root/boot/vmlinuz-$ver" ] || die "$deb has no boot/vmlinuz-$ver"
  "$(sbin_cmd depmod)" -b "$scratch/root" "$ver"

  # modules.dep: "kernel/x/y.ko[.xz|.zst|.gz]: dep1 dep2". Map module name -> path and deps.
  declare -A path deps builtin seen
  local line file rest name d
  while IFS= read -r line; do
    file=${line%%:*}; rest=${line#*:}
    name=${file##*/}; name=${name%%.ko*}; name=${name//-/_}
    path[$name]=$file; deps[$name]=$rest
  done < "$moddir/modules.dep"
  if [ -f "$moddir/modules.builtin" ]; then
    while IFS= read -r file; do
      name=${file##*/}; name=${name%%.ko*}; builtin[${name//-/_}]=1
    done < "$moddir/modules.builtin"
  fi
  local order=()
  visit() { # depth-first: dependencies before the module
    local n=$1 dn d
    [ -z "${seen[$n]:-}" ] || return 0
    seen[$n]=1
    for d in ${deps[$n]}; do
      dn=${d##*/}; dn=${dn%%.ko*}; visit "${dn//-/_}"
    done
    order+=("$n")
  }
  for name in "${REQUIRED_MODULES[@]}" "${OPTIONAL_MODULES[@]}"; do
    name=${name//-/_}
    if [ -n "${path[$name]:-}" ]; then visit "$name"
    elif [ -n "${builtin[$name]:-}" ]; then :
    else
      case " ${OPTIONAL_MODULES[*]} " in
        *" $name "*) msg "note: kernel $ver has no module $name (optional, skipped)" ;;
        *) die "kernel $ver has module $name neither as a module nor built in" ;;
      esac
    fi
  done

  local ir=$scratch/initramfs
  mkdir -p "$ir"/{bin,dev,proc,sys,host,modules}
  cp "$BUSYBOX" "$ir/bin/busybox"
  local a
  for a in $("$BUSYBOX" --list); do [ "$a" = busybox ] || ln -s busybox "$ir/bin/$a"; done
  [ "$(id -u)" -ne 0 ] || mknod "$ir/dev/console" c 5 1
  : > "$ir/modules/order"
  local i=0 src dst
  for name in "${order[@]}"; do
    src=$moddir/${path[$name]}
    dst=$(printf '%02d-%s.ko' "$i" "$name")
    case $src in
      *.ko) cp "$src" "$ir/modules/$dst" ;;
      *.ko.xz) need_cmd xz xz-utils; xz -dc "$src" > "$ir/modules/$dst" ;;
      *.ko.zst) need_cmd zstd zstd; zstd -qdc "$src" > "$ir/modules/$dst" ;;
      *.ko.gz) gzip -dc "$src" > "$ir/modules/$dst" ;;
      *) die "unknown module format: $src" ;;
    esac
    echo "$dst" >> "$ir/modules/order"
    i=$((i + 1))
  done
  printf '%s\n' "$INIT_SCRIPT" > "$ir/init"
  chmod 0755 "$ir/init"

  local tmpk
  tmpk=$(mktemp -d "$CACHE/new.XXXXXX")
  chmod 0755 "$tmpk"
  (cd "$ir" && find . | LC_ALL=C sort | cpio -o -H newc --quiet | gzip -9n) > "$tmpk/initrd.gz"
  cp "$scratch/root/boot/vmlinuz-$ver" "$tmpk/vmlinuz"
  printf '%s\n' "${order[@]}" > "$tmpk/modules.txt"
  initrd_key "$ver" > "$tmpk/key"
  rm -rf "$kdir"
  mv "$tmpk" "$kdir"
  rm -rf "$scratch"; SCRATCH=
  msg "initramfs: ${#order[@]} modules ($(tr '\n' ' ' < "$kdir/modules.txt")), $(du -k "$kdir/initrd.gz" | cut -f1) KiB"
}

ensure_kernel() { # sets VMLINUZ, INITRD, KVER
  mkdir -p "$CACHE"
  CACHE=$(cd "$CACHE" && pwd -P)
  KVER=$(resolve_kernel_version)
  local kdir=$CACHE/$KVER key
  key=$(initrd_key "$KVER")
  if ! { [ -f "$kdir/vmlinuz" ] && [ -f "$kdir/initrd.gz" ] && [ "$(cat "$kdir/key" 2>/dev/null)" = "$key" ]; }; then
    exec 9> "$CACHE/.lock"
    flock -w 1200 9 || die "timed out waiting for the cache lock $CACHE/.lock"
    if ! { [ -f "$kdir/vmlinuz" ] && [ "$(cat "$kdir/key" 2>/dev/null)" = "$key" ]; }; then
      if [ -z "$(cached_deb "$KVER")" ] && ! fetch_deb "$KVER"; then
        # The mirror may have dropped that version (stale apt lists): use another cached kernel.
        local v alt=
        for v in $(cached_versions | sort -rV); do
          if [ -f "$CACHE/$v/vmlinuz" ] && [ "$(cat "$CACHE/$v/key" 2>/dev/null)" = "$(initrd_key "$v")" ]; then
            alt=$v; break
          fi
        done
        [ -n "$alt" ] || die "apt-get download linux-image-$KVER failed (run apt-get update?) and no other kernel is cached in $CACHE"
        echo "$PROG: warning: cannot download linux-image-$KVER; using the cached kernel $alt" >&2
        KVER=$alt kdir=$CACHE/$alt
      else
        build_kernel "$KVER" "$kdir"
      fi
    else
      msg "kernel $KVER (built by a concurrent run)"
    fi
    exec 9>&-
  else
    msg "kernel $KVER (cached)"
  fi
  VMLINUZ=$kdir/vmlinuz
  INITRD=$kdir/initrd.gz
}

# ---------------------------------------------------------------------------------------------
sq() { local s=${1//\'/\'\\\'\'}; printf "'%s'" "$s"; }  # quote for sh
qemu_opt() { printf '%s' "${1//,/,,}"; }               # escape commas in a QEMU option value

CTL='' QPID='' T1='' T2='' SCRATCH=''
cleanup() {
  local rc=$?
  trap - EXIT INT TERM HUP
  if [ -n "$QPID" ] && kill -0 "$QPID" 2>/dev/null; then
    kill -TERM "$QPID" 2>/dev/null || true     # timeout(1) passes it on to qemu
    for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$QPID" 2>/dev/null || break; sleep 0.3; done
    pkill -KILL -P "$QPID" 2>/dev/null || true
    kill -KILL "$QPID" 2>/dev/null || true
  fi
  for p in $T1 $T2; do kill "$p" 2>/dev/null || true; done
  [ -z "$SCRATCH" ] || rm -rf "$SCRATCH"
  if [ "${OUT_IS_TEMP:-0}" = 1 ] && ! rmdir "$OUT" 2>/dev/null; then
    echo "$PROG: the command's files are in $OUT" >&2
  fi
  if [ -n "$CTL" ]; then
    if [ "$KEEP" = 1 ]; then echo "$PROG: run folder kept: $CTL" >&2; else rm -rf "$CTL"; fi
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'echo "$PROG: interrupted, stopping the VM" >&2; exit 130' INT
trap 'echo "$PROG: terminated, stopping the VM" >&2; exit 143' TERM HUP

ensure_kernel

OUT_IS_TEMP=0
if [ -z "$OUT" ]; then
  OUT=$(mktemp -d "${TMPDIR:-/tmp}/wheelload-vm-out.XXXXXX")
  OUT_IS_TEMP=1   # removed at the end if the command left nothing in it
fi
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd -P)
[ "$OUT" != / ] || die "--out must not be /"
CWD=$PWD
case $OUT$CWD in *$'\n'*) die "paths with newlines are not supported" ;; esac

CTL=$(mktemp -d /tmp/wheelload-vm.XXXXXX)
TOKEN=$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')

{
  printf 'WL_CWD=%s\n' "$(sq "$CWD")"
  printf 'WL_ROOT=%s\n' "$(sq "$REPO_ROOT")"
  printf 'WL_OUT=%s\n' "$(sq "$OUT")"
  printf 'WL_NCAN=%s\nWL_CAN_MTU=%s\n' "$NCAN" "$CAN_MTU"
} > "$CTL/vm.conf"

{
  echo "# generated by tests/vcan/run-in-vm.sh"
  for v in $(compgen -e); do
    case $v in
      PATH|HOME|USER|LOGNAME|LANG|LANGUAGE|LC_*|TZ|PYTHON*|WHEELLOAD_*|GTEST_*|CTEST_*)
        printf 'export %s=%s\n' "$v" "$(sq "${!v}")" ;;
    esac
  done
  for e in ${EXTRA_ENV[@]+"${EXTRA_ENV[@]}"}; do
    if [[ $e == *=* ]]; then printf 'export %s=%s\n' "${e%%=*}" "$(sq "${e#*=}")"
    elif [ -n "${!e+x}" ]; then printf 'export %s=%s\n' "$e" "$(sq "${!e}")"
    fi
  done
  printf 'export TERM=dumb WHEELLOAD_VM=1 WHEELLOAD_VM_OUT=%s\n' "$(sq "$OUT")"
  printf 'cd %s || { echo "run-in-vm: cannot cd to" %s "in the guest" >&2; exit 126; }\n' "$(sq "$CWD")" "$(sq "$CWD")"
  if [ $# -eq 1 ]; then
    printf 'exec /bin/bash -c %s\n' "$(sq "$1")"
  else
    printf 'exec'; for a in "$@"; do printf ' %s' "$(sq "$a")"; done; printf '\n'
  fi
} > "$CTL/cmd.sh"

: > "$CTL/console.log"; : > "$CTL/stdout"; : > "$CTL/stderr"
QEMU=(qemu-system-x86_64 -nodefaults -no-user-config -machine pc -accel tcg -cpu max
  -smp "$SMP" -m "$MEM" -display none -monitor none -no-reboot
  -kernel "$VMLINUZ" -initrd "$INITRD"
  -append "console=ttyS0 panic=-1 loglevel=4 wl.token=$TOKEN"
  -serial "file:$CTL/console.log"
  -fsdev "local,id=wlctl,path=$CTL,security_model=none"
  -device virtio-9p-pci,fsdev=wlctl,mount_tag=wlctl
  -fsdev "local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap"
  -device virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot
  -fsdev "local,id=wlout,path=$(qemu_opt "$OUT"),security_model=none,multidevs=remap"
  -device virtio-9p-pci,fsdev=wlout,mount_tag=wlout)
if grep -qx 'virtio_rng' "$(dirname "$VMLINUZ")/modules.txt" 2>/dev/null; then
  QEMU+=(-device virtio-rng-pci)
fi

msg "booting the VM (TCG, ${MEM} MB, smp $SMP, timeout ${TIMEOUT} s); cwd $CWD, out $OUT"
START=$(date +%s.%N)
timeout -k 10 "$TIMEOUT" "${QEMU[@]}" </dev/null >"$CTL/qemu.log" 2>&1 &
QPID=$!
tail -s 0.2 -c +1 -f --pid="$QPID" "$CTL/stdout" & T1=$!
tail -s 0.2 -c +1 -f --pid="$QPID" "$CTL/stderr" >&2 & T2=$!
qrc=0
wait "$QPID" || qrc=$?
QPID=
wait "$T1" "$T2" 2>/dev/null || true
T1='' T2=''
ELAPSED=$(awk -v s="$START" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }')

[ "$DEBUG" = 1 ] && { echo "----- guest console -----" >&2; tr -d '\r' < "$CTL/console.log" >&2; echo "-------------------------" >&2; }

status=$(tr -d '\r' < "$CTL/console.log" | sed -n "s/^WHEELLOAD-VM-EXIT $TOKEN \([0-9][0-9]*\)\$/\1/p" | tail -n1)
if [ -n "$status" ]; then
  msg "VM done in $ELAPSED s, command exit status $status"
  exit "$status"
fi
if [ "$qrc" = 124 ] || [ "$qrc" = 137 ]; then
  echo "$PROG: TIMEOUT: the command did not finish within $TIMEOUT s; the VM was killed" >&2
  echo "$PROG: last lines of the guest console:" >&2
  tr -d '\r' < "$CTL/console.log" | tail -n 15 | sed 's/^/  | /' >&2
  exit 124
fi
echo "$PROG: the VM ended without reporting an exit status (qemu exit $qrc, after $ELAPSED s)" >&2
echo "$PROG: last lines of the guest console / qemu log:" >&2
{ tr -d '\r' < "$CTL/console.log" | tail -n 30; tail -n 10 "$CTL/qemu.log"; } | sed 's/^/  | /' >&2
exit 125
