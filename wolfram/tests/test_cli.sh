#!/usr/bin/env bash
# The command line wolfram/flexarm against spec/CLI.md, what is the wrapper's own: commands and usage
# errors, built-in names, the checks it makes on the scenario file before the interpreter starts
# (kind, special files, size, the raw text: non-finite and huge numbers, duplicate keys, nesting,
# trailing content, each message word for word), a stopped run (exit 3, its trace against the golden
# head, 13 fields a row, replacing an earlier run), scenario show, a folder that cannot be made (exit 1).
# The contract suite (tests/cross_language) runs the cases every CLI shares: spec/invalid/cli_cases.json
# (the --set rules among them), signals, concurrent runs, a foreign DIR, a failed write.
# The wrapper's checks run without the interpreter (fast); three runs start it.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$here/../flexarm"
spec="$here/../../spec"
work="$(mktemp -d "${TMPDIR:-/tmp}/flexarm-wl-cli.XXXXXX")"
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL test_cli: $*"; }
# check LABEL COMMAND...: the command succeeds
check() { local label="$1"; shift; if "$@"; then ok; else bad "$label"; fi; }

# expect WANT LOG ARGS...: run the CLI (never longer than 10 minutes), compare its exit status
expect() {
    local want="$1" log="$2"; shift 2
    local rc=0
    timeout 600 "$cli" "$@" >"$log" 2>"$log.err" || rc=$?
    if [ "$rc" -eq "$want" ]; then ok; else bad "flexarm $* exited $rc, want $want: $(tail -2 "$log.err")"; fi
}
# invalid WANT_TEXT ARGS...: exit 2, one line on stderr containing WANT_TEXT, nothing written
invalid() {
    local text="$1"; shift
    rm -rf out
    expect 2 inv.log "$@"
    if [ "$(wc -l < inv.log.err)" -eq 1 ] && grep -qF -- "$text" inv.log.err; then ok
    else bad "flexarm $*: want one line naming '$text', got: $(cat inv.log.err)"; fi
    if [ ! -e out ] && [ -z "$(ls -A "$work/w" 2>/dev/null)" ]; then ok; else bad "flexarm $* wrote something"; fi
}

cd "$work"
mkdir w

# ---- commands and usage (no interpreter) ----
expect 0 help.log --help
check "--help prints the usage on stdout" grep -q "^usage: flexarm run" help.log
expect 0 help.log -h
expect 0 help.log run --help
invalid "no command"
invalid "unknown command 'frobnicate'" frobnicate
invalid "unknown option '--no-such-option'" run --no-such-option
invalid "more than one SCENARIO" run benchmark soft_joint
invalid "--set needs KEY=VALUE" run --set
invalid "--out needs a folder" run --out
invalid "--out needs a folder" run --out=
invalid "unknown scenario command 'lst'" scenario lst
invalid "scenario validate needs SCENARIO" scenario validate
expect 0 list.log scenario list
check "scenario list gives the built-in names" \
    test "$(tr '\n' ' ' < list.log)" = "$(cd "$spec/scenarios/json" && ls *.json | sed 's/\.json$//' | tr '\n' ' ')"
check "scenario list has soft_joint" grep -qx soft_joint list.log

# ---- the scenario file (the wrapper's checks, no interpreter) ----
invalid "nosuch.json: no such file" run nosuch.json
invalid "no_such_builtin: no such file" run no_such_builtin
invalid "use its JSON twin spec/scenarios/json/soft_joint.json" run "$spec/scenarios/soft_joint.toml"
printf 'name = "x"\n' > Upper.TOML
invalid "use its JSON twin spec/scenarios/json/Upper.json" run Upper.TOML
printf '{}' > x.yaml
invalid "x.yaml: a scenario file is .json" run x.yaml
invalid "/dev/zero: not a regular file" run /dev/zero
mkdir adir.json
invalid "adir.json: not a regular file" run adir.json
mkfifo fifo.json
invalid "fifo.json: not a regular file" run fifo.json
head -c 1048577 /dev/zero | tr '\0' ' ' > big.json
invalid "big.json: larger than 1 MiB" run big.json
# the raw text: each is refused at once (never a hang), naming the key
for c in 'plant.stiffness|{"plant": {"stiffness": 1e400}}|must be a finite number' \
         'plant.stiffness|{"plant": {"stiffness": -1e400}}|must be a finite number' \
         'sim.t_final|{"sim": {"t_final": 1000000000000000000000000000000}}|must be an integer of magnitude at most 2^53' \
         'adaptation.J_bounds|{"adaptation": {"J_bounds": [0.05, 9007199254740993]}}|must be an integer of magnitude at most 2^53' \
         'plant.stiffness|{"plant": {"stiffness": NaN}}|must be a finite number' \
         'initial.state|{"initial": {"state": [0, Infinity, 0, 0]}}|must be a finite number' \
         'plant.stiffness|{"plant": {"stiffness": -Infinity}}|must be a finite number' \
         'plant.stiffness|{"plant": {"stiffness": 40, "stiffness": 41}}|duplicate key' \
         'plant|{"plant": {}, "plant": {}}|duplicate key'; do
    IFS='|' read -r key json rule <<<"$c"
    printf '%s\n' "$json" > raw.JSON
    invalid "$key: $rule" run raw.JSON --out w/o
