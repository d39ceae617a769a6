//! Test masters for the ported Reference FMUs (a dev-dependency of the
//! example crates; no FMU contains it). Both drive an FMU through the C
//! functions that `export_fmu!` defined, as an importer would:
//!
//! * [`co_simulation`]: fmi2DoStep at a fixed communication step from the
//!   start, sampling after every step (what the reference CSVs record), and
//!   stopping where the FMU asks to (fmi2Discard + fmi2Terminated);
//! * [`model_exchange`]: an explicit (forward) Euler master at a fixed solver
//!   step on the grid start + n h, written from the FMI 2.0 standard
//!   (section 3.2.2's pseudo-code): fmi2GetDerivatives, x += h dx,
//!   fmi2SetTime, fmi2SetContinuousStates, fmi2CompletedIntegratorStep, a
//!   sign change of an event indicator or a reached time event ->
//!   fmi2EnterEventMode, the fmi2NewDiscreteStates loop,
//!   fmi2EnterContinuousTimeMode, re-reading states that changed.
//!
//! [`Reference`] reads a reference CSV (`time,<name>,...`).

#![allow(clippy::missing_safety_doc)]

use fmi_export::fmi2::types::*;
use fmi_testing::harness::{callbacks, Log};
use std::ffi::CString;
use std::ptr;

/// The C functions of one FMU these masters call: the export layer's one
/// list of the FMI 2.0 API.
pub use fmi_export::fmi2::api::Fmi2Api as Api;

/// The [`Api`] of the functions `export_fmu!` defined in a module, e.g.
/// `reference_master::api!(dahlquist::__fmi2_exports)`.
#[macro_export]
macro_rules! api {
    ($($m:ident)::+) => {
        ::fmi_export::fmi2_api!($($m)::+)
    };
}

/// A column of the result: a Real or an Integer variable by value reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Column {
    Real(u32),
    Integer(u32),
}

/// A result: the sample times and, per sample, the columns' values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub time: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
    /// The times of the events at which the continuous states changed
    /// (Model Exchange; e.g. the bounces).
    pub state_resets: Vec<f64>,
}

/// A reference result CSV: a header `time,<name>,...` and rows of numbers.
#[derive(Debug, Clone)]
pub struct Reference {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
}

impl Reference {
    pub fn parse(text: &str) -> Reference {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines.next().expect("a header").split(',').map(|s| s.trim().to_string()).collect();
        assert_eq!(header[0], "time", "the first column is time");
        let (mut time, mut rows) = (Vec::new(), Vec::new());
        for line in lines {
            let v: Vec<f64> =
                line.split(',').map(|s| s.trim().parse().unwrap_or_else(|e| panic!("{s:?}: {e}"))).collect();
            assert_eq!(v.len(), header.len(), "row {line:?}");
            time.push(v[0]);
            rows.push(v[1..].to_vec());
        }
        Reference { names: header[1..].to_vec(), time, rows }
    }
}

/// The largest differences (time, per column) between a result and the
/// reference; panics if they do not have the same number of rows.
pub fn max_errors(result: &Trajectory, reference: &Reference) -> (f64, Vec<f64>) {
    assert_eq!(
        result.time.len(),
        reference.time.len(),
        "the result has {} rows, the reference {} (result ends at t = {:?})",
        result.time.len(),
        reference.time.len(),
        result.time.last()
    );
    let dt = result.time.iter().zip(&reference.time).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let mut per = vec![0.0f64; reference.names.len()];
    for (a, b) in result.rows.iter().zip(&reference.rows) {
        for (j, e) in per.iter_mut().enumerate() {
            *e = e.max((a[j] - b[j]).abs());
        }
    }
    (dt, per)
}

/// One instance with its logger; freed on drop.
struct Instance {
    api: Api,
    c: fmi2Component,
    log: Box<Log>,
    _functions: Box<fmi2CallbackFunctions>,
}

impl Instance {
    fn new(api: &Api, guid: &str, kind: fmi2Type) -> Instance {
        let log = Box::<Log>::default();
        let functions = Box::new(callbacks(&log));
        let guid = CString::new(guid).unwrap();
        let c =
            unsafe { (api.instantiate)(c"reference".as_ptr(), kind, guid.as_ptr(), ptr::null(), &*functions, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL: {:?}", log.entries());
        Instance { api: *api, c, log, _functions: functions }
    }

    fn ok(&self, status: fmi2Status, what: &str) {
        assert_eq!(status, 0, "{what} returned {status}: {:?}", self.log.entries());
    }

    fn initialize(&self, start: f64, stop: f64) {
        unsafe {
            self.ok((self.api.setup_experiment)(self.c, 0, 0.0, start, 1, stop), "fmi2SetupExperiment");
            self.ok((self.api.enter_initialization_mode)(self.c), "fmi2EnterInitializationMode");
            self.ok((self.api.exit_initialization_mode)(self.c), "fmi2ExitInitializationMode");
        }
    }

    fn sample(&self, columns: &[Column]) -> Vec<f64> {
        columns
            .iter()
            .map(|col| unsafe {
                match *col {
                    Column::Real(vr) => {
                        let mut x = 0.0;
                        self.ok((self.api.get_real)(self.c, &vr, 1, &mut x), "fmi2GetReal");
                        x
                    }
                    Column::Integer(vr) => {
                        let mut k = 0;
                        self.ok((self.api.get_integer)(self.c, &vr, 1, &mut k), "fmi2GetInteger");
                        k as f64
                    }
                }
            })
            .collect()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) }
    }
}

