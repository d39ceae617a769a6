"""Tooling for the AUV depth-control FMUs (AuvDepthPlant, NnDepthController).

Modules: fmu (the FMU wrapper Slave), master (closed_loop, open_loop), defaults (the shared settings
and criteria), metrics (judge_run: a run's figures), figures, and the tools run by `python -m auv_fmu`
/ `auv-fmu`: case_study, doublet, mission, monte_carlo, check, bench_cosim.
"""

from .fmu import FmiError, FmuError, MissingVariable, Slave  # noqa: F401
from .master import closed_loop, open_loop  # noqa: F401

__version__ = "0.1.0"
