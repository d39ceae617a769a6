#!/usr/bin/env python3
"""Thin wrapper: `.venv/bin/python scripts/monte_carlo.py ARGS` runs `python -m auv_fmu monte-carlo ARGS`
(the code is python/auv_fmu/monte_carlo.py; the package is installed into .venv by scripts/venv.sh)."""

import sys

try:
    from auv_fmu.cli import main
except ImportError as exc:
    sys.exit(f"scripts/monte_carlo.py: the auv_fmu package is not importable ({exc}): run `bash scripts/venv.sh` "
             "and use .venv/bin/python")

if __name__ == "__main__":  # (a spawned worker process, e.g. Dask's, re-imports this file as __mp_main__)
    sys.exit(main(["monte-carlo", *sys.argv[1:]]))
