#!/usr/bin/env bash
# Builds the Python package's sdist and wheel into dist/ and checks that the wheel installs into a
# fresh virtual environment and runs the lesson's benchmark there. The sdist is self-contained: it
# carries the C++ core headers and spec/'s schema and scenarios (python/_vendor/), and the wheel is
# built from the unpacked sdist, so a missing file fails here; installing the sdist would compile
# the same sources the same way a second time, so only the wheel is installed. Needs Eigen 3.3+
# (libeigen3-dev).
#
# What it costs, and why (CPU, 2 cores): the wheel's compile of the core is most of it and is not
# shared with the package that scripts/setup.sh built (that build reads the core from cpp/ and Eigen
# and nanobind from .venv; the sdist's from _vendor/, the system and its own build environment, so no
# compile line is the same and ccache cannot help). The rest is kept small: the sdist (a file copy)
# is made with the build backend already in the project's environment, and only the wheel is built
# in an isolated environment (that build proves pyproject.toml's build requirements are whole); the
# fresh environment gets no pip of its own (the project's pip installs into it with --python) and
# pip does not byte-compile the dependencies (most of an install's CPU time; Python compiles what a
# run imports), while the package's own modules are byte-compiled, so a module that does not
# compile fails here.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PYTHON=${PYTHON:-$PWD/.venv/bin/python}
PIP=(--disable-pip-version-check install -q --root-user-action=ignore)

rm -rf python/_vendor dist
mkdir -p python/_vendor/cpp python/_vendor/spec
cp -r cpp/include python/_vendor/cpp/
cp -r spec/schema spec/scenarios python/_vendor/spec/
"$PYTHON" -m pip "${PIP[@]}" build==1.2.2.post1
"$PYTHON" -m build --sdist --no-isolation --outdir dist python >/dev/null
rm -rf python/_vendor
listing=$(tar -tzf dist/*.tar.gz)
! grep -q "^[^/]*/build/" <<<"$listing" || { echo "dist: the sdist holds a build folder (python/build/)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tar -xzf dist/*.tar.gz -C "$work"
unpacked=("$work"/flexarm-*/)
[ ${#unpacked[@]} -eq 1 ] && [ -f "${unpacked[0]}pyproject.toml" ] || { echo "dist: the sdist does not unpack to one project folder" >&2; exit 1; }
"$PYTHON" -m build --wheel --outdir dist "${unpacked[0]}" >/dev/null   # the wheel from the unpacked sdist
ls dist

for artefact in dist/*.whl; do
  env="$work/env-$(basename "$artefact")"
  "$PYTHON" -m venv --without-pip "$env"
  "$PYTHON" -m pip --python "$env/bin/python" "${PIP[@]}" --no-compile "$artefact"
  "$env/bin/python" -m compileall -q "$("$env/bin/python" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')/flexarm"
  out=$(cd "$work" && "$env/bin/python" -m flexarm run --no-plots --out "$work/out")
  grep -q "RMS tracking error  0.005961 rad" <<<"$out" || { echo "dist: $artefact: wrong benchmark output" >&2; echo "$out" >&2; exit 1; }
  (cd "$work" && "$env/bin/python" -m flexarm run soft_joint --no-plots --out "$work/soft" >/dev/null)
  echo "dist: $(basename "$artefact") installs and runs the benchmark"
done
