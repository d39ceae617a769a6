#!/usr/bin/env bash
# Install the Debian packages the project's commands need and a fresh machine lacks.
# Each is checked first; only the missing ones are installed (apt-get, as root or
# through sudo). Called by scripts/test-all.sh and scripts/main-job.sh.
#
# Usage: bash scripts/system-packages.sh test|main
#   main: what the main job needs (python3 venv support)
#   test: that, plus libclang-dev (bindgen of the `fmi` crate, the independent Rust
#         importer of packaging's tests), valgrind (scripts/sanitize.sh) and libtbb12
#         (Ecos, the ecospy importer of the Python tests), libatomic1 (libcosim, through libcosimpy), binutils (objdump: glibc symbol versions)
set -euo pipefail

purpose="${1:-test}"
need=()

installed() {
    dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

# Debian's python3 has no ensurepip (so no 'python3 -m venv') without the venv package.
if ! python3 -c 'import ensurepip, venv' >/dev/null 2>&1; then
    need+=(python3-venv)
fi
if [ "$purpose" = test ]; then
    for pkg in libclang-dev valgrind libtbb12 libatomic1 binutils; do
        installed "$pkg" || need+=("$pkg")
    done
fi

if [ "${#need[@]}" -eq 0 ]; then
    echo "system-packages: all present ($purpose)"
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "system-packages: missing ${need[*]} and no apt-get on this machine: install them by hand" >&2
    exit 2
fi
sudo=()
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        sudo=(sudo)
    else
        echo "system-packages: missing ${need[*]}; not root and no sudo: run 'apt-get install ${need[*]}' as root" >&2
        exit 2
    fi
fi
echo "system-packages: installing ${need[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update
"${sudo[@]}" apt-get install -y --no-install-recommends "${need[@]}"
