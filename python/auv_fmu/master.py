"""The co-simulation master: the closed loop of a plant FMU and a controller FMU, optionally with a
sensors FMU between them (plant -> sensors -> controller -> plant; Gauss-Seidel or Jacobi, any fixed
step), and a fixed-step open loop of one FMU driven by input functions.

closed_loop is the one closed-loop master of the project: the case study, the Monte Carlo study,
the co-simulation check, the benchmark and the tests all run it.
"""

import ctypes
import threading

import numpy as np

from .defaults import DEFAULT_STEP, STOP_TIME
from .fmu import FMI2_WARNING, FmuError, MissingVariable, Slave

PLANT_PREFIX = "plant."
CONTROLLER_PREFIX = "controller."
SENSORS_PREFIX = "sensors."
MEASURED_SUFFIX = "_measured"  # a sensors FMU's output <x>_measured is its measurement of its input <x>
MASTERS = ("gauss-seidel", "jacobi")


def communication_points(start_time, stop_time, step):
    """[start + i*h for i = 0..n-1] + [stop], n = round((stop - start)/h); stop must lie on that grid."""
    if not step > 0:
        raise ValueError(f"the communication step must be positive, got {step!r}")
    n = int(round((stop_time - start_time) / step))
    if n < 1 or abs(start_time + n * step - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise ValueError(f"stop time {stop_time!r} is not start + n*h for h = {step!r}")
    return [start_time + i * step for i in range(n)] + [float(stop_time)]


def normalize_master(master):
    name = master.lower().replace("_", "-")
    if name not in MASTERS:
        raise ValueError(f"master must be one of {MASTERS}, got {master!r}")
    return name


def connections(plant, controller, mapping=None):
    """The connections of the loop, by name: ([(plant output, controller input)], [(controller output,
    plant input)]).

    mapping {controller variable: plant variable} renames controller variables into the plant's
    names: a controller input c is fed from the plant output mapping.get(c, c), a plant input p from
    the controller output that maps to p (or is called p). Controller inputs left unconnected (the
    command y_cmd) keep their start values. plant and controller are Slaves or anything with
    `.variables` {name: fmpy ModelVariable} and `.label`.

    Raises MissingVariable for a mapped name an FMU does not have, FmuError for a mapped pair that is
    not an output/input pair of Reals, ValueError when nothing connects."""
    mapping = dict(mapping or {})
    pv, cv = plant.variables, controller.variables
    for c_name, p_name in mapping.items():
        if c_name not in cv:
            raise MissingVariable(f"{controller.label} has no variable {c_name!r} (mapped to plant {p_name!r})")
        if p_name not in pv:
            raise MissingVariable(f"{plant.label} has no variable {p_name!r} (mapped from controller {c_name!r})")
        c, p = cv[c_name].causality, pv[p_name].causality
        if (c, p) not in (("input", "output"), ("output", "input")):
            raise FmuError(f"cannot connect controller {c_name!r} ({c}) with plant {p_name!r} ({p}): "
                           "a connection joins an output and an input")
    sensors = []
    for v in controller.variables.values():
        if v.causality == "input":
            p_name = mapping.get(v.name, v.name)
            if p_name in pv and pv[p_name].causality == "output":
                sensors.append((p_name, v.name))
    renamed = {}  # plant name -> controller outputs that carry it
    for v in controller.variables.values():
        if v.causality == "output":
            renamed.setdefault(mapping.get(v.name, v.name), []).append(v.name)
    actuators = []
    for v in plant.variables.values():
        if v.causality == "input" and v.name in renamed:
            if len(renamed[v.name]) > 1:
                raise FmuError(f"plant input {v.name!r} would be fed by the controller outputs {renamed[v.name]}: "
                               "map one of them to another name")
            actuators.append((renamed[v.name][0], v.name))
    if not sensors or not actuators:
        raise ValueError(f"nothing to connect: sensors {sensors}, actuators {actuators}")
    for src, dst, src_fmu, dst_fmu in ([(p, c, plant, controller) for p, c in sensors]
                                       + [(c, p, controller, plant) for c, p in actuators]):
        for fmu, name in ((src_fmu, src), (dst_fmu, dst)):
            if fmu.variables[name].type != "Real":
                raise FmuError(f"{fmu.label}: {name} is {fmu.variables[name].type}; connections must be Real")
    return sensors, actuators


def sensor_connections(plant, sensors, controller, mapping=None):
    """The connections of the three-FMU loop plant -> sensors -> controller -> plant, by name:
    (plant_to_sensors [(plant output, sensors input)], sensors_to_controller [(sensors output,
    controller input)], plant_to_controller [(plant output, controller input)], actuators
    [(controller output, plant input)]).

    The two-FMU connections (connections(plant, controller, mapping)) are rerouted: a controller
    input c fed from the plant output p is fed instead from the sensors output p + "_measured" when
    the sensors FMU has the input p and that output (both Real); a plant output the sensors do not
    measure stays connected directly (plant_to_controller). Every Real sensors input named like a
    Real plant output is fed from it (measured even if no controller input reads it); other sensors
    inputs keep their start values. ValueError when the sensors measure none of the controller's
    inputs."""
    plant_sensed, actuators = connections(plant, controller, mapping)
    sv = sensors.variables
    pv = plant.variables

    def real(variables, name, causality):
        v = variables.get(name)
        return v is not None and v.causality == causality and v.type == "Real"

    plant_to_sensors = [(v.name, v.name) for v in sensors.variables.values()
                        if v.causality == "input" and v.type == "Real" and real(pv, v.name, "output")]
    fed = {s_in for _, s_in in plant_to_sensors}
    sensors_to_controller, plant_to_controller = [], []
    for p, c in plant_sensed:
        if p in fed and real(sv, p + MEASURED_SUFFIX, "output"):
            sensors_to_controller.append((p + MEASURED_SUFFIX, c))
        else:
            plant_to_controller.append((p, c))
    if not sensors_to_controller:
        raise ValueError(f"{sensors.label} measures none of the controller's inputs "
                         f"{[c for _, c in plant_sensed]} (expected inputs x and outputs x{MEASURED_SUFFIX})")
    return plant_to_sensors, sensors_to_controller, plant_to_controller, actuators


_TIME_ARGS = {}
_TIME_LOCK = threading.Lock()


def _time_args(times):
    """([c_double(t_i)], [c_double(t_i+1 - t_i)]) for the communication points (a small cache)."""
    key = (times[0], times[-1], len(times))
    args = _TIME_ARGS.get(key)
    if args is None:
        args = ([ctypes.c_double(t) for t in times[:-1]],
                [ctypes.c_double(b - a) for a, b in zip(times[:-1], times[1:])])
        with _TIME_LOCK:
            if len(_TIME_ARGS) > 4:
                _TIME_ARGS.clear()
            _TIME_ARGS[key] = args
    return args


def closed_loop(plant, controller, stop_time=STOP_TIME, step=DEFAULT_STEP, master="gauss-seidel", plant_start=None,
                controller_start=None, mapping=None, progress=None, start_time=0.0, record=None,
                input_schedule=None, plant_schedule=None, sensors=None, sensors_start=None):
    """Fixed-step co-simulation of a plant FMU and a controller FMU, optionally with a sensors FMU
    between them.

    plant, controller (and sensors): .fmu paths (instantiated here and freed at the end) or Slaves
    in the instantiated state (e.g. after reset(); left to the caller afterwards). Connections by
    name (see connections(); mapping renames controller variables into the plant's names): the
    sensors from plant outputs to controller inputs, the actuators (delta_e) from controller outputs
    to plant inputs. Controller inputs that are no plant output (y_cmd) keep their start values (set
    them through controller_start), unless input_schedule drives them.

    sensors: None (the controller reads the plant's true outputs) or a sensors FMU (AuvSensors, or
    any FMU with Real inputs x and outputs x_measured): the loop is then plant -> sensors ->
    controller -> plant (see sensor_connections()): the plant's true outputs feed the sensors'
    inputs of the same names, the sensors' outputs x_measured feed the controller inputs that read
    x, the controller's delta_e the plant. sensors_start: its start values (e.g. a parameter set,
    util.sensors_parameters("sensors-typical"), and the Integer seed), like plant_start.

    input_schedule: None or {controller input: f(t)} for Real controller inputs that no plant output
    feeds (e.g. {"y_cmd": piecewise_constant([(0, 50), (60, 20)])}). The master sets f(t_i) at every
    communication point t_i together with the sensors (so over [t_i, t_i+1] the controller holds
    f(t_i), with either master), and f(t_0) in initialization mode, after controller_start (which it
    overrides). The result holds "controller.<input>": f(t_i) at every communication point.

    plant_schedule: likewise {plant input: f(t)} for Real plant inputs that no controller output
    feeds (e.g. {"w_current": piecewise_constant([(0, 0), (60, 0.5)])}). With either master f(t_i)
    is set at t_i before the plant's outputs are read (an output with direct feedthrough of it, such
    as dy_e of w_current, shows it at once) and held over [t_i, t_i+1]; f(t_0) in initialization
    mode, after plant_start. The result holds "plant.<input>": f(t_i).

    Initialization: the FMUs (plant, sensors, controller) enter initialization mode with their start
    values, the plant's outputs are copied to the sensors' inputs, the sensors' outputs (the
    controller's inputs, without sensors the plant's outputs) to the controller's inputs and the
    controller's outputs to the plant's inputs, then each exits in that order; so the controller's
    reference prefilter starts at rest at the (measured) y_e(0).

    master:
      "gauss-seidel": at each communication point t_i read the plant's outputs, set the controller's
        inputs, read the controller's outputs (delta_e has direct feedthrough, so it reflects the
        sensors at t_i), set the plant's inputs, step plant then controller t_i -> t_i+1.
        With sensors: plant, then sensors, then controller, each reading the freshest outputs:
        read the plant's outputs, set the sensors' inputs, read the sensors' outputs, set the
        controller's inputs, read its outputs, set the plant's inputs, step plant, sensors and
        controller. The sensors have no direct feedthrough: what they output at t_i is their
        measurement of the plant at t_i-1 (AuvSensors with period = h), so the controller acts on
        one-sample-old measurements.
      "jacobi": at t_i read the outputs of all FMUs first, then set the inputs of all, then step
        all. The controller's outputs at t_i were computed with the sensors of t_i-1, so the
        delta_e applied over [t_i, t_i+1] is one step late. With sensors: read plant, sensors and
        controller outputs, then set the sensors' inputs (plant outputs of t_i), the controller's
        (sensors outputs of t_i, i.e. measurements of t_i-1) and the plant's; the delta_e applied
        over [t_i, t_i+1] then reflects the plant at t_i-2.

    Communication points are start_time + i*step (no accumulated rounding); stop_time must lie on
    that grid. step may be any positive size that divides the interval.

    Returns a dict of numpy arrays, one entry per communication point including start and stop:
    "time", then "plant.<output>" for every plant output, "controller.<output>" for every
    controller output and, with sensors, "sensors.<output>" for every sensors output (e.g.
    sensors.y_e_measured beside the true plant.y_e; model-description order; record: a list of such
    keys restricts it). The controller's row at t_i holds what it output at t_i, i.e.
    (Gauss-Seidel) for the sensors of t_i, or (Jacobi) for those of t_i-1: in both cases
    controller.delta_e[i] is the value the plant was given over [t_i, t_i+1]. The sensors' row at
    t_i is what the controller was given at t_i (with Jacobi its delta_e shows it from t_i+1 on).

    progress: None or callable(fraction in [0, 1]), called after initialization (0.0) and after
    every communication step (the last call is 1.0).

    A failed FMI call raises FmiError naming the FMU, the function and the time (with the FMU's
    message); a missing mapped or scheduled variable MissingVariable; a scheduled variable that is no
    unconnected Real input of its FMU FmuError; a schedule entry that is not callable TypeError."""
    master = normalize_master(master)
    times = communication_points(start_time, stop_time, step)
    owned = []
    try:
        if not isinstance(plant, Slave):
            plant = Slave(plant, role="plant")
            owned.append(plant)
        if sensors is not None and not isinstance(sensors, Slave):
            sensors = Slave(sensors, role="sensors")
            owned.append(sensors)
        if not isinstance(controller, Slave):
            controller = Slave(controller, role="controller")
            owned.append(controller)
        return _run(plant, controller, sensors, times, master, plant_start, controller_start, sensors_start, mapping,
                    progress, record, input_schedule, plant_schedule)
    finally:
        for s in reversed(owned):
            s.close()


def scheduled_inputs(inst, fed, input_schedule, feeder="the plant"):
    """The names and functions of input_schedule ({input of inst: f(t)}), checked: each a Real
    input of inst that no connection feeds (fed: the names the connections feed, from feeder),
    each f callable."""
    names, functions = [], []
    fed = set(fed)
    for name, f in dict(input_schedule or {}).items():
        v = inst.variables.get(name)
        if v is None:
            raise MissingVariable(f"{inst.label} has no variable {name!r} (in the input schedule)")
        if v.causality != "input" or v.type != "Real":
            raise FmuError(f"{inst.label}: {name} is a {v.type} {v.causality}; the input schedule drives Real inputs")
        if name in fed:
            raise FmuError(f"{inst.label}: input {name} is fed by {feeder}; it cannot also be scheduled")
        if not callable(f):
            raise TypeError(f"input schedule of {name}: expected a function of time, got {type(f).__name__}")
        names.append(name)
        functions.append(f)
    return names, functions


def _real_outputs(inst):
    return [v.name for v in inst.md.modelVariables if v.causality == "output" and v.type == "Real"]


def _run(plant, ctrl, sens, times, master, plant_start, controller_start, sensors_start, mapping, progress, record,
         input_schedule, plant_schedule):
    n = len(times) - 1
    if sens is None:
        p2s, s2c = [], []
        p2c, actuators = connections(plant, ctrl, mapping)
    else:
        p2s, s2c, p2c, actuators = sensor_connections(plant, sens, ctrl, mapping)
    s_names, s_funcs = scheduled_inputs(ctrl, [c for _, c in p2c + s2c], input_schedule,
                                        "the plant" if sens is None else "the plant or the sensors")
    ps_names, ps_funcs = scheduled_inputs(plant, [p for _, p in actuators], plant_schedule, "the controller")
    p_out, c_out = _real_outputs(plant), _real_outputs(ctrl)
    m_out = _real_outputs(sens) if sens is not None else []
    if record is None:
        p_rec, c_rec, m_rec, s_rec, ps_rec = p_out, c_out, m_out, s_names, ps_names
    else:
        record = list(record)
        bad = [k for k in record if not ((k.startswith(PLANT_PREFIX) and k[len(PLANT_PREFIX):] in p_out + ps_names)
                                         or (k.startswith(CONTROLLER_PREFIX)
                                             and k[len(CONTROLLER_PREFIX):] in c_out + s_names)
                                         or (k.startswith(SENSORS_PREFIX) and k[len(SENSORS_PREFIX):] in m_out))]
        if bad:
            raise MissingVariable(f"cannot record {bad}: not an output of the plant, the controller"
                                  + (" or the sensors" if sens is not None else "") + " (nor a scheduled input)")
        p_rec = [n_ for n_ in p_out if PLANT_PREFIX + n_ in record]
        c_rec = [n_ for n_ in c_out if CONTROLLER_PREFIX + n_ in record]
        m_rec = [n_ for n_ in m_out if SENSORS_PREFIX + n_ in record]
        s_rec = [n_ for n_ in s_names if CONTROLLER_PREFIX + n_ in record]
        ps_rec = [n_ for n_ in ps_names if PLANT_PREFIX + n_ in record]
    # One fmi2GetReal per FMU and step reads into that step's row of the record: first the values
    # the other FMUs are given (in the order of their value references: the plant's, those for the
    # sensors, then those for the controller directly), then the other recorded outputs; so each
    # fmi2SetReal passes a pointer into the row just read.
    p_given = [p for p, _ in p2s] + [p for p, _ in p2c]
    p_read = p_given + [x for x in p_rec if x not in set(p_given)]
    c_read = [c for c, _ in actuators] + [x for x in c_rec if x not in {c for c, _ in actuators}]
    m_read = [m for m, _ in s2c] + [x for x in m_rec if x not in {m for m, _ in s2c}]
    n_ps, n_pc, na, npr, ncr = len(p2s), len(p2c), len(actuators), len(p_read), len(c_read)
    n_sc, nmr = len(s2c), len(m_read)
    p_vr, c_vr = plant.vrs(p_read), ctrl.vrs(c_read)
    pc_vr = ctrl.vrs([c for _, c in p2c])
    a_vr = plant.vrs([p for _, p in actuators])
    rec_p = np.zeros((n + 1, npr))
    rec_c = np.zeros((n + 1, ncr))
    rec_m = np.zeros((n + 1, nmr))
    # row i of a record starts at base + i * stride; prow/crow/mrow are moved from row to row in place
    # (pcrow: the plant's values for the controller, n_ps values into prow)
    p_base, p_stride = rec_p.ctypes.data, rec_p.strides[0]
    c_base, c_stride = rec_c.ctypes.data, rec_c.strides[0]
    m_base, m_stride = rec_m.ctypes.data, rec_m.strides[0]
    pc_offset = n_ps * rec_p.itemsize
    prow, crow, mrow = ctypes.c_void_p(p_base), ctypes.c_void_p(c_base), ctypes.c_void_p(m_base)
    pcrow = ctypes.c_void_p(p_base + pc_offset)
    pc, pf = plant.raw_functions()
    cc, cf = ctrl.raw_functions()
    p_get, p_set, p_step = pf["fmi2GetReal"], pf["fmi2SetReal"], pf["fmi2DoStep"]
    c_get, c_set, c_step = cf["fmi2GetReal"], cf["fmi2SetReal"], cf["fmi2DoStep"]
    n_pc_, na_, npr_, ncr_ = (ctypes.c_size_t(k) for k in (n_pc, na, npr, ncr))
    if sens is not None:
        mc, mf = sens.raw_functions()
        m_get, m_set, m_step = mf["fmi2GetReal"], mf["fmi2SetReal"], mf["fmi2DoStep"]
        ps_vr, m_vr = sens.vrs([s_in for _, s_in in p2s]), sens.vrs(m_read)
        sc_vr = ctrl.vrs([c for _, c in s2c])
        n_ps_, n_sc_, nmr_ = (ctypes.c_size_t(k) for k in (n_ps, n_sc, nmr))
    t_args, h_args = _time_args(times)
    true_ = ctypes.c_int(1)
    def scheduled_setter(slave, inst, set_real, names, funcs):
        """(rec, set_at): one fmi2SetReal of f(t_i) per step for the scheduled inputs `names`, each
        value recorded in rec[i]."""
        rec = np.zeros((n + 1, len(names)))
        vr, buf, count = slave.vrs(names), (ctypes.c_double * max(len(names), 1))(), ctypes.c_size_t(len(names))

        def set_at(i):
            t = times[i]
            for k, f in enumerate(funcs):
                buf[k] = rec[i, k] = float(f(t))
            s = set_real(inst, vr, count, buf)
            if s > FMI2_WARNING:
                raise slave.error("fmi2SetReal", s, t)
        return rec, set_at

    # the scheduled inputs of the controller (rec_s) and of the plant (rec_ps)
    nsch, npsch = len(s_names), len(ps_names)
    rec_s, set_scheduled = scheduled_setter(ctrl, cc, c_set, s_names, s_funcs)
    rec_ps, set_plant_scheduled = scheduled_setter(plant, pc, p_set, ps_names, ps_funcs)

    def check(inst, function, status, t):
        if status > FMI2_WARNING:
            raise inst.error(function, status, t)

    # the sensors' part of a communication point (None without sensors): read_sensors reads their
    # outputs into mrow, feed_sensors gives them the plant's outputs of prow, feed_controller gives
    # the controller the sensors' outputs of mrow
    def read_sensors(t):
        check(sens, "fmi2GetReal", m_get(mc, m_vr, nmr_, mrow), t)

    def feed_sensors(t):
        check(sens, "fmi2SetReal", m_set(mc, ps_vr, n_ps_, prow), t)

    def feed_controller(t):
        check(ctrl, "fmi2SetReal", c_set(cc, sc_vr, n_sc_, mrow), t)

    stop_time = times[-1]
    plant.enter_initialization(times[0], stop_time, plant_start)
    if sens is not None:
        sens.enter_initialization(times[0], stop_time, sensors_start)
    ctrl.enter_initialization(times[0], stop_time, controller_start)
    t0 = times[0]
    if nsch:
        set_scheduled(0)
    if npsch:
        set_plant_scheduled(0)
    check(plant, "fmi2GetReal", p_get(pc, p_vr, npr_, prow), t0)
    if sens is not None:
        feed_sensors(t0)
        read_sensors(t0)
        feed_controller(t0)
    if n_pc:
        check(ctrl, "fmi2SetReal", c_set(cc, pc_vr, n_pc_, pcrow), t0)
    check(ctrl, "fmi2GetReal", c_get(cc, c_vr, ncr_, crow), t0)
    check(plant, "fmi2SetReal", p_set(pc, a_vr, na_, crow), t0)
    plant.exit_initialization()
    if sens is not None:
        sens.exit_initialization()
    ctrl.exit_initialization()

    if progress:
        progress(0.0)
    gauss_seidel = master == "gauss-seidel"
    sensed = sens is not None
    for i in range(n + 1):
        t = times[i]
        prow.value = p_base + i * p_stride
        pcrow.value = prow.value + pc_offset
        crow.value = c_base + i * c_stride
        if sensed:
            mrow.value = m_base + i * m_stride
        if npsch and i > 0:  # (row 0: set in initialization)
            set_plant_scheduled(i)
        s = p_get(pc, p_vr, npr_, prow)
        if s > FMI2_WARNING:
            raise plant.error("fmi2GetReal", s, t)
        if gauss_seidel:
            if sensed:  # the sensors take the plant's outputs of t_i; they output (no feedthrough) those of t_i-1
                feed_sensors(t)
                read_sensors(t)
            if nsch and i > 0:  # (row 0: set in initialization)
                set_scheduled(i)
            if sensed:
                feed_controller(t)
            if n_pc:
                s = c_set(cc, pc_vr, n_pc_, pcrow)
                if s > FMI2_WARNING:
                    raise ctrl.error("fmi2SetReal", s, t)
            s = c_get(cc, c_vr, ncr_, crow)
            if s > FMI2_WARNING:
                raise ctrl.error("fmi2GetReal", s, t)
        else:
            if sensed:
                read_sensors(t)
            s = c_get(cc, c_vr, ncr_, crow)
            if s > FMI2_WARNING:
                raise ctrl.error("fmi2GetReal", s, t)
            if i < n:
                if sensed:
                    feed_sensors(t)
                    feed_controller(t)
                if n_pc:
                    s = c_set(cc, pc_vr, n_pc_, pcrow)
                    if s > FMI2_WARNING:
                        raise ctrl.error("fmi2SetReal", s, t)
                if nsch and i > 0:
                    set_scheduled(i)
            elif nsch:  # the last row: recorded, not applied to any step
                rec_s[i] = [float(f(t)) for f in s_funcs]
        if i == n:
            break
        s = p_set(pc, a_vr, na_, crow)
        if s > FMI2_WARNING:
            raise plant.error("fmi2SetReal", s, t)
        s = p_step(pc, t_args[i], h_args[i], true_)
        if s > FMI2_WARNING:
            raise plant.error("fmi2DoStep", s, t)
        if sensed:
            s = m_step(mc, t_args[i], h_args[i], true_)
            if s > FMI2_WARNING:
                raise sens.error("fmi2DoStep", s, t)
        s = c_step(cc, t_args[i], h_args[i], true_)
        if s > FMI2_WARNING:
            raise ctrl.error("fmi2DoStep", s, t)
        if progress:
            progress((i + 1) / n)
    plant.time = ctrl.time = times[-1]
    if sensed:
        sens.time = times[-1]

    result = {"time": np.array(times)}
    for name in p_rec:
        result[PLANT_PREFIX + name] = rec_p[:, p_read.index(name)].copy()
    for name in c_rec:
        result[CONTROLLER_PREFIX + name] = rec_c[:, c_read.index(name)].copy()
    for name in s_rec:
        result[CONTROLLER_PREFIX + name] = rec_s[:, s_names.index(name)].copy()
    for name in ps_rec:
        result[PLANT_PREFIX + name] = rec_ps[:, ps_names.index(name)].copy()
    for name in m_rec:
        result[SENSORS_PREFIX + name] = rec_m[:, m_read.index(name)].copy()
    return result


# ---------------------------------------------------------------------------
# Open loop
# ---------------------------------------------------------------------------


def piecewise_constant(schedule):
    """schedule: [(t_switch, value), ...] sorted; returns u(t), right-continuous."""
    times = [t for t, _ in schedule]
    values = [v for _, v in schedule]

    def u(t):
        value = values[0]
        for ts, v in zip(times, values):
            if ts <= t + 1e-9:
                value = v
        return value

    return u


def open_loop(slave, inputs, stop_time, step_size, outputs=None, start_time=0.0):
    """Drive an initialized Slave with input functions {name: u(t)} held over each step.

    Returns a dict of numpy arrays: "time", each input (the value applied from that time on; the
    last row repeats the last applied value) and each output (default: all Real outputs)."""
    outputs = outputs or slave.names("output")
    n = int(round((stop_time - start_time) / step_size))
    times = [start_time + i * step_size for i in range(n + 1)]
    rec = {name: [] for name in ["time"] + list(inputs) + list(outputs)}
    applied = {}
    for i, t in enumerate(times):
        if i < n:
            applied = {name: u(t) for name, u in inputs.items()}
            slave.set_values(applied)
        rec["time"].append(t)
        for name in inputs:
            rec[name].append(applied[name])
        for name, value in zip(outputs, slave.get(*outputs)):
            rec[name].append(value)
        if i < n:
            slave.step(t, times[i + 1] - t)
    return {k: np.array(v) for k, v in rec.items()}
