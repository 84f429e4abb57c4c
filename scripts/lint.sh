#!/usr/bin/env bash
# Lint: ruff (Python: check and format check) and fortitude (Fortran), with the rules in
# pyproject.toml. Installs the `lint` extra's tools into .venv when they are missing.
# HMICRO_LINT_FORMAT=0 skips `ruff format --check` (the tree is not formatted yet).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
if ! "$PY" -m ruff --version >/dev/null 2>&1 || ! "$PY" -m fortitude --version >/dev/null 2>&1; then
  "$PY" -m pip install -q "ruff>=0.6" "fortitude-lint>=0.7"
fi
status=0
echo "lint: ruff check" >&2
"$PY" -m ruff check . || status=1
if [ "${HMICRO_LINT_FORMAT:-1}" != 0 ]; then
  echo "lint: ruff format --check" >&2
  "$PY" -m ruff format --check . || status=1
fi
echo "lint: fortitude check" >&2
"$PY" -m fortitude check fortran tests/abaqus || status=1
exit $status
