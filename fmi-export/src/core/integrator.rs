//! Co-simulation of a continuous model: the layer's fixed-step integrators
//! over the model's Model Exchange hooks (as the Reference FMUs'
//! `cosimulation.c` does), so a model writes its equations once.

use crate::core::model::{CoSimulation, FmuModel, ModelError, StepOutputs};

/// The most solver steps one communication step may take, so that an absurd
/// step is refused at once instead of blocking the master for minutes.
pub const MAX_SOLVER_STEPS: f64 = 1e6;

/// Reference FMUs' `isClose`: equal within 1e-5, absolutely or relatively.
#[inline]
fn is_close(a: f64, b: f64) -> bool {
    const EPSILON: f64 = 1.0e-5;
    let d = (a - b).abs();
    // (The larger magnitude; a NaN makes d NaN and the result false either way.)
    let (a, b) = (a.abs(), b.abs());
    d <= EPSILON || d <= EPSILON * if a > b { a } else { b }
}

/// What the integrator keeps between communication steps (saved with the
/// FMU state): the solver's own clock and the event indicators' last signs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolverState {
    /// Euler: the number of solver steps since the start time; the solver
    /// time is start + steps * step, as in the Reference FMUs.
    pub steps: u64,
    /// The solver's time (Euler: on its grid, at most the communication point).
    pub time: f64,
    /// Event indicators after the last solver step.
    pub previous_indicators: Vec<f64>,
    /// The model asked to stop the simulation (fmi2GetBooleanStatus(fmi2Terminated)).
    pub terminate_requested: bool,
}

impl SolverState {
    pub fn new<M: FmuModel>() -> Self {
        SolverState { previous_indicators: vec![0.0; M::EVENT_INDICATORS], ..Default::default() }
    }
}

/// Scratch vectors of the integrators, allocated once per instance so that
/// stepping allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    x0: Vec<f64>,
    x: Vec<f64>,
    /// An RK4 stage's state.
    stage: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    z: Vec<f64>,
}

impl Workspace {
    pub fn new<M: FmuModel>() -> Self {
        let n = M::info().n_states();
        Workspace {
            x0: vec![0.0; n],
            x: vec![0.0; n],
            stage: vec![0.0; n],
            k1: vec![0.0; n],
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            z: vec![0.0; M::EVENT_INDICATORS],
        }
    }
}

/// How a communication step of a continuous model ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepEnd {
    /// The communication point was reached.
    Completed,
    /// The model asked to terminate at the solver time (fmi2Discard).
    Terminated,
}

/// Start of co-simulation (fmi2ExitInitializationMode): the solver clock at
/// the start time and the event indicators' initial signs.
pub fn start<M: FmuModel>(model: &mut M, solver: &mut SolverState, start_time: f64) {
    solver.steps = 0;
    solver.time = start_time;
    solver.terminate_requested = false;
    model.set_time(start_time);
    model.event_indicators(&mut solver.previous_indicators);
}

#[inline]
fn check_finite(x: &[f64]) -> Result<(), ModelError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(non_finite())
    }
}

#[cold]
fn non_finite() -> ModelError {
    ModelError("the continuous state became non-finite".into())
}

/// Advance `model` from the communication point `t` by `h` with the
/// method of `M::CO_SIMULATION`, leaving its outputs current. On error the
/// continuous states and the solver state are those at `t`.
#[inline]
pub fn communication_step<M: FmuModel>(
    model: &mut M,
    solver: &mut SolverState,
    work: &mut Workspace,
    start_time: f64,
    t: f64,
    h: f64,
) -> Result<StepEnd, ModelError> {
    let (end, outputs) = communication_step_deferring_outputs(model, solver, work, start_time, t, h)?;
    if outputs == StepOutputs::Stale {
        model.update_outputs();
    }
    Ok(end)
}

/// As [`communication_step`], where a model's own step may leave its outputs
/// stale ([`FmuModel::do_step_deferring_outputs`]); the layer's integrators
/// leave them as `communication_step` does.
#[inline]
pub fn communication_step_deferring_outputs<M: FmuModel>(
    model: &mut M,
    solver: &mut SolverState,
    work: &mut Workspace,
    start_time: f64,
    t: f64,
    h: f64,
) -> Result<(StepEnd, StepOutputs), ModelError> {
    let own_step = |model: &mut M| model.do_step_deferring_outputs(t, h).map(|outputs| (StepEnd::Completed, outputs));
    let integrated = |end: StepEnd| (end, StepOutputs::Current);
    match M::CO_SIMULATION {
        // Euler saves the states for the rollback itself, once it takes a solver step.
        CoSimulation::Euler { step } => euler_step(model, solver, work, start_time, t + h, step).map(integrated),
        CoSimulation::ModelStep if M::info().n_states() == 0 => own_step(model),
        method => {
            let saved = save(model, solver, work);
            let result = match method {
                CoSimulation::Rk4 { max_step } => rk4_step(model, solver, work, t, h, max_step).map(integrated),
                _ => own_step(model),
            };
            if result.is_err() {
                roll_back(model, solver, work, saved);
            }
            result
        }
    }
}

