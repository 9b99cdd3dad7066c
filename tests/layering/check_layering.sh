#!/usr/bin/env bash
# Who may include whom: firmware/ (but its Linux port folder) sees Eigen, the freestanding
# standard headers, hal/include and its own headers; never an OS, I/O or host_sim header, and no
# heap-backed type. hal/include holds interfaces only. Fails naming each offending line.
set -uo pipefail
root="$1"
status=0
report() { echo "layering: $1"; status=1; }

firmware_files=$(find "$root/firmware" -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.h' \) -not -path '*/linux/*')
hal_iface=$(find "$root/hal/include" -type f)

# 1. OS and I/O headers.
bad_inc='#include *<(linux/|sys/|net/|netinet/|arpa/|unistd|fcntl|pthread|poll|signal|iostream|fstream|sstream|ostream|istream|thread|mutex|chrono|cstdio|stdio|filesystem|string>|vector>|map>|memory>|functional>)'
hits=$(grep -nE "$bad_inc" $firmware_files $hal_iface 2>/dev/null)
[ -n "$hits" ] && report "OS, I/O or heap-using standard header in firmware/ or hal/include:"$'\n'"$hits"

# 2. Host-side or backend headers.
hits=$(grep -nE '#include *"wheelload/(plant|road|scenario|harness|hal/(memory|socketcan|candump))' $firmware_files 2>/dev/null)
[ -n "$hits" ] && report "firmware/ includes host or backend headers:"$'\n'"$hits"

# 3. Heap use.
hits=$(grep -nE '\b(malloc|calloc|realloc|free)\s*\(|\bnew\s+[A-Za-z_]|std::(vector|string|map|unordered_map|shared_ptr|unique_ptr|make_unique|make_shared|function)\b|Eigen::(MatrixX|VectorX|Dynamic)' $firmware_files $hal_iface 2>/dev/null | grep -vE ':[0-9]+:\s*//')
[ -n "$hits" ] && report "heap-backed type or call in firmware/ or hal/include:"$'\n'"$hits"

# 4. Exceptions in the firmware core.
hits=$(grep -nE '\bthrow\b|\btry\s*\{' $firmware_files 2>/dev/null | grep -vE ':[0-9]+:\s*//')
[ -n "$hits" ] && report "exceptions in firmware/:"$'\n'"$hits"

[ $status -eq 0 ] && echo "layering: firmware/ and hal/include are clean ($(echo "$firmware_files" | wc -l) firmware files checked)"
exit $status
