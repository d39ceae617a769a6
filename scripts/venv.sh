#!/usr/bin/env bash
# Create (or reuse) the project's Python virtual environment at <repo>/.venv, install
# requirements.txt into it and the project's package python/ (auv_fmu, the `auv-fmu` command)
# editable. Idempotent: the install is skipped when the stamp file in the venv matches the
# hashes of requirements.txt and python/pyproject.toml and the Python version (an editable
# install sees source changes by itself; a changed pyproject, e.g. entry points, reinstalls).
#
# Usage: bash scripts/venv.sh        (PYTHON=python3.11 bash scripts/venv.sh to pick the interpreter)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/requirements.txt"
PKG="$ROOT/python"
STAMP="$VENV/.requirements.stamp"
PYTHON="${PYTHON:-python3}"

for f in "$REQ" "$PKG/pyproject.toml"; do
    if [ ! -f "$f" ]; then
        echo "venv.sh: $f not found" >&2
        exit 1
    fi
done

# A venv whose interpreter no longer runs (moved, or its base Python was removed) is rebuilt.
if [ -e "$VENV" ] && ! "$VENV/bin/python" -c 'import sys' >/dev/null 2>&1; then
    echo "venv.sh: $VENV is broken; removing it"
    rm -rf "$VENV"
fi

if [ ! -x "$VENV/bin/python" ]; then
    echo "venv.sh: creating $VENV with $PYTHON ($("$PYTHON" --version 2>&1))"
    "$PYTHON" -m venv "$VENV"
fi

want="$(sha256sum "$REQ" | cut -d' ' -f1) $(sha256sum "$PKG/pyproject.toml" | cut -d' ' -f1) $("$VENV/bin/python" -c 'import sys; print(sys.version.split()[0])')"
# the package must also still be importable from this worktree (a moved repo breaks the editable link)
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ] \
        && [ "$("$VENV/bin/python" -c 'import importlib.util as u; print(u.find_spec("auv_fmu").submodule_search_locations[0])' 2>/dev/null)" = "$PKG/auv_fmu" ]; then
    echo "venv.sh: $VENV is up to date with requirements.txt and python/pyproject.toml; nothing to install"
    exit 0
fi

echo "venv.sh: installing requirements.txt and the package python/ (editable) into $VENV"
rm -f "$STAMP"
"$VENV/bin/python" -m pip install --disable-pip-version-check --no-input -r "$REQ"
"$VENV/bin/python" -m pip install --disable-pip-version-check --no-input -e "$PKG"
echo "$want" > "$STAMP"
echo "venv.sh: done ($("$VENV/bin/python" --version 2>&1))"
