#!/usr/bin/env bash
# Set up hmicro from a fresh checkout: gfortran (Debian package) if missing, a virtual
# environment in .venv, and the package built with meson-python and f2py.
# Usage: scripts/setup.sh [extras]   e.g. scripts/setup.sh plot   or   scripts/setup.sh test
set -euo pipefail
cd "$(dirname "$0")/.."
extras="${1:-plot}"

# System packages from Debian: gfortran always; for the tests also what building CalculiX
# from Debian's source package needs (the CalculiX tests link our UMAT into ccx).
need=()
command -v gfortran >/dev/null 2>&1 || need+=(gfortran)
if [ "$extras" = test ]; then
  for pkg in make gcc dpkg-dev libarpack2-dev libspooles-dev liblapack-dev; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
  done
fi
if [ ${#need[@]} -gt 0 ]; then
  echo "setup: installing from Debian's packages: ${need[*]}" >&2
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo apt-get update -qq
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  elif ! command -v gfortran >/dev/null 2>&1; then
    echo "setup: cannot install without root; run:  sudo apt-get install ${need[*]}" >&2
    exit 1
  else
    echo "setup: without root the CalculiX tests will be skipped; to run them:" >&2
    echo "       sudo apt-get install ${need[*]}" >&2
  fi
fi

PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
# Build dependencies are installed into .venv once, and the package is built against them
# (no isolated build environment to download again on every install).
.venv/bin/python -m pip install -q "meson-python>=0.16" "meson>=1.1" ninja "numpy>=2.0"
# The test extra also builds hmicro._testing (benchmark loops, speed references, test hooks:
# meson option -Dtesting=true); a normal install does not need it.
build_args=()
[ "$extras" = test ] && build_args=(-Csetup-args=-Dtesting=true)
.venv/bin/python -m pip install -q --no-build-isolation ${build_args[@]+"${build_args[@]}"} ".[${extras}]"
if [ "$extras" = test ]; then
  # OOFEM for tests/hosts/test_oofem.py: only a pre-release is on the index (2.6.0.dev1, a wheel for
  # CPython 3.11 on manylinux x86_64), so it must be asked for with --pre.
  .venv/bin/python -m pip install -q --pre "oofem>=2.6.0.dev1" ||
    echo "setup: no oofem wheel for this Python/platform; the OOFEM tests will be skipped" >&2
  # Kratos Multiphysics with its GeoMechanicsApplication for tests/hosts/test_kratos.py (wheels
  # on PyPI, about 275 MB): the UMAT and the PLAXIS-format UDSM in a geotechnical code. Pinned:
  # docs/hosts/kratos.md lists the facts of 10.4.4 that hmicro.fe.kratos relies on.
  .venv/bin/python -m pip install -q KratosMultiphysics==10.4.4 \
      KratosGeoMechanicsApplication==10.4.4 KratosStructuralMechanicsApplication==10.4.4 \
      KratosLinearSolversApplication==10.4.4 ||
    echo "setup: no Kratos wheels for this Python/platform; the Kratos tests will be skipped" >&2
fi
echo "setup: hmicro installed in $(pwd)/.venv" >&2