/// The solver clock, with the continuous states copied into `work.x0`.
#[inline]
fn save<M: FmuModel>(model: &M, solver: &SolverState, work: &mut Workspace) -> (u64, f64) {
    model.continuous_states(&mut work.x0[..M::info().n_states()]);
    (solver.steps, solver.time)
}

/// Back to what [`save`] kept: the step failed.
#[cold]
fn roll_back<M: FmuModel>(model: &mut M, solver: &mut SolverState, work: &Workspace, saved: (u64, f64)) {
    let nx = M::info().n_states();
    if nx > 0 {
        model.set_continuous_states(&work.x0[..nx]);
    }
    (solver.steps, solver.time) = saved;
    model.set_time(solver.time);
}

/// One communication step of a model outside an instance (for the models'
/// own tests and tools): from `t` by `h` with fresh solver state.
pub fn advance<M: FmuModel>(model: &mut M, t: f64, h: f64) -> Result<StepEnd, ModelError> {
    let mut solver = SolverState::new::<M>();
    let mut work = Workspace::new::<M>();
    start(model, &mut solver, t);
    communication_step(model, &mut solver, &mut work, t, t, h)
}

/// The fewest equal substeps of at most `max_step` covering `h`.
#[inline]
fn substeps(h: f64, max_step: f64) -> Result<f64, ModelError> {
    // Round so that h = 0.1 gives 10 substeps of 0.01, not 11 from 0.1/0.01 = 10.000000000000002.
    let q = (h / max_step) * (1.0 - 1e-12);
    let n = if q <= 1.0 {
        // ceil(q).max(1.0) without the libm call, for the usual step of at most max_step.
        1.0
    } else {
        q.ceil().max(1.0)
    };
    if n > MAX_SOLVER_STEPS {
        return Err(too_many_substeps(h, max_step));
    }
    Ok(n)
}

#[cold]
fn too_many_substeps(h: f64, max_step: f64) -> ModelError {
    ModelError(format!(
        "step {h} s is too long: more than {MAX_SOLVER_STEPS:e} internal steps of {max_step} s (use steps up to {} s)",
        MAX_SOLVER_STEPS * max_step
    ))
}

/// `out = x + a d`, elementwise.
#[inline]
fn axpy(out: &mut [f64], x: &[f64], a: f64, d: &[f64]) {
    for ((o, &x), &d) in out.iter_mut().zip(x).zip(d) {
        *o = x + a * d;
    }
}

/// Classical RK4 in equal substeps, the inputs held.
#[inline]
fn rk4_step<M: FmuModel>(
    model: &mut M,
    solver: &mut SolverState,
    work: &mut Workspace,
    t: f64,
    h: f64,
    max_step: f64,
) -> Result<StepEnd, ModelError> {
    let n = substeps(h, max_step)?;
    let sub = h / n;
    let nx = M::info().n_states();
    let Workspace { x0, x, stage, k1, k2, k3, k4, .. } = work;
    let (x0, x, stage) = (&x0[..nx], &mut x[..nx], &mut stage[..nx]);
    let (k1, k2, k3, k4) = (&mut k1[..nx], &mut k2[..nx], &mut k3[..nx], &mut k4[..nx]);
    x.copy_from_slice(x0);
    let mut time = t;
    for i in 0..n as u64 {
        if i > 0 {
            time = t + i as f64 * sub;
        }
        // k1 at the substep's start: the model's states are x already (so a
        // model's own derivatives_at, like the RK4 stages', evaluates them).
        model.set_time(time);
        model.derivatives_at(x, k1)?;
        let half = 0.5 * sub;
        rk4_stage(model, x, stage, k1, half, k2, time + half)?;
        rk4_stage(model, x, stage, k2, half, k3, time + half)?;
        rk4_stage(model, x, stage, k3, sub, k4, time + sub)?;
        // x + w k1 + 2w k2 + 2w k3 + w k4, summed left to right.
        let w = sub / 6.0;
        for ((((xj, a), b), c), d) in x.iter_mut().zip(k1.iter()).zip(k2.iter()).zip(k3.iter()).zip(k4.iter()) {
            *xj += w * a;
            *xj += 2.0 * w * b;
            *xj += 2.0 * w * c;
            *xj += w * d;
        }
        check_finite(x)?;
        model.set_continuous_states(x);
        model.check_states()?;
    }
    solver.time = t + h;
    model.set_time(solver.time);
    Ok(StepEnd::Completed)
}