done
{ printf '{"reference": {"amplitudes": '; printf '[%.0s' $(seq 64); printf ']%.0s' $(seq 64); printf '}}'; } > deep.json
invalid "deep.json: nested deeper than 64 levels" run deep.json
printf '{"name": "a"} {"name": "b"}' > trail.json
invalid "trail.json: not valid JSON (trailing content" run trail.json
printf '[1, 2]' > arr.json
invalid "arr.json: must be a JSON object" scenario validate arr.json
# a misspelt command or built-in name gets the Python tool's suggestion (keys do not, yet)
invalid "unknown command 'runn' (did you mean run?)" runn
invalid "unknown scenario command 'shw' (did you mean show?)" scenario shw
invalid "benchmrk: no such file, and no built-in scenario of that name (did you mean benchmark?)" run benchmrk

# ---- runs (the interpreter) ----
# A run with --set and no --out (the default DIR out/<name>-<hash>, the run folder's four files,
# scenario.toml and scenario.json read back, summary.json's provenance with the commit), the trace's 13 columns, a
# run's samples and summary, and no temporary folder left are the contract suite's for every CLI
# (tests/cross_language/test_cli_contract.py: test_a_run_with_set_writes_the_folder_named_after_its_overrides_and_replaces_flexarms_outputs,
# test_the_trace_has_the_profile_columns, test_concurrent_runs_into_one_folder_leave_one_whole_run).
# 3: a stopped run replaces an earlier run in the same DIR (the golden head's k = 29), 13 fields a row
mkdir -p out/soft_joint
for f in trace.csv summary.json scenario.toml scenario.json; do echo "an earlier run's" > out/soft_joint/$f; done
expect 3 run3.log run benchmark --set limits.max_deflection=0.02 --set sim.t_final=0.1 --out out/soft_joint --no-plots
check "stopped: summary deflection_limit, 28 steps" grep -q '"steps": 28,' out/soft_joint/summary.json
check "stopped: summary status deflection_limit" grep -q '"status": "deflection_limit"' out/soft_joint/summary.json
check "stopped: 29 samples of 13 fields replace the earlier run" \
    test "$(awk -F, 'NR > 1 && NF == 13' out/soft_joint/trace.csv | wc -l)" -eq 29 -a "$(wc -l < out/soft_joint/trace.csv)" -eq 30
check "stopped: the earlier run's files are all replaced" test -z "$(grep -l "an earlier run's" out/soft_joint/* 2>/dev/null)"
check "stopped: nothing aside or temporary left" test -z "$(ls -A out | grep -v '^soft_joint$')"
check "the short summary and the published files are printed" grep -q "wrote out/soft_joint/trace.csv" run3.log
row="$(sed -n 21p out/soft_joint/trace.csv)"
if awk -F, -v J=0.18531977529302396 -v E=-0.0064504628567560755 \
    '{ dj = $5 - J; de = $7 - E; if (dj < 0) dj = -dj; if (de < 0) de = -de; exit !(dj <= 1e-9 && de <= 1e-9) }' <<<"$row"; then ok
else bad "the k = 19 row differs from the benchmark's golden head: $row"; fi

# 2: the --set rules, validation, a foreign DIR, a failed write: the contract suite's cases for every
# CLI (tests/cross_language/test_cli_contract.py: spec/invalid/cli_cases.json, a folder holding other
# files, a write over the file size limit)
expect 0 show.log scenario show soft_joint
check "show prints the resolved scenario as JSON" grep -q '"name": "soft_joint"' show.log

# 1: an output folder that cannot be made
touch afile
expect 1 nodir.log run --set sim.t_final=0.002 --out afile/sub

# Signals (SIGTERM and SIGINT, to the wrapper and to its process group: exit 143/130, the
# interpreter gone, nothing published, no temporary folder) are the contract suite's, for every CLI:
# tests/cross_language/test_cli_contract.py::test_a_signal_publishes_nothing_and_leaves_no_temporary_file.

echo "test_cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
