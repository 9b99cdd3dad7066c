#!/usr/bin/env bash
# Footprint of MCU images: flash (code + read-only data + what else is stored in flash), RAM
# (data + bss, the stack region apart) and the stack frames from -fstack-usage.
#
#   scripts/footprint.sh IMAGE.elf...        one report per image
#   scripts/footprint.sh BUILD_DIR           every ecu_*.elf under BUILD_DIR
#
# Sizes come from the linker map next to each image (IMAGE.map, written by
# wheelload_add_mcu_image): mps2.ld puts .rodata into the .text output section, so only the map's
# input sections tell code from constants. Constants of the self-test's recorded scenario
# (namespace wheelload::selftest, selftest_vectors.hpp) are counted apart: they are test data,
# not firmware. Frame sizes come from the .su files of the image's own objects (toolchain flag
# -fstack-usage); the measured stack high-water marks are printed by the self-test run itself.
set -euo pipefail

size_tool=${ARM_SIZE:-arm-none-eabi-size}
images=()
for arg in "$@"; do
  if [ -d "$arg" ]; then
    while IFS= read -r elf; do images+=("$elf"); done < <(find "$arg" -name 'ecu_*.elf' -not -path '*/CMakeFiles/*' | sort)
  else
    images+=("$arg")
  fi
done
if [ ${#images[@]} -eq 0 ]; then
  echo "usage: $0 IMAGE.elf... | BUILD_DIR" >&2
  exit 2
fi

report() {
  local elf=$1
  local map="${elf%.elf}.map"
  local name
  name=$(basename "${elf%.elf}")
  if [ ! -f "$map" ]; then
    echo "footprint: $map not found (images must be linked by wheelload_add_mcu_image)" >&2
    return 1
  fi
  # Output sections as the ELF has them (bytes).
  local sections
  sections=$("$size_tool" -A -d "$elf" | awk 'NF >= 3 && $1 ~ /^\./ { print $1, $2 }')
  sec() { awk -v s="$1" '$1 == s { print $2; found = 1 } END { if (!found) print 0 }' <<<"$sections"; }
  local isr text exidx extab preinit init fini data bss stack
  isr=$(sec .isr_vector); text=$(sec .text); exidx=$(sec .ARM.exidx); extab=$(sec .ARM.extab)
  preinit=$(sec .preinit_array); init=$(sec .init_array); fini=$(sec .fini_array)
  data=$(sec .data); bss=$(sec .bss); stack=$(sec .stack)

  # Input sections of the .text output section, classified: code, rodata, test vectors.
  local split
  split=$(awk '
    function hex(h,    i, c, v) {  # mawk has no strtonum
      v = 0
      h = tolower(h)
      sub(/^0x/, "", h)
      for (i = 1; i <= length(h); i++) {
        c = index("0123456789abcdef", substr(h, i, 1))
        if (c == 0) return v
        v = v * 16 + c - 1
      }
      return v
    }
    function add(name, size) {
      if (size == "" || name == "") return
      v = hex(size)
      if (name ~ /^\.rodata/) {
        if (name ~ /_ZN9wheelload8selftest/) vectors += v; else rodata += v
      } else code += v
    }
    /^Linker script and memory map/ { in_map = 1; next }
    !in_map { next }
    /^\.[A-Za-z_]/ { out = $1; pending = ""; next }
    out != ".text" { next }
    /^ \*fill\*/ { code += hex($3); next }
    /^ \.[A-Za-z_]/ {
      if (NF >= 3 && $2 ~ /^0x/) { add($1, $3); pending = "" } else if (NF == 1) { pending = $1 }
      next
    }
    pending != "" && /^ +0x/ { add(pending, $2); pending = ""; next }
    END { printf "%d %d %d\n", code, rodata, vectors }
  ' "$map")
  local code rodata vectors
  read -r code rodata vectors <<<"$split"
  local other_flash=$((isr + exidx + extab + preinit + init + fini))
  local flash_total=$((isr + text + exidx + extab + preinit + init + fini + data))
  local ram=$((data + bss))

  local cpu fpu
  cpu=$(arm-none-eabi-readelf -A "$elf" | sed -n 's/^ *Tag_CPU_name: "\(.*\)"/\1/p')
  fpu=$(arm-none-eabi-readelf -A "$elf" | sed -n 's/^ *Tag_FP_arch: //p')
  echo "footprint $name (${cpu:-?}, FPU ${fpu:-none})"
  printf '  flash %7d B  = code %d + rodata %d + test vectors %d + vectors/unwind/init %d + .data image %d\n' \
    "$flash_total" "$code" "$rodata" "$vectors" "$other_flash" "$data"
  printf '  flash without test vectors: %d B (%.1f KiB)\n' "$((flash_total - vectors))" \
    "$(awk -v b=$((flash_total - vectors)) 'BEGIN { print b / 1024 }')"
  printf '  RAM   %7d B  = data %d + bss %d (%.1f KiB); stack region %d B apart\n' "$ram" "$data" "$bss" \
    "$(awk -v b="$ram" 'BEGIN { print b / 1024 }')" "$stack"

  # Stack frames (-fstack-usage) of the image's own objects, largest first.
  local objdir
  objdir="$(dirname "$elf")/CMakeFiles/$name.dir"
  if compgen -G "$objdir/*.su" >/dev/null; then
    echo "  largest stack frames (-fstack-usage; bytes, static/dynamic):"
    cat "$objdir"/*.su | awk -F'\t' '{ where = $1; sub(/^[^:]*:[0-9]+:[0-9]+:/, "", where); print $2 "\t" $3 "\t" where }' |
      sort -t$'\t' -k1,1nr | awk 'NR <= 8' |
      while IFS=$'\t' read -r bytes kind fn; do
        printf '    %5d %-8s %s\n' "$bytes" "$kind" "$(cut -c1-110 <<<"$fn")"
      done
  fi
}

status=0
for elf in "${images[@]}"; do
  report "$elf" || status=1
done
exit $status
