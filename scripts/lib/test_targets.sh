# Sourced by the scripts that build only what a test selection runs (run-fuzz-and-sanitizers.sh,
# build-aarch64.sh): a whole build tree costs them minutes they do not need.

# wheelload_test_targets BUILD_DIR EXTRA_TARGETS CTEST_SELECTION...
# Prints, one a line, the targets of BUILD_DIR (configured, not necessarily built) that the tests
# CTEST_SELECTION picks (ctest's -L/-LE/-R arguments) need: the build-tree programs their
# commands name, every unit-test program (test_*: a gtest program not built yet names no tests
# of its own, so its tests cannot be selected before it is), and EXTRA_TARGETS (a space-separated
# list: the tools those tests start through scripts). Only targets the build tree has.
wheelload_test_targets() {
  local build_dir=$1 extra=$2
  shift 2
  local available needed t
  available=$(cmake --build "$build_dir" --target help | sed -n 's/^\.\.\. \([^ ]*\).*/\1/p')
  needed=$(ctest --test-dir "$build_dir" "$@" --show-only=json-v1 | /usr/bin/python3 -c '
import json, os, sys
build = os.path.realpath(sys.argv[1])
names = set()
for t in json.load(sys.stdin).get("tests", []):
    for word in t.get("command", []):
        if os.path.realpath(word).startswith(build + os.sep):
            names.add(os.path.basename(word))
print("\n".join(sorted(names)))' "$build_dir")
  needed+=$'\n'$(grep -E '^test_' <<< "$available" || true)
  needed+=$'\n'"$extra"
  for t in $(tr ' ' '\n' <<< "$needed" | sort -u); do
    if grep -qx "$t" <<< "$available"; then echo "$t"; fi
  done
}

# wheelload_build_selected BUILD_DIR JOBS TARGET...
# Builds the TARGETs of the configured BUILD_DIR as one goal: the build tree is configured again
# with them as WHEELLOAD_SELECTED_TARGETS (CMakeLists.txt: target wheelload-selected), since the
# Makefile generator builds the goals of `--target a b c` one at a time, with a core idle while a
# lone long compile ends each of them.
wheelload_build_selected() {
  local build_dir=$1 jobs=$2
  shift 2
  local list
  list=$(IFS=';'; echo "$*")
  cmake "-DWHEELLOAD_SELECTED_TARGETS=$list" "$build_dir" >/dev/null
  cmake --build "$build_dir" -j"$jobs" --target wheelload-selected
}
