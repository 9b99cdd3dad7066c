#!/usr/bin/env bash
# Robustness checks (docs/robustness.md), run by scripts/test.sh:
#   (a) the unit, command-line, protocol and replay tests under AddressSanitizer +
#       UndefinedBehaviorSanitizer (clang, -DWHEELLOAD_SANITIZE=ON) in build-asan: only the test
#       executables and the tools they run are built; no sanitizer report is allowed;
#   (b) the libFuzzer targets (clang, -DWHEELLOAD_FUZZ=ON) in build-fuzz: each fuzzes for
#       WHEELLOAD_FUZZ_SECONDS and replays its committed seeds and crash reproducers.
# Environment: WHEELLOAD_ASAN_DIR (default build-asan), WHEELLOAD_FUZZ_DIR (build-fuzz),
# WHEELLOAD_FUZZ_SECONDS (25), WHEELLOAD_JOBS (2: build and sanitizer-test parallelism; the
# fuzzers run one at a time).
set -euo pipefail
WHEELLOAD_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WHEELLOAD_ROOT
# shellcheck source=lib/deps.sh
source "$WHEELLOAD_ROOT/scripts/lib/deps.sh"
# shellcheck source=lib/test_targets.sh
source "$WHEELLOAD_ROOT/scripts/lib/test_targets.sh"

asan_dir="$WHEELLOAD_ROOT/${WHEELLOAD_ASAN_DIR:-build-asan}"
fuzz_dir="$WHEELLOAD_ROOT/${WHEELLOAD_FUZZ_DIR:-build-fuzz}"
fuzz_seconds="${WHEELLOAD_FUZZ_SECONDS:-25}"
jobs="${WHEELLOAD_JOBS:-2}"
start=$(date +%s)
elapsed() { echo "$(( $(date +%s) - start )) s"; }

wheelload_ensure_packages "${wheelload_core_packages[@]}" clang-14 libclang-rt-14-dev

# ------------------------------------------------------------------ (a) sanitizers
# -O1 -g1 without NDEBUG: quick to build, line numbers in the reports, and the asserts (Eigen's
# runtime no-malloc check among them) on, which the RelWithDebInfo build compiles out. Clang, not
# GCC: GCC's ASan + UBSan instrumentation of the Eigen-heavy firmware took three times as long to
# compile (test_app.cpp: 132 s against 44 s), and the host build already checks that GCC takes
# the code; the fuzz build below is clang's too.
clangxx=$(command -v clang++-14 || command -v clang++)
clangc=$(command -v clang-14 || command -v clang)
CC="$clangc" CXX="$clangxx" cmake -S "$WHEELLOAD_ROOT" -B "$asan_dir" -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
  "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1" -DWHEELLOAD_SANITIZE=ON -DWHEELLOAD_FUZZ=OFF -DWHEELLOAD_SELECTED_TARGETS= >/dev/null
labels=(-L 'unit|cli|protocol|replay' -LE 'vcan|target|accuracy|fuzz')
# Only the executables the selected tests run, and the tools the command-line tests call
# (scripts/lib/test_targets.sh); a selected test left "Not Run" fails the ctest run below.
mapfile -t targets < <(wheelload_test_targets "$asan_dir" \
  "wheelload-sim wheelload-replay wheelload-dbc wheelload-selftest-vectors wheelload-bench protocol_encode_samples" \
  "${labels[@]}")
[ ${#targets[@]} -gt 0 ] || { echo "run-fuzz-and-sanitizers: no test executables found in $asan_dir" >&2; exit 1; }
echo "run-fuzz-and-sanitizers: building ${#targets[@]} targets with ASan + UBSan in $asan_dir"
wheelload_build_selected "$asan_dir" "$jobs" "${targets[@]}" >/dev/null
echo "run-fuzz-and-sanitizers: sanitizer build done ($(elapsed))"

reports="$asan_dir/sanitizer-reports"
rm -rf "$reports"; mkdir -p "$reports"
# Every report also goes to a file: a test that expects a tool to fail (the command-line error
# cases) must not hide a sanitizer report behind the exit status it expected.
export ASAN_OPTIONS="halt_on_error=1:print_stacktrace=1:detect_leaks=1:log_path=$reports/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan"
status=0
ctest --test-dir "$asan_dir" "${labels[@]}" --output-on-failure -j"$jobs" --timeout 900 || status=$?
unset ASAN_OPTIONS UBSAN_OPTIONS
if compgen -G "$reports/*" > /dev/null; then
  echo "run-fuzz-and-sanitizers: sanitizer reports:" >&2
  for f in "$reports"/*; do echo "--- $f" >&2; cat "$f" >&2; done
  status=1
fi
[ "$status" -eq 0 ] || { echo "run-fuzz-and-sanitizers: the sanitizer tests failed" >&2; exit 1; }
echo "run-fuzz-and-sanitizers: sanitizer tests passed, no reports ($(elapsed))"

# ------------------------------------------------------------------ (b) fuzzers
CC="$clangc" CXX="$clangxx" cmake -S "$WHEELLOAD_ROOT" -B "$fuzz_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DWHEELLOAD_FUZZ=ON -DWHEELLOAD_FUZZ_SECONDS="$fuzz_seconds" >/dev/null
cmake --build "$fuzz_dir" -j"$jobs" --target fuzz-targets >/dev/null
echo "run-fuzz-and-sanitizers: fuzz targets built ($(elapsed))"
status=0
ctest --test-dir "$fuzz_dir" -L fuzz --output-on-failure -j1 || status=$?
# What each fuzzer reached: executions, speed, coverage (edges) and features at the end.
for log in "$fuzz_dir"/fuzz-work/*/fuzz.log; do
  [ -f "$log" ] || continue
  name=$(basename "$(dirname "$log")")
  printf 'run-fuzz-and-sanitizers: fuzz_%-9s %s\n' "$name" "$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)"
done
[ "$status" -eq 0 ] || { echo "run-fuzz-and-sanitizers: a fuzzer failed (reproducers in $fuzz_dir/fuzz-work)" >&2; exit 1; }
echo "run-fuzz-and-sanitizers: all passed ($(elapsed))"
