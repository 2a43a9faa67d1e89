#!/usr/bin/env bash
# Runs the Wolfram Language tests under Mathics3 (installs the pinned Mathics3 if missing):
#   tests/test_*.wl  (each ends in Quit[0] on success, Quit[1] on any failure)
#   tests/test_cli.sh  (the command line wolfram/flexarm: exit status, files written)
#   wolfram/test.sh [TEST ...]  runs only those (test_golden, test_cli, ...; scripts/test.sh runs the
#   parts as jobs of their own)
# Exits non-zero if any test failed. Each part prints its wall time; a Mathics3 start (the package
# loaded) costs about 5 s of CPU, a step of the simulation about 0.2 s.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
PY="${PYTHON:-python3}"

if ! "$PY" -c 'import mathics' >/dev/null 2>&1; then
    "$PY" -m pip install -q --disable-pip-version-check -r requirements.txt
fi
"$PY" -c 'import mathics, sys; print("Mathics3", mathics.__version__, "on Python", sys.version.split()[0])'

passed=0
failed=0
start=$(date +%s)
wanted=("$@")
for n in "${wanted[@]}"; do
    [ -e "tests/$n.wl" ] || [ "$n" = test_cli ] || { echo "wolfram/test.sh: no test '$n'" >&2; exit 2; }
done
# chosen NAME: NAME is one of the tests asked for (all of them when none is named)
chosen() { [ ${#wanted[@]} -eq 0 ] || [[ " ${wanted[*]} " == *" $1 "* ]]; }
for t in tests/test_*.wl; do
    name="$(basename "$t" .wl)"
    chosen "$name" || continue
    t0=$(date +%s)
    log="$(mktemp)"
    rc=0
    "$PY" -m mathics -q -f "$t" </dev/null >"$log" 2>&1 || rc=$?
    cat "$log"
    # Mathics3 exits 0 on errors: success is exit 0 *and* the PASS line of finish[]
    if [ "$rc" -eq 0 ] && grep -q "^PASS $name: " "$log"; then
        passed=$((passed + 1)); echo "--- $name passed ($(( $(date +%s) - t0 )) s)"
    else
        failed=$((failed + 1)); echo "--- $name FAILED (exit $rc, $(( $(date +%s) - t0 )) s)"
    fi
    rm -f "$log"
done

t0=$(date +%s)
if ! chosen test_cli; then :
elif PYTHON="$PY" tests/test_cli.sh; then
    passed=$((passed + 1)); echo "--- test_cli passed ($(( $(date +%s) - t0 )) s)"
else
    failed=$((failed + 1)); echo "--- test_cli FAILED ($(( $(date +%s) - t0 )) s)"
fi

echo "wolfram: $(( $(date +%s) - start )) s"
echo "wolfram: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
