"""Deprecated: the co-simulation helpers moved into the package auv_fmu (python/auv_fmu/). This module
re-exports them under their old names for code that still imports `cosim`; new code imports
auv_fmu (auv_fmu.Slave, auv_fmu.master.closed_loop, ...)."""

from auv_fmu.fmu import Slave  # noqa: F401
from auv_fmu.master import (  # noqa: F401
    CONTROLLER_PREFIX,
    MASTERS,
    PLANT_PREFIX,
    closed_loop,
    communication_points,
    open_loop,
    piecewise_constant,
)
from auv_fmu.util import write_csv  # noqa: F401
