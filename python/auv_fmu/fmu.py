"""One FMI 2.0 co-simulation FMU instance through fmpy's FMU2Slave, addressed by variable names.

`Slave` is the project's only FMU wrapper: the case study, the plant doublet, the Monte Carlo study,
the co-simulation check and the tests all use it. It

* opens an .fmu file (extracted to a temporary directory, removed by free()) or an extracted FMU
  directory (shared, e.g. by the tests' session fixtures);
* gets and sets variables of any FMI 2.0 type by name (Real, Integer, Enumeration -- set with
  fmi2SetInteger --, Boolean, String), typed from the model description;
* runs the call sequence: setupExperiment, start values, enter/exit initialization, doStep, reset,
  terminate, freeInstance;
* turns a failed FMI call into an FmiError naming the FMU, the function, the time and the FMU's last
  log message, and an unknown name into a MissingVariable naming the FMU and the variable;
* exposes argtype-free ctypes functions for the master's hot loop (`raw_functions`).

About the logger: fmpy formats the FMU's printf-style messages in a native proxy that keeps ONE
process-wide pointer to the Python logger (fmpy/logging/logging.c: s_logger, set by addLoggerProxy;
fmpy's own default callbacks go through the same proxy). A logger passed per call would leave that
pointer dangling once its callback object dies. So this module installs one logger for the whole
process when it is imported (CALLBACKS): every FMU message of the process, also those of
fmpy.simulate_fmu's default callbacks, lands in LOG, tagged with its instance name.
"""

import ctypes
import itertools
import os
import shutil
import tempfile

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL, FMI2_PENDING = range(6)
FMI2_STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")

# ---------------------------------------------------------------------------
# Process-wide log capture
# ---------------------------------------------------------------------------

LOG = []  # (instance name, status, category, message), oldest first
LOG_LIMIT = 200_000  # when LOG grows past this, its older half is dropped


def _decode(b):
    return b.decode("utf-8", errors="replace") if b else ""


def _log_message(env, instance_name, status, category, message):
    LOG.append((_decode(instance_name), int(status), _decode(category), _decode(message)))
    if len(LOG) > LOG_LIMIT:
        del LOG[: LOG_LIMIT // 2]


_LOGGER_FN = fmi2CallbackLoggerTYPE(_log_message)
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = _LOGGER_FN
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(ctypes.byref(CALLBACKS))  # from now on the proxy's target is _LOGGER_FN, for good


def messages_of(instance_name):
    """[(status, category, message)] logged by the instance of that name, oldest first."""
    return [(s, c, m) for (n, s, c, m) in LOG if n == instance_name]


def last_message_of(instance_name):
    for n, _, _, m in reversed(LOG):
        if n == instance_name:
            return m
    return ""


# ---------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------


class FmuError(Exception):
    """A problem with an FMU or with how it is used, found before or outside an FMI call."""


class MissingVariable(FmuError, LookupError):
    """A variable name the FMU does not have."""


class FmiError(FMICallException):
    """An FMI function returned a status worse than warning (fmpy's FMICallException, with a message
    naming the FMU, the function, the time and the FMU's last log message)."""

    def __init__(self, fmu, function, status, time=None, detail=""):
        label = FMI2_STATUS[status] if 0 <= status < len(FMI2_STATUS) else f"illegal status {status}"
        where = f" at t = {time:.6g} s" if time is not None else ""
        text = f"{fmu}: {function} returned {label}{where}" + (f": {detail}" if detail else "")
        Exception.__init__(self, " ".join(text.split()))  # one line
        self.fmu, self.function, self.status, self.time, self.detail = fmu, function, status, time, detail


# ---------------------------------------------------------------------------
# Values
# ---------------------------------------------------------------------------

_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}


def convert(variable, value):
    """value as the Python type of the FMI variable (Real -> float, Integer/Enumeration -> int,
    Boolean -> bool, String -> str). Strings are parsed (Boolean: true/false/1/0/yes/no/on/off);
    a float that is not integral is refused for an Integer. Raises ValueError."""
    typ = variable.type
    if typ == "Real":
        return float(value)
    if typ in ("Integer", "Enumeration"):
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, str):
            return int(value.strip())
        if isinstance(value, float) and not value.is_integer():
            raise ValueError(f"{variable.name} is {typ}: {value!r} is not an integer")
        return int(value)
    if typ == "Boolean":
        if isinstance(value, str):
            low = value.strip().lower()
            if low not in _TRUE | _FALSE:
                raise ValueError(f"{variable.name} is Boolean: expected true or false, got {value!r}")
            return low in _TRUE
        return bool(value)
    if typ == "String":
        return str(value)
    raise ValueError(f"{variable.name}: unsupported type {typ}")


