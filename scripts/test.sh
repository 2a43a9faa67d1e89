#!/usr/bin/env bash
# Sets up and runs every test of flexarm: spec, C++, Python, Java, MATLAB/Octave, Wolfram, and the
# cross-language agreement. Runs every suite even when one fails; exits non-zero if any failed.
#   scripts/test.sh [spec cpp python java octave wolfram dist cross]    (default: all of them)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PYTHON=${PYTHON:-$PWD/.venv/bin/python}   # scripts/setup.sh creates it
export PYTHON
JOBS=${JOBS:-2}
# Every C++ build of the run (the Python package, the C++ tests, the FMUs, the sdist) goes through
# ccache with a cache inside the clone: a translation unit that two builds share (the arm's
# Pinocchio units are in both the Python package and the C++ tests) is compiled once per run, and a
# fresh clone starts with an empty cache. CMake reads CMAKE_CXX_COMPILER_LAUNCHER from the environment.
if command -v ccache >/dev/null 2>&1 || { scripts/setup.sh cpp >/dev/null && command -v ccache >/dev/null 2>&1; }; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache CCACHE_DIR="$PWD/.ccache" CCACHE_MAXSIZE=4G CCACHE_SLOPPINESS=pch_defines,time_macros
  # One compiler name for every build: scikit-build-core asks for g++, CMake alone would take c++,
  # and ccache counts the two as different compilers (no unit would be shared).
  export CXX=${CXX:-g++}
  ccache --zero-stats >/dev/null 2>&1 || true
fi

suites=("$@")
if [ ${#suites[@]} -eq 0 ]; then
  suites=(spec cpp python fmu)
  for lang in java octave wolfram; do [ -x "$lang/test.sh" ] && suites+=("$lang"); done
  suites+=(dist cross)
fi

test_spec() { "$PYTHON" -m pytest -q spec/tests; }

test_cpp() {
  cmake -S cpp -B cpp/build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null &&
  cmake --build cpp/build -j "$JOBS" &&
  ctest --test-dir cpp/build --output-on-failure -j "$JOBS" &&
  rm -rf cpp/build/prefix cpp/build/consumer &&
  cmake --install cpp/build --prefix cpp/build/prefix >/dev/null &&
  cmake -S cpp/tests/consumer -B cpp/build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$PWD/cpp/build/prefix" >/dev/null &&
  cmake --build cpp/build/consumer && cpp/build/consumer/consumer
}

test_python() { "$PYTHON" -m pytest -q -n "$JOBS" python/tests; }
# A port's suite ends with its slice of the contract suite: tests/cross_language's command-line files
# for that tool alone (the cross suite then leaves it out; its agreement file compares every tool).
contract_slice() {
  echo "--- $1: its slice of the contract suite (tests/cross_language)"
  # one worker: on two, a Wolfram case failed beside the cross suite (not yet known which)
  FLEXARM_TOOLS=$1 "$PYTHON" -m pytest -q -p no:cacheprovider \
    tests/cross_language/test_cli_contract.py tests/cross_language/test_cli_fuzz.py
}
test_java() { java/test.sh && contract_slice java; }
test_octave() { octave/test.sh && contract_slice octave; }
test_wolfram() { wolfram/test.sh && contract_slice wolfram; }
# In the lane, Wolfram's work is three jobs of one core each (its own suite, the rest of its slice,
# the command-line cases of the contract: the longest first), so the foreground can take one when it
# is done first.
jobs_of() { case "$1" in wolfram) echo wolfram wolfram_rest wolfram_cases ;; *) echo "$1" ;; esac; }
job_java() { test_java; }
job_octave() { test_octave; }
job_wolfram() { wolfram/test.sh; }
job_wolfram_cases() {
  echo "--- wolfram: the command-line cases of the contract suite"
  FLEXARM_TOOLS=wolfram "$PYTHON" -m pytest -q -p no:cacheprovider tests/cross_language/test_cli_contract.py -k test_cli_case
}
job_wolfram_rest() {
  echo "--- wolfram: the rest of its slice of the contract suite"
  FLEXARM_TOOLS=wolfram "$PYTHON" -m pytest -q -p no:cacheprovider tests/cross_language/test_cli_fuzz.py \
    tests/cross_language/test_cli_contract.py -k "not test_cli_case"
}
test_dist() { scripts/dist.sh; }
test_fmu() {
  cmake -S fmu -B fmu/build -DCMAKE_BUILD_TYPE=Release >/dev/null &&
  cmake --build fmu/build -j "$JOBS" &&
  "$PYTHON" -m pytest -q fmu/tests
}
test_cross() {
  local tools=python,cpp lang
  for lang in java octave wolfram; do
    [ -x "$lang/test.sh" ] && [[ " ${suites[*]} " != *" $lang "* ]] && tools+=",$lang"
  done
  echo "--- the agreement of every tool, and the contract suite for $tools"
  FLEXARM_TOOLS=$tools "$PYTHON" -m pytest -q -n "$JOBS" --dist loadgroup tests/cross_language
}

