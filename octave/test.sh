#!/usr/bin/env bash
# Build the compiled backends and run the Octave test suite of the MATLAB/Octave
# implementation. Installs GNU Octave (and gnuplot for the headless plot test) through
# apt when missing. Exit status non-zero on any failure.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")"
start=$(date +%s%N)

need=()
command -v octave-cli >/dev/null 2>&1 || need+=(octave)
command -v mkoctfile >/dev/null 2>&1 || need+=(liboctave-dev)
command -v gnuplot >/dev/null 2>&1 || need+=(gnuplot-nox)
[ -e /usr/share/fonts/opentype/freefont/FreeSans.otf ] || need+=(fonts-freefont-otf)
if [ "${#need[@]}" -gt 0 ]; then
    echo "test.sh: installing ${need[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update
    apt-get install -y --no-install-recommends "${need[@]}"
fi
octave-cli --version | head -n 1

run_octave() {
    # Octave 7 prints 'error: ignoring const execution_exception&' when it exits after an
    # error; drop that line, keep the status.
    local rc=0
    { octave-cli --norc --quiet --no-window-system --eval "$1" 2>&1 1>&3 3>&- \
        | { grep -v --line-buffered 'ignoring const execution_exception' >&2 || true; }; } 3>&1 || rc=$?
    return "$rc"
}

echo "== build (flexarm_build: mkoctfile -> flexarm_simulate_oct.oct, flexarm_simulate_mex.mex)"
run_octave "flexarm_build"
echo "== tests (run_tests)"
run_octave "run_tests"
if [ "${FLEXARM_BENCH:-0}" = "1" ]; then
    echo "== bench (bench_octave)"
    run_octave "bench_octave"
fi
ms=$(( ($(date +%s%N) - start) / 1000000 ))
printf 'test.sh: all passed in %d.%03d s\n' $((ms / 1000)) $((ms % 1000))
