#!/usr/bin/env bash
# The command line of spec/SEMANTICS.md through wolfram/flexarm: exit status 0 / 2 / 3 / 1 really
# reaches the shell (Mathics3 itself exits 0 on errors), nothing is written for invalid input,
# trace.csv and summary.json are written (no temporary file left) for finished and stopped runs.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$here/../flexarm"
spec="$here/../../spec"
work="$(mktemp -d "${TMPDIR:-/tmp}/flexarm-wl-cli.XXXXXX")"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL test_cli: $*"; }

# expect_rc WANT OUTFILE -- ARGS...: run the CLI, compare its exit status
expect_rc() {
    local want="$1" log="$2"; shift 3
    local rc=0
    "$cli" "$@" >"$log" 2>&1 || rc=$?
    if [ "$rc" -eq "$want" ]; then ok; else bad "flexarm $* exited $rc, want $want: $(tail -3 "$log")"; fi
}

cd "$work"

# 0: a finished run, default output folder out/<name>/
expect_rc 0 run0.log -- run "$spec/scenarios/json/benchmark.json" --set sim.t_final=0.01
if [ -f out/benchmark/trace.csv ] && [ -f out/benchmark/summary.json ]; then ok; else bad "no out/benchmark/{trace.csv,summary.json}"; fi
if [ "$(head -1 out/benchmark/trace.csv)" = "t,q,q_ref,theta,J_hat,b_hat,error" ]; then ok; else bad "trace header: $(head -1 out/benchmark/trace.csv)"; fi
if [ "$(wc -l < out/benchmark/trace.csv)" -eq 22 ]; then ok; else bad "trace has $(wc -l < out/benchmark/trace.csv) lines, want 22"; fi
if grep -q '"status": "ok"' out/benchmark/summary.json && grep -q '"steps": 20,' out/benchmark/summary.json; then ok; else bad "summary: $(cat out/benchmark/summary.json)"; fi
if [ -z "$(find out -name '.*' -type f)" ]; then ok; else bad "temporary files left: $(find out -name '.*')"; fi
if grep -q "20 steps" run0.log; then ok; else bad "no short summary printed: $(cat run0.log)"; fi
# the golden head's k = 20 row (tolerance 1e-9): J_hat and error
row="$(sed -n 22p out/benchmark/trace.csv)"
if awk -F, -v J=0.18560070239986134 -v E=-0.006788387793807523 \
    '{ dj = $5 - J; de = $7 - E; if (dj < 0) dj = -dj; if (de < 0) de = -de; exit !(dj <= 1e-9 && de <= 1e-9) }' <<<"$row"; then ok
else bad "k = 20 row differs from the golden head: $row"; fi

# 3: the safety limit stops the run; trace and summary still written (--out, --set KEY=VALUE)
expect_rc 3 run3.log -- run --set limits.max_deflection=0.02 --set sim.t_final=0.1 --out stopped
if grep -q '"status": "deflection_limit"' stopped/summary.json && grep -q '"steps": 28,' stopped/summary.json; then ok
else bad "stopped summary: $(cat stopped/summary.json 2>/dev/null)"; fi
if [ "$(wc -l < stopped/trace.csv)" -eq 30 ]; then ok; else bad "stopped trace has $(wc -l < stopped/trace.csv) lines, want 30"; fi

# 2: invalid input names the key, writes nothing
for case in '{"plant": {"link_inertai": 0.3}}|plant.link_inertai' \
            '{"plant": {"stiffness": -40.0}}|plant.stiffness' \
            '{"sim": {"t_final": 12.0001}}|sim.t_final'; do
    json="${case%|*}"; key="${case#*|}"
    printf '%s\n' "$json" > bad.json
    expect_rc 2 run2.log -- run bad.json --out bad_out
    if grep -q "$key" run2.log; then ok; else bad "message does not name $key: $(cat run2.log)"; fi
    if [ ! -e bad_out ]; then ok; else bad "invalid input wrote bad_out/"; fi
done
expect_rc 2 run2.log -- run --set plant.stiffness=forty --out bad_out
if grep -q "plant.stiffness" run2.log && [ ! -e bad_out ]; then ok; else bad "--set plant.stiffness=forty: $(cat run2.log)"; fi
expect_rc 2 run2.log -- run --set 'adaptation.J_bounds=[2,0.05]' --out bad_out
if grep -q "adaptation.J_bounds" run2.log && [ ! -e bad_out ]; then ok; else bad "--set J_bounds reversed: $(cat run2.log)"; fi
expect_rc 2 run2.log -- run missing.json --out bad_out

# 1: usage errors
expect_rc 1 run1.log -- frobnicate
expect_rc 1 run1.log -- run --no-such-option
expect_rc 0 run1.log -- --help

echo "test_cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