setup_for() {
  case "$1" in
    python) echo python browser ;;
    spec|cross|dist) echo python ;;
    java|octave|wolfram) echo python "$1" ;;  # the contract slice drives the tool from Python
    *) echo "$1" ;;
  esac
}

# The Java, Octave and Wolfram suites run on one core each: with JOBS >= 2 their jobs (jobs_of, with
# their contract slices) run one after another beside the other suites (their output is printed when
# they end), so both cores stay busy; when the other suites are done, the foreground takes the lane's
# jobs not yet begun. The cross-language suite waits for the Java and Octave builds. LANE="" runs
# every suite in turn.
LANE=${LANE-java octave wolfram}
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
lane=() fore=() lane_jobs=()
for s in "${suites[@]}"; do
  if ! declare -F "test_$s" >/dev/null; then echo "test: unknown suite '$s'" >&2; exit 2; fi
  if [ "$JOBS" -ge 2 ] && [ ${#suites[@]} -gt 1 ] && [[ " $LANE " == *" $s "* ]]; then
    lane+=("$s"); lane_jobs+=($(jobs_of "$s"))
  else
    fore+=("$s")
  fi
done

# run_suite NAME: test one suite (set up before); its result goes to $logs/NAME.result
run_suite() {
  local s=$1 start=$(date +%s) r
  echo "=== $s"
  if "test_$s"; then r="passed"; else r="FAILED"; fi
  echo "$r ($(( $(date +%s) - start )) s)" >"$logs/$s.result"
}

# Every suite's set-up first, once: two package managers must not run at once, nor may the Python
# package be reinstalled while a suite beside imports it.
targets=()
for s in "${suites[@]}"; do
  for t in $(setup_for "$s"); do [[ " ${targets[*]} " == *" $t "* ]] || targets+=("$t"); done
done
echo "=== setup: ${targets[*]}"
start=$(date +%s)
scripts/setup.sh "${targets[@]}" || { echo "test: scripts/setup.sh ${targets[*]} failed" >&2; exit 1; }
setup_time=$(( $(date +%s) - start ))

# run_job JOB: one of the lane's jobs, if no one has claimed it yet (mkdir is atomic); its output goes
# to $logs/JOB.log, its result to $logs/JOB.result
run_job() {
  local j=$1 start r
  mkdir "$logs/claim.$j" 2>/dev/null || return 0
  start=$(date +%s)
  { echo "=== $j"; if "job_$j"; then r="passed"; else r="FAILED"; fi; } >"$logs/$j.log" 2>&1
  echo "$r ($(( $(date +%s) - start )) s)" >"$logs/$j.result"
}
lane_pid=""
if [ ${#lane[@]} -gt 0 ]; then
  echo "=== ${lane_jobs[*]}: one after another beside the other suites (their output comes when they end)"
  ( for j in "${lane_jobs[@]}"; do run_job "$j"; done ) &
  lane_pid=$!
fi
# wait_lane: take the lane's jobs not yet begun, wait for the lane, print its output, and give each
# lane suite its result (passed if each of its jobs passed; the time is the sum)
wait_lane() {
  local s j r t
  [ -n "$lane_pid" ] || return 0
  for j in "${lane_jobs[@]}"; do run_job "$j"; done
  wait "$lane_pid"
  lane_pid=""
  for j in "${lane_jobs[@]}"; do cat "$logs/$j.log"; done
  for s in "${lane[@]}"; do
    r=passed t=0
    for j in $(jobs_of "$s"); do
      [[ "$(cat "$logs/$j.result" 2>/dev/null)" == passed* ]] || r=FAILED
      t=$(( t + $(sed -n 's/.*(\([0-9]*\) s)/\1/p' "$logs/$j.result" 2>/dev/null || echo 0) ))
    done
    echo "$r ($t s)" >"$logs/$s.result"
  done
}
# The cross suite needs the Java and Octave builds (their suites make them); Wolfram needs no build,
# so the cross suite runs beside the Wolfram suite.
wait_for_builds() {
  local s
  for s in java octave; do
    [[ " ${lane[*]} " == *" $s "* ]] || continue
    while [ ! -e "$logs/$s.result" ] && kill -0 "$lane_pid" 2>/dev/null; do sleep 2; done
  done
}
for s in "${fore[@]}"; do
  [ "$s" = cross ] && [ -n "$lane_pid" ] && wait_for_builds
  run_suite "$s"
done
wait_lane

echo "=== summary"
[ -n "${CCACHE_DIR:-}" ] && ccache --show-stats 2>/dev/null | grep -iE "hits|misses" | head -4
failed=0
printf '%-8s %s\n' setup "done ($setup_time s)"
for s in "${suites[@]}"; do
  r=$(cat "$logs/$s.result" 2>/dev/null || echo "FAILED (no result)")
  [[ "$r" == passed* ]] || failed=1
  printf '%-8s %s\n' "$s" "$r"
done
exit $failed
