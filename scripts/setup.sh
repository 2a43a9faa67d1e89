#!/usr/bin/env bash
# Installs what flexarm needs on a Debian machine; idempotent, quick when everything is present.
#   scripts/setup.sh [python] [cpp] [java] [octave] [wolfram] [fmu] [browser] [pinocchio] [all]    (default: python)
#   The Python packages go into a virtual environment inside the project, .venv/ (a Debian system
#   Python refuses installs into itself, PEP 668). PYTHON=/path/to/python uses that one instead.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV="$PWD/.venv"
PYTHON=${PYTHON:-$VENV/bin/python}

# apt-get install and update need root: through sudo when this is not root
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
apt_install() {
  local missing=()
  for pkg in "$@"; do dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "setup: apt-get install ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Pinocchio for the n-joint arm (plant.kind = "flexible_joint"): its PyPI wheels, pinned, into the
# project's environment; cpp/ and python/ find them through `python -m cmeel cmake`. A build
# without them leaves the arm out.
setup_pinocchio() {
  ensure_venv
  "$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore \
    pin==4.1.0 libpinocchio==4.1.0 cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0 example-robot-data==6.0.0
}

setup_cpp() { apt_install g++ make cmake ninja-build ccache libgtest-dev libeigen3-dev nlohmann-json3-dev libtomlplusplus-dev; setup_pinocchio; }

ensure_venv() {
  [ "$PYTHON" = "$VENV/bin/python" ] || return 0   # the caller chose an interpreter
  [ -x "$VENV/bin/python" ] && return 0
  local base=${PYTHON_BASE:-python3}
  command -v "$base" >/dev/null 2>&1 || apt_install python3
  if ! "$base" -m venv "$VENV" >/dev/null 2>&1; then
    rm -rf "$VENV"
    apt_install python3-venv
    "$base" -m venv "$VENV"
  fi
  echo "setup: created the virtual environment .venv (activate it with: . .venv/bin/activate)"
}

setup_python() {
  setup_cpp  # the package compiles the C++ core
  ensure_venv
  "$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore -r requirements.txt
  # Without build isolation the package builds with the pinned scikit-build-core and nanobind of
  # requirements.txt, always from the same paths, so python/build/ is reused: a reinstall with
  # unchanged C++ compiles nothing (with isolation every install compiled the extension again).
  "$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore --no-build-isolation ./python
}

setup_browser() { apt_install chromium-headless-shell; }  # the report's page test opens it headless

setup_java() {
  command -v javac >/dev/null 2>&1 || apt_install default-jdk-headless
  command -v mvn >/dev/null 2>&1 || apt_install maven
}

setup_octave() { apt_install octave liboctave-dev gnuplot-nox fonts-freefont-otf; }

# FMPy (pinned) with its dependencies but not PyPI's cmake, which would shadow the system's cmake;
# numpy and pytest at the versions of requirements.txt.
setup_fmu() {
  setup_cpp
  ensure_venv
  local pip=("$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore)
  "${pip[@]}" --no-deps fmpy==0.3.32
  "${pip[@]}" attrs==26.1.0 Jinja2==3.1.6 lark==1.3.1 lxml==6.2.1 msgpack==1.2.4 nbformat==5.11.1 \
    $(grep -E '^(numpy|pytest)==' requirements.txt)
  # The second importer, fmusim (fmu/third_party/fmusim), against Debian's CVODE, libxml2 and minizip.
  # CVODE: the static libraries and headers of Debian's libsundials-dev, unpacked into the build folder
  # (installing that package pulls in 66 others, MPI, PETSc and Fortran among them: 178 MiB).
  apt_install libxml2-dev libminizip-dev
  local sd=fmu/build/sundials arch
  arch=$(gcc -print-multiarch)
  if [ ! -e "$sd/usr/include/cvode/cvode.h" ]; then
    rm -rf "$sd" && mkdir -p "$sd"
    ( cd "$sd" && { apt-get download -qq libsundials-dev 2>/dev/null || { $SUDO apt-get update -qq && apt-get download -qq libsundials-dev 2>/dev/null; }; } &&
      dpkg -x libsundials-dev_*.deb . && rm -f libsundials-dev_*.deb ) ||
      { echo "setup: could not unpack libsundials-dev for fmusim" >&2; return 1; }
  fi
  cmake -S fmu/third_party/fmusim -B fmu/build/fmusim -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS=-w -DSUNDIALS_INCLUDE="$PWD/$sd/usr/include" \
    -DCVODE_LIBRARY="$PWD/$sd/usr/lib/$arch/libsundials_cvode.a" -DNVECSERIAL_LIBRARY="$PWD/$sd/usr/lib/$arch/libsundials_nvecserial.a" >/dev/null
  cmake --build fmu/build/fmusim >/dev/null
}

setup_wolfram() { ensure_venv; "$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore -r wolfram/requirements.txt; }

targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(python)
for t in "${targets[@]}"; do
  case "$t" in
    all) setup_python; setup_java; setup_octave; setup_wolfram; setup_fmu ;;
    python|cpp|java|octave|wolfram|fmu|browser|pinocchio) "setup_$t" ;;
    *) echo "setup: unknown target '$t' (python cpp java octave wolfram fmu browser pinocchio all)" >&2; exit 2 ;;
  esac
done
