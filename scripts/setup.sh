#!/usr/bin/env bash
# Installs what flexarm needs on a Debian machine; idempotent, quick when everything is present.
#   scripts/setup.sh [python] [run] [arm] [cpp] [java] [octave] [wolfram] [fmu] [browser] [pinocchio] [all]    (default: python)
#   python: everything the Python package and its tests need, the n-joint arm included (make test, CI).
#   run: only what a run needs, the core without the arm (make run); arm then adds the arm (make arm).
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
  step "apt-get install ${missing[*]} (system packages; usually under a minute)"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  step_done
}

# Each step that takes time says what it does and how long it usually takes (on a 2-core machine),
# then how long it took.
step() { STEP_START=$SECONDS; echo "setup: $*"; }
step_done() { echo "setup:   done in $((SECONDS - STEP_START)) s"; }
PIP_INSTALL=(-m pip install -q --disable-pip-version-check --root-user-action=ignore)
# Eigen's headers for the Python package, from the same wheel prefix with or without Pinocchio, so
# that adding the arm (make arm) leaves the compiled core as it is.
EIGEN_WHEEL=cmeel-eigen==3.4.1

# Pinocchio for the n-joint arm (plant.kind = "flexible_joint"): its PyPI wheels, pinned, into the
# project's environment; cpp/ and python/ find them through `python -m cmeel cmake`. A build
# without them leaves the arm out.
setup_pinocchio() {
  ensure_venv
  local fresh=0
  "$PYTHON" -m pip show -q libpinocchio >/dev/null 2>&1 || { fresh=1; step "installing Pinocchio's wheels (pin, libpinocchio, ...): usually 20-40 s"; }
  "$PYTHON" "${PIP_INSTALL[@]}" pin==4.1.0 libpinocchio==4.1.0 "$EIGEN_WHEEL" cmeel-urdfdom-headers==3.0.0 example-robot-data==6.0.0
  [ $fresh -eq 0 ] || step_done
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

# Installs the Python packages of a requirements file; when one of the packages it names after the
# message is missing (a fresh environment), says what it is doing first.
# PIP_EXTRA: more options for pip (make run's setup skips compiling every module to bytecode, which
# is most of pip's CPU time: Python compiles what a run imports when it first imports it).
pip_requirements() {
  local file=$1 what=$2 fresh=0
  shift 2
  "$PYTHON" -m pip show -q "$@" >/dev/null 2>&1 || { fresh=1; step "$what"; }
  "$PYTHON" "${PIP_INSTALL[@]}" ${PIP_EXTRA:-} -r "$file" "$EIGEN_WHEEL"
  [ $fresh -eq 0 ] || step_done
}

# Builds and installs the package. Without build isolation it builds with the pinned
# scikit-build-core and nanobind of requirements-run.txt, always from the same paths, so python/build/
# is reused: a reinstall with unchanged C++ compiles nothing (with isolation every install compiled
# the extension again). With Pinocchio's wheels installed the arm is built too (_pinocchio).
build_package() {
  step "$1"
  "$PYTHON" "${PIP_INSTALL[@]}" --no-build-isolation ./python
  step_done
}

setup_python() {
  setup_cpp  # the package compiles the C++ core, and the arm on Pinocchio
  ensure_venv
  pip_requirements requirements.txt "installing the Python packages of the package, its tests and notebooks (requirements.txt): usually 1-2 min on a fresh machine" \
    numpy pytest hypothesis pandas ipykernel
  build_package "building flexarm with the n-joint arm (C++: the core and, on Pinocchio, the arm): usually 3-4 min on 2 cores the first time, seconds when nothing changed"
}

# make run: what a run needs and the core without the arm.
setup_run() {
  apt_install g++ cmake ninja-build
  ensure_venv
  PIP_EXTRA=--no-compile pip_requirements requirements-run.txt "installing the Python packages a run needs (requirements-run.txt: numpy, scipy, matplotlib, ...): usually 20-40 s on a fresh machine" \
    numpy scipy matplotlib pyarrow
  build_package "building flexarm (C++: the core, 5 files, and nanobind, 10, compiled side by side; the n-joint arm is left for make arm): usually 1-2 min on 2 cores the first time, seconds when nothing changed"
}

# make arm: the n-joint arm added to the package (Pinocchio's wheels, then its C++; the core is not
# compiled again).
setup_arm() {
  apt_install g++ cmake ninja-build
  ensure_venv
  PIP_EXTRA=--no-compile pip_requirements requirements-run.txt "installing the Python packages a run needs (requirements-run.txt)" numpy scipy matplotlib pyarrow
  setup_pinocchio
  build_package "building the n-joint arm on Pinocchio (C++, at most about 6 min of CPU; its loop and its dynamics, one file each, take the longest): usually under 4 min on 2 idle cores, seconds when built"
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
    $(grep -h -E '^(numpy|pytest)==' requirements-run.txt requirements.txt)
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
    python|run|arm|cpp|java|octave|wolfram|fmu|browser|pinocchio) "setup_$t" ;;
    *) echo "setup: unknown target '$t' (python run arm cpp java octave wolfram fmu browser pinocchio all)" >&2; exit 2 ;;
  esac
done
