#!/usr/bin/env bash
# Builds the Java implementation of flexarm, runs its JUnit tests (mvn package), then smoke-tests
# the fat jar. Works from any folder; exits non-zero on any failure.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here/.."

status=0
rm -rf java/target/surefire-reports
# the commit the jar is built from, for its run folders' provenance (none outside a git checkout)
commit="$(git rev-parse HEAD 2>/dev/null || true)"
mvn -q -B -f java/pom.xml -Dflexarm.commit="$commit" package || status=$?

# One plain closing line with the JUnit counts (mvn -q prints none of its own).
reports=(java/target/surefire-reports/TEST-*.xml)
if [[ -e "${reports[0]}" ]]; then
  read -r tests failures errors skipped < <(
    grep -ho '<testsuite [^>]*>' "${reports[@]}" |
    awk '
      function attr(name,   m) {
        if (match($0, name "=\"[0-9]+\"")) { m = substr($0, RSTART, RLENGTH); gsub(/[^0-9]/, "", m); return m + 0 }
        return 0
      }
      { t += attr("tests"); f += attr("failures"); e += attr("errors"); s += attr("skipped") }
      END { print t + 0, f + 0, e + 0, s + 0 }')
  echo "java: $((tests - failures - errors - skipped)) passed, $((failures + errors)) failed, ${skipped} skipped"
fi
if [[ $status -ne 0 ]]; then
  echo "java: mvn package failed (status $status)" >&2
  exit "$status"
fi

# Smoke test of the packaged command line.
jar="$here/target/flexarm.jar"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

out="$(cd "$tmp" && java -jar "$jar" run)"
grep -q 'RMS error  0.005961' <<<"$out"
grep -q 'J_hat      0.237432' <<<"$out"
grep -q 'b_hat      0.026717' <<<"$out"
test -s "$tmp/out/benchmark/trace.csv"
test -s "$tmp/out/benchmark/summary.json"
test "$(head -1 "$tmp/out/benchmark/trace.csv")" = \
  "t,q,q_ref,theta,J_hat,b_hat,error,q_dot,theta_dot,filtered_error,elastic_torque,desired_torque,motor_torque"
java -jar "$jar" scenario list | grep -qx soft_joint
(cd "$tmp" && java -jar "$jar" run soft_joint --set sim.t_final=0.1 --no-plots >/dev/null)
# with --set the default folder is out/<name>-<first 8 hex of SHA-256 of the overrides> (spec/CLI.md)
h="$(printf %s 'sim.t_final=0.1' | sha256sum | cut -c1-8)"
test -s "$tmp/out/soft_joint-$h/trace.csv"
test ! -e "$tmp/out/soft_joint"

rc=0
java -jar "$jar" run --set plant.stiffness=-40 --out "$tmp/invalid" 2>/dev/null || rc=$?
test "$rc" -eq 2
test ! -e "$tmp/invalid"

rc=0
java -jar "$jar" run --set limits.max_deflection=0.001 --out "$tmp/stopped" >/dev/null || rc=$?
test "$rc" -eq 3
test -s "$tmp/stopped/trace.csv"

java -jar "$jar" scenario validate "$here/../spec/scenarios/rich_excitation.toml" >/dev/null
echo "java: jar smoke test ok"