/// An RK4 stage: the derivatives `k_out` at the state `x + a k_in` and `stage_time`.
#[inline(always)]
fn rk4_stage<M: FmuModel>(
    model: &mut M,
    x: &[f64],
    stage: &mut [f64],
    k_in: &[f64],
    a: f64,
    k_out: &mut [f64],
    stage_time: f64,
) -> Result<(), ModelError> {
    axpy(stage, x, a, k_in);
    model.set_time(stage_time);
    model.derivatives_at(stage, k_out)
}

/// Forward Euler on the grid start + n step up to the communication point
/// `t_next`, with state and time events handled after each solver step
/// (Reference FMUs' `doFixedStep` and `fmi2DoStep`). On error the states
/// and the solver clock are rolled back to the communication point.
#[inline]
fn euler_step<M: FmuModel>(
    model: &mut M,
    solver: &mut SolverState,
    work: &mut Workspace,
    start_time: f64,
    t_next: f64,
    step: f64,
) -> Result<StepEnd, ModelError> {
    // The Reference FMUs' loop condition: stop before a solver step that
    // would end past t_next unless it ends close to it (isClose).
    let done = |solver: &SolverState| {
        let next_solver_time = solver.time + step;
        next_solver_time > t_next && !is_close(next_solver_time, t_next)
    };
    // A communication step shorter than the solver step often takes none:
    // nothing to save or roll back then.
    if done(solver) {
        return Ok(StepEnd::Completed);
    }
    let saved = save(model, solver, work);
    let result = euler_solver_steps(model, solver, work, start_time, t_next, step);
    if result.is_err() {
        roll_back(model, solver, work, saved);
    }
    result
}

/// The solver steps of [`euler_step`] (at least one).
fn euler_solver_steps<M: FmuModel>(
    model: &mut M,
    solver: &mut SolverState,
    work: &mut Workspace,
    start_time: f64,
    t_next: f64,
    step: f64,
) -> Result<StepEnd, ModelError> {
    let (nx, nz) = (M::info().n_states(), M::EVENT_INDICATORS);
    let mut taken = 0.0;
    loop {
        taken += 1.0;
        if taken > MAX_SOLVER_STEPS {
            return Err(too_many_solver_steps(t_next, step));
        }
        if nx > 0 {
            let Workspace { x, k1, .. } = &mut *work;
            let (x, k1) = (&mut x[..nx], &mut k1[..nx]);
            model.continuous_states(x);
            model.derivatives(k1)?;
            for (xi, &di) in x.iter_mut().zip(k1.iter()) {
                *xi += step * di;
            }
            check_finite(x)?;
            model.set_continuous_states(x);
        }
        solver.steps += 1;
        solver.time = start_time + solver.steps as f64 * step;
        model.set_time(solver.time);
        model.check_states()?;
        let mut state_event = false;
        if nz > 0 {
            let (z, previous) = (&mut work.z[..nz], &mut solver.previous_indicators[..nz]);
            model.event_indicators(z);
            for (&before, &now) in previous.iter().zip(z.iter()) {
                state_event |= (before <= 0.0 && now > 0.0) || (before > 0.0 && now <= 0.0);
            }
            previous.copy_from_slice(z);
        }
        let time_event = model.next_event_time().is_some_and(|te| solver.time >= te);
        if state_event || time_event {
            let update = model.event_update(solver.time)?;
            if update.terminate_simulation {
                solver.terminate_requested = true;
                return Ok(StepEnd::Terminated);
            }
        }
        let next_solver_time = solver.time + step;
        if next_solver_time > t_next && !is_close(next_solver_time, t_next) {
            return Ok(StepEnd::Completed);
        }
    }
}

#[cold]
fn too_many_solver_steps(t_next: f64, step: f64) -> ModelError {
    ModelError(format!("step to {t_next} s is too long: more than {MAX_SOLVER_STEPS:e} solver steps of {step} s"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_round_to_the_grid() {
        assert_eq!(substeps(0.1, 0.01).unwrap(), 10.0);
        assert_eq!(substeps(0.01, 0.01).unwrap(), 1.0);
        assert_eq!(substeps(0.015, 0.01).unwrap(), 2.0);
        assert_eq!(substeps(1e-6, 0.01).unwrap(), 1.0);
        assert!(substeps(1e5, 0.01).unwrap_err().0.contains("too long"));
    }

    #[test]
    fn is_close_is_the_reference_fmus_tolerance() {
        assert!(is_close(1.0, 1.0 + 0.9e-5));
        assert!(!is_close(1.0, 1.0 + 1.1e-5));
        assert!(is_close(1e6, 1e6 * (1.0 + 0.9e-5)));
    }
}