def start_value(variable):
    """The variable's start value from the model description, typed (None if it has none)."""
    if variable.start is None:
        return None
    return convert(variable, variable.start)


# ---------------------------------------------------------------------------
# The wrapper
# ---------------------------------------------------------------------------

_instance_numbers = itertools.count()


class Slave:
    """One co-simulation instance of an FMI 2.0 FMU, addressed by variable names.

    fmu: path of an .fmu file or of an extracted FMU directory. model_description: the parsed
    description (read from fmu when None). instance_name: the FMI instance name (default: role or
    the model identifier, plus a process-unique number, so that log messages can be told apart).
    role: what the FMU is in a system ("plant", "controller"), used in messages.

    The raw fmpy object is `.fmu` (its methods raise fmpy's FMICallException); the methods here
    raise FmiError (a subclass) with a readable message."""

    def __init__(self, fmu, model_description=None, instance_name=None, role=None, logging_on=False):
        self.path = os.path.abspath(os.fspath(fmu))
        self._tmp = None
        if os.path.isdir(self.path):
            self.unzipdir = self.path
        elif os.path.isfile(self.path):
            self._tmp = tempfile.mkdtemp(prefix="auv_fmu_")
            self.unzipdir = extract(self.path, unzipdir=self._tmp)
        else:
            raise FmuError(f"{role + ' ' if role else ''}FMU {fmu} not found")
        try:
            self.md = model_description or read_model_description(self.path, validate=False)
            ident = self.md.coSimulation.modelIdentifier if self.md.coSimulation else self.md.modelName
            shown = os.path.basename(self.path) if self.path.endswith(".fmu") else ident
            self.role = role
            self.label = f"{role} FMU {shown}" if role else f"FMU {shown}"
            if self.md.fmiVersion != "2.0" or self.md.coSimulation is None:
                raise FmuError(f"{self.label}: not an FMI 2.0 co-simulation FMU")
            self.variables = {v.name: v for v in self.md.modelVariables}
            self.vr = {n: v.valueReference for n, v in self.variables.items()}
            self.name = instance_name or f"{role or ident}#{next(_instance_numbers)}"
            self.forget_messages()
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir, modelIdentifier=ident,
                                 instanceName=self.name)
            try:
                self.fmu.instantiate(callbacks=CALLBACKS, loggingOn=logging_on)
            except Exception as exc:
                raise FmiError(self.label, "fmi2Instantiate", FMI2_ERROR, detail=self.last_message() or str(exc)) \
                    from None
        except BaseException:
            self._remove_tmp()
            raise
        self.freed = False
        self.time = None
        self._raw = None

    # -- variables ---------------------------------------------------------------------------

    def variable(self, name):
        v = self.variables.get(name)
        if v is None:
            raise MissingVariable(f"{self.label} has no variable {name!r}")
        return v

    def names(self, causality=None, variability=None):
        """Variable names in model-description order, optionally of one causality/variability."""
        return [v.name for v in self.md.modelVariables
                if (causality is None or v.causality == causality)
                and (variability is None or v.variability == variability)]

    def start_value(self, name):
        return start_value(self.variable(name))

    def _grouped(self, names):
        groups = {}
        for i, name in enumerate(names):
            v = self.variable(name)
            kind = "Integer" if v.type == "Enumeration" else v.type
            groups.setdefault(kind, []).append((i, v))
        return groups

    def get(self, *names):
        """Values of the named variables, in that order, typed (float, int, bool or str)."""
        if all(self.variables.get(n) is not None and self.variables[n].type == "Real" for n in names):
            return self._fmi("fmi2GetReal", self.fmu.getReal, [self.vr[n] for n in names])
        out = [None] * len(names)
        getters = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger, "Boolean": self.fmu.getBoolean,
                   "String": self.fmu.getString}
        for kind, pairs in self._grouped(names).items():
            if kind not in getters:
                raise FmuError(f"{self.label}: cannot get {pairs[0][1].name} of type {kind}")
            values = self._fmi(f"fmi2Get{kind}", getters[kind], [v.valueReference for _, v in pairs])
            for (i, _), value in zip(pairs, values):
                if kind == "Boolean":
                    value = bool(value)  # fmi2Boolean is an int
                elif kind == "String" and isinstance(value, bytes):
                    value = _decode(value)
                out[i] = value
        return out

    def get1(self, name):
        return self.get(name)[0]

    def set(self, **values):
        self.set_values(values)

    def set_values(self, values):
        """Set {name: value} of any FMI type; values are converted to the variable's type."""
        names = list(values)
        setters = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger, "Boolean": self.fmu.setBoolean,
                   "String": self.fmu.setString}
        for kind, pairs in self._grouped(names).items():
            if kind not in setters:
                raise FmuError(f"{self.label}: cannot set {pairs[0][1].name} of type {kind}")
            try:
                typed = [convert(v, values[names[i]]) for i, v in pairs]
            except (TypeError, ValueError) as exc:
                raise FmuError(f"{self.label}: {exc}") from None
            if kind == "String":
                typed = [s.encode("utf-8") for s in typed]
            self._fmi(f"fmi2Set{kind}", setters[kind], [v.valueReference for _, v in pairs], typed)

    # -- call sequence -----------------------------------------------------------------------

    def setup_experiment(self, start_time=0.0, stop_time=None, tolerance=None):
        self._fmi("fmi2SetupExperiment", self.fmu.setupExperiment, tolerance=tolerance, startTime=start_time,
                  stopTime=stop_time)
        self.time = start_time

    def enter_initialization(self, start_time=0.0, stop_time=None, start_values=None):
        """setupExperiment, the start values, enterInitializationMode (the caller exits it)."""
        self.setup_experiment(start_time, stop_time)
        if start_values:
            self.set_values(start_values)
        self._fmi("fmi2EnterInitializationMode", self.fmu.enterInitializationMode)

    def exit_initialization(self):
        self._fmi("fmi2ExitInitializationMode", self.fmu.exitInitializationMode)

    def initialize(self, start_values=None, start_time=0.0, stop_time=None):
        self.enter_initialization(start_time, stop_time, start_values)
        self.exit_initialization()

    def step(self, t, h):
        self._fmi("fmi2DoStep", self.fmu.doStep, currentCommunicationPoint=t, communicationStepSize=h, _t=t)
        self.time = t + h

    def reset(self):
        """fmi2Reset: back to the instantiated state with the default values."""
        self._fmi("fmi2Reset", self.fmu.reset)
        self.time = None

    def terminate(self):
        self._fmi("fmi2Terminate", self.fmu.terminate)

    def free(self):
        """fmi2FreeInstance (once) and remove the extracted copy this object made."""
        if not self.freed:
            self.freed = True
            self._raw = None
            try:
                self.fmu.freeInstance()
            finally:
                self._remove_tmp()

    def close(self):
        """terminate if the instance allows it, then free."""
        if not self.freed:
            try:
                self.fmu.terminate()
            except Exception:
                pass
            self.free()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- messages and errors -----------------------------------------------------------------

    def messages(self):
        """[(status, category, message)] this instance logged."""
        return messages_of(self.name)

    def last_message(self):
        return last_message_of(self.name)

    def forget_messages(self):
        """Drop what an earlier instance of the same name logged (names are unique by default)."""
        if any(entry[0] == self.name for entry in LOG):
            LOG[:] = [entry for entry in LOG if entry[0] != self.name]

    def error(self, function, status, t=None):
        """The FmiError for a failed call of this instance (with its last log message)."""
        return FmiError(self.label, function, status, t, self.last_message())

    def _fmi(self, function, method, *args, _t=None, **kwargs):
        try:
            return method(*args, **kwargs)
        except FmiError:
            raise
        except FMICallException as exc:
            raise self.error(exc.function or function, exc.status, _t if _t is not None else self.time) from None

    def _remove_tmp(self):
        if self._tmp:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    # -- the master's hot loop -----------------------------------------------------------------

    def raw_functions(self):
        """(component, {"fmi2GetReal", "fmi2SetReal", "fmi2DoStep": ctypes functions}) without
        argtypes (about a third of the call overhead of fmpy's checked ones): call them with ready-made
        ctypes arguments only -- c_void_p component, c_uint arrays, c_size_t, c_double, c_int -- and
        check the returned status yourself."""
        if self._raw is None:
            functions = {}
            for name in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"):
                fn = self.fmu.dll[name]  # a new function object: fmpy's (with argtypes) stays as it is
                fn.restype = ctypes.c_int
                functions[name] = fn
            self._raw = (ctypes.c_void_p(self.fmu.component), functions)
        return self._raw

    def vrs(self, names):
        """A ctypes c_uint array of the value references of the named variables."""
        return (ctypes.c_uint * len(names))(*(self.variable(n).valueReference for n in names))