/// The number of steps of `h` from 0 to `stop` (on the grid n h).
fn steps(stop: f64, h: f64) -> u64 {
    (stop / h).round() as u64
}

/// Co-simulation from 0 to `stop` at the communication step `h`, sampling
/// `columns` at 0 and after every step; ends early where the FMU asks.
pub fn co_simulation(api: &Api, guid: &str, columns: &[Column], stop: f64, h: f64) -> Trajectory {
    let fmu = Instance::new(api, guid, FMI2_CO_SIMULATION);
    fmu.initialize(0.0, stop);
    let mut out = Trajectory::default();
    out.time.push(0.0);
    out.rows.push(fmu.sample(columns));
    for n in 0..steps(stop, h) {
        let t = n as f64 * h;
        let status = unsafe { (api.do_step)(fmu.c, t, h, 1) };
        if status == FMI2_DISCARD {
            let (mut terminated, mut last) = (0, 0.0);
            unsafe {
                fmu.ok((api.get_boolean_status)(fmu.c, FMI2_TERMINATED, &mut terminated), "fmi2GetBooleanStatus");
                fmu.ok((api.get_real_status)(fmu.c, FMI2_LAST_SUCCESSFUL_TIME, &mut last), "fmi2GetRealStatus");
            }
            assert_eq!(terminated, FMI2_TRUE, "fmi2DoStep discarded without fmi2Terminated");
            out.time.push(last);
            out.rows.push(fmu.sample(columns));
            return out;
        }
        fmu.ok(status, &format!("fmi2DoStep({t}, {h})"));
        out.time.push((n + 1) as f64 * h);
        out.rows.push(fmu.sample(columns));
    }
    unsafe { fmu.ok((api.terminate)(fmu.c), "fmi2Terminate") };
    out
}

const FMI2_DISCARD: fmi2Status = 2;

/// What the event iteration ended with.
struct EventEnd {
    terminate: bool,
    states_changed: bool,
    next_event_time: Option<f64>,
}

/// The fmi2NewDiscreteStates loop (in Event Mode).
fn event_iteration(fmu: &Instance) -> EventEnd {
    let mut end = EventEnd { terminate: false, states_changed: false, next_event_time: None };
    for _ in 0..100 {
        let mut info = fmi2EventInfo::default();
        fmu.ok(unsafe { (fmu.api.new_discrete_states)(fmu.c, &mut info) }, "fmi2NewDiscreteStates");
        end.states_changed |= info.values_of_continuous_states_changed != 0;
        end.terminate = info.terminate_simulation != 0;
        end.next_event_time = (info.next_event_time_defined != 0).then_some(info.next_event_time);
        if end.terminate || info.new_discrete_states_needed == 0 {
            return end;
        }
    }
    panic!("the event iteration did not converge in 100 iterations");
}

