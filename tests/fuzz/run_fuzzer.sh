#!/usr/bin/env bash
# Runs one libFuzzer target for ctest (tests/fuzz/CMakeLists.txt; docs/robustness.md).
# Usage: run_fuzzer.sh MODE BIN NAME FUZZ_SRC_DIR WORK_DIR SECONDS MAX_LEN [DICT]
#   fuzz    fuzz for SECONDS on corpus/NAME; new inputs go to WORK_DIR/corpus (the committed
#           corpus is read, never written); a crash leaves its reproducer in WORK_DIR and fails
#   replay  run every file of corpus/NAME and regressions/NAME once, as plain inputs
set -uo pipefail
mode="$1"; bin="$2"; name="$3"; fuzz_src="$4"; work="$5"; seconds="$6"; max_len="$7"; dict="${8:-}"
corpus="$fuzz_src/corpus/$name"
regressions="$fuzz_src/regressions/$name"
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$bin" ] || fail "no fuzz target $bin"
[ -d "$corpus" ] || fail "no seed corpus $corpus"
rm -rf "$work"
mkdir -p "$work"
# The sanitizers stop at the first report, with a stack trace; a report is a failure.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}"

case "$mode" in
fuzz)
  mkdir -p "$work/corpus"
  args=(-max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1
        -artifact_prefix="$work/")
  [ -n "$dict" ] && args+=(-dict="$dict")
  # The scratch corpus first: libFuzzer writes new inputs to the first folder only.
  "$bin" "${args[@]}" "$work/corpus" "$corpus" > "$work/fuzz.log" 2>&1
  rc=$?
  # What libFuzzer says at the end: executions, speed, coverage (edges) and features.
  grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added|stat::peak_rss_mb)' \
    "$work/fuzz.log" | sed "s/^/$name: /"
  grep -E '^INFO: seed corpus|^#[0-9]+[[:space:]]+INITED' "$work/fuzz.log" | sed "s/^/$name: /"
  crashes=$(find "$work" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \
            -o -name 'slow-unit-*' \) | sort)
  if [ "$rc" -ne 0 ] || [ -n "$crashes" ]; then
    tail -60 "$work/fuzz.log" >&2
    for c in $crashes; do
      echo "reproducer: $c ($(stat -c %s "$c") bytes)" >&2
      echo "  commit it as tests/fuzz/regressions/$name/$(basename "$c") once the bug is fixed" >&2
    done
    fail "fuzz_$name found a problem (exit status $rc)"
  fi
  echo "$name: $(find "$work/corpus" -type f | wc -l) new inputs in $work/corpus"
  ;;
replay)
  files=()
  while IFS= read -r -d '' f; do files+=("$f"); done < <(find "$corpus" "$regressions" -type f ! -name 'README*' -print0 2>/dev/null | sort -z)
  [ ${#files[@]} -gt 0 ] || fail "no inputs in $corpus"
  # Files given one by one are each run once (no mutation).
  "$bin" -timeout=5 -rss_limit_mb=2048 "${files[@]}" > "$work/replay.log" 2>&1 || {
    tail -60 "$work/replay.log" >&2
    fail "fuzz_$name failed on a committed input"
  }
  ran=$(grep -c '^Executed ' "$work/replay.log")
  [ "$ran" -eq ${#files[@]} ] || fail "ran $ran of ${#files[@]} inputs"
  echo "$name: ${#files[@]} committed inputs ran cleanly ($(find "$regressions" -type f ! -name 'README*' 2>/dev/null | wc -l) regressions)"
  ;;
*)
  fail "unknown mode $mode"
  ;;
esac
