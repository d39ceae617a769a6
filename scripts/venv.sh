#!/usr/bin/env bash
# Create (or reuse) the project's Python virtual environment at <repo>/.venv and
# install requirements.txt into it. Idempotent: the install is skipped when the
# stamp file in the venv matches the hash of requirements.txt and the Python version.
#
# Usage: bash scripts/venv.sh        (PYTHON=python3.11 bash scripts/venv.sh to pick the interpreter)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/requirements.txt"
STAMP="$VENV/.requirements.stamp"
PYTHON="${PYTHON:-python3}"

if [ ! -f "$REQ" ]; then
    echo "venv.sh: $REQ not found" >&2
    exit 1
fi

# A venv whose interpreter no longer runs (moved, or its base Python was removed) is rebuilt.
if [ -e "$VENV" ] && ! "$VENV/bin/python" -c 'import sys' >/dev/null 2>&1; then
    echo "venv.sh: $VENV is broken; removing it"
    rm -rf "$VENV"
fi

if [ ! -x "$VENV/bin/python" ]; then
    echo "venv.sh: creating $VENV with $PYTHON ($("$PYTHON" --version 2>&1))"
    "$PYTHON" -m venv "$VENV"
fi

want="$(sha256sum "$REQ" | cut -d' ' -f1) $("$VENV/bin/python" -c 'import sys; print(sys.version.split()[0])')"
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ]; then
    echo "venv.sh: $VENV is up to date with requirements.txt; nothing to install"
    exit 0
fi

echo "venv.sh: installing requirements.txt into $VENV"
rm -f "$STAMP"
"$VENV/bin/python" -m pip install --disable-pip-version-check --no-input -r "$REQ"
echo "$want" > "$STAMP"
echo "venv.sh: done ($("$VENV/bin/python" --version 2>&1))"