/// Model Exchange from 0 to `stop` with explicit Euler at the solver step
/// `h` on the grid n h, sampling `columns` at 0 and every `output_interval`
/// (a multiple of `h`) and where the FMU asks to stop; `nx` states, `nz`
/// event indicators. A time event within 1e-9 h of a grid point is handled
/// there, otherwise the step is cut at it.
pub fn model_exchange(
    api: &Api,
    guid: &str,
    columns: &[Column],
    (nx, nz): (usize, usize),
    stop: f64,
    h: f64,
    output_interval: f64,
) -> Trajectory {
    let fmu = Instance::new(api, guid, FMI2_MODEL_EXCHANGE);
    fmu.initialize(0.0, stop);
    let mut out = Trajectory::default();
    // The initial event iteration (Event Mode after initialization).
    let first = event_iteration(&fmu);
    let mut next_event = first.next_event_time;
    out.time.push(0.0);
    out.rows.push(fmu.sample(columns));
    if first.terminate {
        return out;
    }
    unsafe { fmu.ok((api.enter_continuous_time_mode)(fmu.c), "fmi2EnterContinuousTimeMode") };
    let (mut x, mut dx) = (vec![0.0; nx], vec![0.0; nx]);
    let (mut z, mut prez) = (vec![0.0; nz], vec![0.0; nz]);
    unsafe {
        fmu.ok((api.get_continuous_states)(fmu.c, x.as_mut_ptr(), nx), "fmi2GetContinuousStates");
        fmu.ok((api.get_event_indicators)(fmu.c, prez.as_mut_ptr(), nz), "fmi2GetEventIndicators");
    }
    let per_output = steps(output_interval, h).max(1);
    let n_end = steps(stop, h);
    let (mut n, mut t) = (0u64, 0.0f64);
    while n < n_end {
        let grid = (n + 1) as f64 * h;
        let (t_next, on_grid) = match next_event {
            Some(te) if te < grid - 1e-9 * h => (te, false),
            _ => (grid, true),
        };
        unsafe {
            fmu.ok((api.get_derivatives)(fmu.c, dx.as_mut_ptr(), nx), "fmi2GetDerivatives");
            // From a grid point to the next the step is h itself (not the
            // difference of the two times, which may differ in the last bit).
            let dt = if on_grid && t == n as f64 * h { h } else { t_next - t };
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += dt * di;
            }
            t = t_next;
            fmu.ok((api.set_time)(fmu.c, t), "fmi2SetTime");
            fmu.ok((api.set_continuous_states)(fmu.c, x.as_ptr(), nx), "fmi2SetContinuousStates");
            let (mut step_event, mut terminate) = (0, 0);
            fmu.ok(
                (api.completed_integrator_step)(fmu.c, 1, &mut step_event, &mut terminate),
                "fmi2CompletedIntegratorStep",
            );
            assert_eq!(terminate, 0, "fmi2CompletedIntegratorStep asked to terminate");
            fmu.ok((api.get_event_indicators)(fmu.c, z.as_mut_ptr(), nz), "fmi2GetEventIndicators");
            let state_event = prez.iter().zip(&z).any(|(&a, &b)| (a <= 0.0 && b > 0.0) || (a > 0.0 && b <= 0.0));
            prez.copy_from_slice(&z);
            let time_event = next_event.is_some_and(|te| t >= te - 1e-9 * h);
            if state_event || time_event || step_event != 0 {
                fmu.ok((api.enter_event_mode)(fmu.c), "fmi2EnterEventMode");
                let end = event_iteration(&fmu);
                next_event = end.next_event_time;
                if end.terminate {
                    out.time.push(t);
                    out.rows.push(fmu.sample(columns));
                    return out;
                }
                fmu.ok((api.enter_continuous_time_mode)(fmu.c), "fmi2EnterContinuousTimeMode");
                if end.states_changed {
                    out.state_resets.push(t);
                    fmu.ok((api.get_continuous_states)(fmu.c, x.as_mut_ptr(), nx), "fmi2GetContinuousStates");
                }
                fmu.ok((api.get_event_indicators)(fmu.c, prez.as_mut_ptr(), nz), "fmi2GetEventIndicators");
            }
        }
        if on_grid {
            n += 1;
            // Back on the grid, as start + n h.
            t = n as f64 * h;
            if n % per_output == 0 {
                out.time.push(t);
                out.rows.push(fmu.sample(columns));
            }
        }
    }
    unsafe { fmu.ok((api.terminate)(fmu.c), "fmi2Terminate") };
    out
}

/// The columns of the named variables, from the model's table.
pub fn columns<M: fmi_export::FmuModel>(names: &[String]) -> Vec<Column> {
    names
        .iter()
        .map(|name| {
            let v =
                M::info().by_name(name).unwrap_or_else(|| panic!("{} has no variable '{name}'", M::MODEL_IDENTIFIER));
            match v.access {
                fmi_export::Access::Real { .. } => Column::Real(v.value_reference),
                fmi_export::Access::Integer { .. } => Column::Integer(v.value_reference),
                fmi_export::Access::Boolean { .. } => panic!("'{name}' is Boolean"),
            }
        })
        .collect()
}

/// Compare a result with the reference: the same rows (times to 1e-12 s)
/// and every column within `tol`; returns the largest error per column.
pub fn assert_matches(what: &str, result: &Trajectory, reference: &Reference, tol: f64) -> Vec<f64> {
    let (dt, errors) = max_errors(result, reference);
    println!("{what}: {} rows, max |dt| = {dt:e}, max errors {:?} = {errors:?}", result.time.len(), reference.names);
    assert!(dt <= 1e-12, "{what}: sample times differ by up to {dt:e} s");
    for (name, e) in reference.names.iter().zip(&errors) {
        assert!(*e <= tol, "{what}: {name} differs from the reference by up to {e:e} (> {tol:e})");
    }
    errors
}
