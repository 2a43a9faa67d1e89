#!/usr/bin/env bash
# Runs the Wolfram Language tests under Mathics3 (installs the pinned Mathics3 if missing):
#   tests/test_*.wl  (each ends in Quit[0] on success, Quit[1] on any failure)
#   tests/test_cli.sh  (the command line wolfram/flexarm: exit status, files written)
# Exits non-zero if any test failed. Its five parts took 726 s in all, one run each on a shared 2-core machine.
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
for t in tests/test_*.wl; do
    name="$(basename "$t" .wl)"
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
if PYTHON="$PY" tests/test_cli.sh; then
    passed=$((passed + 1)); echo "--- test_cli passed ($(( $(date +%s) - t0 )) s)"
else
    failed=$((failed + 1)); echo "--- test_cli FAILED ($(( $(date +%s) - t0 )) s)"
fi

echo "wolfram: $(( $(date +%s) - start )) s"
echo "wolfram: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
