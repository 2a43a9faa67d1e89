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

test_python() { "$PYTHON" -m pytest -q python/tests; }
test_java() { java/test.sh; }
test_octave() { octave/test.sh; }
test_wolfram() { wolfram/test.sh; }
test_dist() { scripts/dist.sh; }
test_fmu() {
  cmake -S fmu -B fmu/build -DCMAKE_BUILD_TYPE=Release >/dev/null &&
  cmake --build fmu/build -j "$JOBS" &&
  "$PYTHON" -m pytest -q fmu/tests
}
test_cross() { "$PYTHON" -m pytest -q tests/cross_language; }

setup_for() {
  case "$1" in
    python) echo python browser ;;
    spec|cross|dist) echo python ;;
    *) echo "$1" ;;
  esac
}

declare -A result
failed=0
for s in "${suites[@]}"; do
  if ! declare -F "test_$s" >/dev/null; then echo "test: unknown suite '$s'" >&2; exit 2; fi
  echo "=== $s"
  start=$(date +%s)
  if scripts/setup.sh $(setup_for "$s") && "test_$s"; then
    result[$s]="passed"
  else
    result[$s]="FAILED"
    failed=1
  fi
  result[$s]="${result[$s]} ($(( $(date +%s) - start )) s)"
done
echo "=== summary"
[ -n "${CCACHE_DIR:-}" ] && ccache --show-stats 2>/dev/null | grep -iE "hits|misses" | head -4
for s in "${suites[@]}"; do printf '%-8s %s\n' "$s" "${result[$s]}"; done
exit $failed
