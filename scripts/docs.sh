#!/usr/bin/env bash
# Build the documentation site into docs/_build/html (Sphinx, myst-parser, numpydoc,
# sphinx-gallery), warnings as errors. Installs the package with the `docs` extra into .venv
# first (scripts/setup.sh docs) unless HMICRO_DOCS_NO_SETUP=1 (the package is installed).
# Usage: scripts/docs.sh [extra sphinx-build options]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${HMICRO_DOCS_NO_SETUP:-0}" != 1 ]; then
  bash scripts/setup.sh docs
fi
export MPLBACKEND=Agg
start=$(date +%s)
.venv/bin/python -m sphinx -W --keep-going -b html -j 1 docs docs/_build/html "$@"
echo "docs: built docs/_build/html in $(( $(date +%s) - start )) s" >&2
