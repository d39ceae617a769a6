#!/usr/bin/env python3
"""Thin wrapper: `.venv/bin/python scripts/plant_doublet.py ARGS` runs `python -m auv_fmu doublet ARGS`
(the code is python/auv_fmu/doublet.py; the package is installed into .venv by scripts/venv.sh)."""

import sys

try:
    from auv_fmu.cli import main
except ImportError as exc:
    sys.exit(f"scripts/plant_doublet.py: the auv_fmu package is not importable ({exc}): run `bash scripts/venv.sh` "
             "and use .venv/bin/python")

if __name__ == "__main__":  # (a spawned worker process, e.g. Dask's, re-imports this file as __mp_main__)
    sys.exit(main(["doublet", *sys.argv[1:]]))
