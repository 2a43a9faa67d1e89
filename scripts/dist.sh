#!/usr/bin/env bash
# Builds the Python package's sdist and wheel into dist/ and checks that the wheel installs into a
# fresh virtual environment and runs the lesson's benchmark there. The sdist is self-contained: it
# carries the C++ core headers and spec/'s schema and scenarios (python/_vendor/), and the wheel is
# built from the unpacked sdist, so a missing file fails here; installing the sdist would compile
# the same sources the same way a second time, so only the wheel is installed. Needs Eigen 3.3+
# (libeigen3-dev).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PYTHON=${PYTHON:-$PWD/.venv/bin/python}

rm -rf python/_vendor dist
mkdir -p python/_vendor/cpp python/_vendor/spec
cp -r cpp/include python/_vendor/cpp/
cp -r spec/schema spec/scenarios python/_vendor/spec/
"$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore build==1.2.2.post1
"$PYTHON" -m build --outdir dist python >/dev/null   # the sdist, then the wheel from the unpacked sdist
rm -rf python/_vendor
ls dist

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ls dist/*.tar.gz >/dev/null
for artefact in dist/*.whl; do
  env="$work/env-$(basename "$artefact")"
  "$PYTHON" -m venv "$env"
  "$env/bin/python" -m pip install -q --disable-pip-version-check --root-user-action=ignore "$artefact"
  out=$(cd "$work" && "$env/bin/python" -m flexarm run --no-plots --out "$work/out")
  grep -q "RMS tracking error  0.005961 rad" <<<"$out" || { echo "dist: $artefact: wrong benchmark output" >&2; echo "$out" >&2; exit 1; }
  (cd "$work" && "$env/bin/python" -m flexarm run soft_joint --no-plots --out "$work/soft" >/dev/null)
  echo "dist: $(basename "$artefact") installs and runs the benchmark"
done
