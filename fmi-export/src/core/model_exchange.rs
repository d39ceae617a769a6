//! The Model Exchange calls of an instance (FMI 2.0 section 3.2): time,
//! continuous states, derivatives, event indicators and the event
//! iteration, checked and forwarded to the model's continuous-time hooks.

use crate::core::instance::{CallResult, Instance};
use crate::core::model::{EventUpdate, FmuModel};
use crate::core::state_machine::{Function, MachineState};
use crate::core::status::Status;

impl<M: FmuModel> Instance<M> {
    /// An array argument must have the model's length; the error names it.
    fn check_length(&mut self, f: &str, arg: &str, given: usize, expected: usize) -> CallResult {
        if given == expected {
            Ok(())
        } else {
            let msg = format!("{f}: {arg} = {given}, but {} has {expected}", M::MODEL_IDENTIFIER);
            Err(self.fail(Status::Error, &msg))
        }
    }

    pub fn set_time(&mut self, t: f64) -> CallResult {
        let f = self.names.set_time;
        self.begin(Function::SetTime, f)?;
        if !t.is_finite() {
            return Err(self.fail(Status::Error, &format!("{f}: time {t} is not finite")));
        }
        self.time = t;
        self.model.set_time(t);
        (self.stale_outputs, self.states_changed) = (crate::core::staleness::ALL, true);
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        let f = self.names.set_continuous_states;
        self.begin(Function::SetContinuousStates, f)?;
        self.check_length(f, "nx", x.len(), self.info.n_states())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let msg = format!("{f}: x[{i}] = {} rejected: states must be finite (kept the previous states)", x[i]);
            return Err(self.fail(Status::Error, &msg));
        }
        self.model.set_continuous_states(x);
        (self.stale_outputs, self.states_changed) = (crate::core::staleness::ALL, true);
        Ok(())
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        let f = self.names.get_continuous_states;
        self.begin(Function::GetContinuousStates, f)?;
        self.check_length(f, "nx", x.len(), self.info.n_states())?;
        self.model.continuous_states(x);
        Ok(())
    }

    pub fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        let f = self.names.get_nominals_of_continuous_states;
        self.begin(Function::GetNominalsOfContinuousStates, f)?;
        self.check_length(f, "nx", x.len(), self.info.n_states())?;
        self.model.nominals(x);
        Ok(())
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        let f = self.names.get_derivatives;
        self.begin(Function::GetDerivatives, f)?;
        self.check_length(f, "nx", dx.len(), self.info.n_states())?;
        self.refresh_outputs();
        match self.model.derivatives(dx) {
            Ok(()) => Ok(()),
            Err(e) => {
                let msg = format!("{f}: at t = {}: {e}", self.time);
                Err(self.fail(Status::Error, &msg))
            }
        }
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        let f = self.names.get_event_indicators;
        self.begin(Function::GetEventIndicators, f)?;
        self.check_length(f, "ni", z.len(), M::EVENT_INDICATORS)?;
        self.refresh_outputs();
        self.model.event_indicators(z);
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        self.begin(Function::EnterEventMode, self.names.enter_event_mode)?;
        self.state = MachineState::EventMode;
        Ok(())
    }

    /// One event iteration; the answer and the next time event for fmi2EventInfo.
    pub fn new_discrete_states(&mut self) -> CallResult<(EventUpdate, Option<f64>)> {
        let f = self.names.new_discrete_states;
        self.begin(Function::NewDiscreteStates, f)?;
        self.refresh_outputs();
        match self.model.event_update(self.time) {
            Ok(update) => {
                (self.stale_outputs, self.states_changed) = (crate::core::staleness::ALL, true);
                Ok((update, self.model.next_event_time()))
            }
            Err(e) => {
                let msg = format!("{f}: at t = {}: {e}", self.time);
                Err(self.fail(Status::Error, &msg))
            }
        }
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.begin(Function::EnterContinuousTimeMode, self.names.enter_continuous_time_mode)?;
        self.state = MachineState::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation).
    /// No model here needs step events.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        self.begin(Function::CompletedIntegratorStep, self.names.completed_integrator_step)?;
        Ok((false, false))
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): did the model ask to stop?
    pub fn terminate_requested(&self) -> bool {
        self.solver.terminate_requested
    }
}
