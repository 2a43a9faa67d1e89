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
# In the lane, Wolfram's work is six jobs of one core each (the rest of its slice of the contract
# suite, test_golden, the command-line cases of the contract, test_validation, test_cli.sh, its other
# own tests: the longest first), so the foreground takes the short last ones when it is done first.
jobs_of() {
  case "$1" in
    wolfram) echo wolfram_rest wolfram_golden wolfram_cases wolfram_validation wolfram_cli wolfram_own ;;
    *) echo "$1" ;;
  esac
}
job_java() { test_java; }
job_dist() { test_dist; }
job_octave() { test_octave; }
job_wolfram_own() {  # every test of wolfram/test.sh but those that are jobs of their own
  local t names=()
  for t in wolfram/tests/test_*.wl; do
    t=${t##*/} t=${t%.wl}
    case "$t" in test_golden|test_validation) ;; *) names+=("$t") ;; esac
  done
  wolfram/test.sh "${names[@]}"
}
job_wolfram_cli() { wolfram/test.sh test_cli; }
job_wolfram_golden() { wolfram/test.sh test_golden; }
job_wolfram_validation() { wolfram/test.sh test_validation; }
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

# The Java, Octave and Wolfram suites and dist (the sdist and wheel, checked in an environment of
# their own: independent of the other suites) run on one core each: with JOBS >= 2 their jobs
# (jobs_of, with the ports' contract slices) run one after another beside the other suites (their
# output is printed when they end), so both cores stay busy; when the other suites are done, the
# foreground takes the lane's jobs not yet begun (dist, the last, goes to whichever side is free
# first). The cross-language suite waits for the Java and Octave builds. LANE="" runs every suite
# in turn.
LANE=${LANE-java octave wolfram dist}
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

# timed NAME FUNCTION: run FUNCTION in a subshell that notes the CPU time (user + system) of the
# processes it ran in $logs/NAME.cpu (whole seconds; a machine shared with other work stretches the
# wall time, hardly the CPU time)
timed() {
  ( "$2"; rc=$?
    times >"$logs/$1.times"  # in this shell: in a pipe, times would count the pipe's own processes
    awk 'NR == 2 { t = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); t += a[1] * 60 + a[2] } printf "%d\n", t + 0.5 }' \
      "$logs/$1.times" >"$logs/$1.cpu"
    exit $rc )
}
# result STATUS START NAME: "passed (W s, C s CPU)", W the wall time since START
result() { echo "$1 ($(( $(date +%s) - $2 )) s, $(cat "$logs/$3.cpu" 2>/dev/null || echo "?") s CPU)"; }
# run_suite NAME: test one suite (set up before); its result goes to $logs/NAME.result
run_suite() {
  local s=$1 start=$(date +%s) r
  echo "=== $s"
  if timed "$s" "test_$s"; then r="passed"; else r="FAILED"; fi
  result "$r" "$start" "$s" >"$logs/$s.result"
}

# Every suite's set-up first, once: two package managers must not run at once, nor may the Python
# package be reinstalled while a suite beside imports it.
targets=()
for s in "${suites[@]}"; do
  for t in $(setup_for "$s"); do [[ " ${targets[*]} " == *" $t "* ]] || targets+=("$t"); done
done
echo "=== setup: ${targets[*]}"
run_start=$(date +%s)
start=$run_start
set_up() { scripts/setup.sh "${targets[@]}"; }
timed setup set_up || { echo "test: scripts/setup.sh ${targets[*]} failed" >&2; exit 1; }
setup_result=$(result done "$start" setup)

# run_job JOB: one of the lane's jobs, if no one has claimed it yet (mkdir is atomic); its output goes
# to $logs/JOB.log, its result to $logs/JOB.result
run_job() {
  local j=$1 start r
  mkdir "$logs/claim.$j" 2>/dev/null || return 0
  start=$(date +%s)
  { echo "=== $j"; if timed "$j" "job_$j"; then r="passed"; else r="FAILED"; fi; } >"$logs/$j.log" 2>&1
  result "$r" "$start" "$j" >"$logs/$j.result"
}
lane_pid=""
if [ ${#lane[@]} -gt 0 ]; then
  echo "=== ${lane_jobs[*]}: one after another beside the other suites (their output comes when they end)"
  ( for j in "${lane_jobs[@]}"; do run_job "$j"; done ) &
  lane_pid=$!
fi
# wait_lane: take the lane's jobs not yet begun, wait for the lane, print its output, and give each
# lane suite its result (passed if each of its jobs passed; the times are the sums, each job's own
# line follows in the summary)
wait_lane() {
  local s j r t c
  [ -n "$lane_pid" ] || return 0
  for j in "${lane_jobs[@]}"; do run_job "$j"; done
  wait "$lane_pid"
  lane_pid=""
  for j in "${lane_jobs[@]}"; do cat "$logs/$j.log"; done
  for s in "${lane[@]}"; do
    r=passed t=0 c=0
    for j in $(jobs_of "$s"); do
      [[ "$(cat "$logs/$j.result" 2>/dev/null)" == passed* ]] || r=FAILED
      t=$(( t + $(sed -n 's/.*(\([0-9]*\) s.*/\1/p' "$logs/$j.result" 2>/dev/null | grep . || echo 0) ))
      c=$(( c + $(sed -n 's/.*, \([0-9]*\) s CPU.*/\1/p' "$logs/$j.result" 2>/dev/null | grep . || echo 0) ))
    done
    echo "$r ($t s, $c s CPU)" >"$logs/$s.result"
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
printf '%-8s %s\n' setup "$setup_result"
for s in "${suites[@]}"; do
  r=$(cat "$logs/$s.result" 2>/dev/null || echo "FAILED (no result)")
  [[ "$r" == passed* ]] || failed=1
  printf '%-8s %s\n' "$s" "$r"
  # a lane suite of several jobs: each job's line (the time of each share of its work)
  if [[ " ${lane[*]} " == *" $s "* ]] && [ "$(jobs_of "$s")" != "$s" ]; then
    for j in $(jobs_of "$s"); do printf '  %-18s %s\n' "$j" "$(cat "$logs/$j.result" 2>/dev/null || echo "FAILED (no result)")"; done
  fi
done
echo "total    $(( $(date +%s) - run_start )) s wall"
exit $failed
