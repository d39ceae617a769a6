"""python -m auv_fmu SUBCOMMAND ... (see auv_fmu.cli)."""

import sys

from .cli import main

if __name__ == "__main__":  # not when a spawned worker process re-imports the parent's __main__
    sys.exit(main())
