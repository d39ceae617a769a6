//! The reference model of an FMI 3.0 instance, written from the FMI 3.0
//! standard (section 3.2: the Model Exchange state machine, section 4.2:
//! the Co-Simulation state machine, section 2.3.x: the functions allowed in
//! each state; section 2.4.7: which variables fmi3Set{VariableType} may
//! write in which state), not from the exporter's `state_machine.rs`, nor
//! from the FMI 2.0 tables of [`crate::reference`]. See
//! [`crate::fmi3_driver`] for the choices the standard leaves open.

use crate::description::{Causality, Initial, Variability};
use crate::profile::VarInfo;
use crate::reference::effective_initial;

/// The states of an FMI 3.0 instance (sections 3.2 and 4.2), and the Error
/// state this reference adds (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum S3 {
    Instantiated,
    ConfigurationMode,
    InitializationMode,
    EventMode,
    StepMode,
    StepDiscarded,
    ContinuousTimeMode,
    ReconfigurationMode,
    Terminated,
    Error,
}

impl S3 {
    /// The index of this state in [`ALL_S3`].
    pub fn index(self) -> usize {
        ALL_S3.iter().position(|s| *s == self).unwrap()
    }
    /// The names of [`ALL_S3`], in order (for reports).
    pub fn names() -> Vec<String> {
        ALL_S3.iter().map(|s| format!("{s:?}")).collect()
    }
}

pub const ALL_S3: [S3; 10] = [
    S3::Instantiated,
    S3::ConfigurationMode,
    S3::InitializationMode,
    S3::EventMode,
    S3::StepMode,
    S3::StepDiscarded,
    S3::ContinuousTimeMode,
    S3::ReconfigurationMode,
    S3::Terminated,
    S3::Error,
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    ModelExchange,
    CoSimulation,
}

/// The FMI 3.0 functions the driver calls; `fmi3` + the variant's name is the C name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F3 {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat64,
    SetFloat64,
    GetInt32,
    SetInt32,
    GetInt64,
    SetInt64,
    GetBoolean,
    SetBoolean,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializeFMUState,
    DeserializeFMUState,
    EnterConfigurationMode,
    EnterStepMode,
    DoStep,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfContinuousStates,
    UpdateDiscreteStates,
}

pub const ALL_F3: [F3; 32] = {
    use F3::*;
    [
        SetDebugLogging,
        EnterInitializationMode,
        ExitInitializationMode,
        EnterEventMode,
        Terminate,
        Reset,
        GetFloat64,
        SetFloat64,
        GetInt32,
        SetInt32,
        GetInt64,
        SetInt64,
        GetBoolean,
        SetBoolean,
        GetFMUState,
        SetFMUState,
        FreeFMUState,
        SerializeFMUState,
        DeserializeFMUState,
        EnterConfigurationMode,
        EnterStepMode,
        DoStep,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetContinuousStateDerivatives,
        GetEventIndicators,
        GetContinuousStates,
        GetNominalsOfContinuousStates,
        GetNumberOfContinuousStates,
        UpdateDiscreteStates,
    ]
};

impl F3 {
    /// The C name (SerializeFMUState stands for fmi3SerializedFMUStateSize
    /// followed by fmi3SerializeFMUState; messages of either name it).
    pub fn name(self) -> String {
        format!("fmi3{self:?}")
    }
    /// The index of this function in [`ALL_F3`].
    pub fn index(self) -> usize {
        ALL_F3.iter().position(|f| *f == self).unwrap()
    }
}

/// May `f` be called in state `s` of an instance of `kind` (FMI 3.0
/// sections 3.2 / 4.2; Co-Simulation without Event Mode, no structural
/// parameters; the Error state as in the module documentation)?
pub fn allowed(kind: Kind, s: S3, f: F3) -> bool {
    use S3::*;
    let me = kind == Kind::ModelExchange;
    let cs = !me;
    match f {
        // Any state (FMU-state functions: in every state of both state machines).
        F3::SetDebugLogging
        | F3::Reset
        | F3::GetFMUState
        | F3::SetFMUState
        | F3::FreeFMUState
        | F3::SerializeFMUState
        | F3::DeserializeFMUState => true,
        F3::EnterInitializationMode => s == Instantiated,
        F3::ExitInitializationMode => s == InitializationMode,
        // ME: from Continuous-Time Mode; CS: only with eventModeUsed (never here).
        F3::EnterEventMode => me && s == ContinuousTimeMode,
        F3::Terminate => matches!(s, EventMode | ContinuousTimeMode | StepMode | StepDiscarded),
        F3::GetFloat64 | F3::GetInt32 | F3::GetInt64 | F3::GetBoolean => {
            matches!(
                s,
                InitializationMode | EventMode | ContinuousTimeMode | StepMode | StepDiscarded | Terminated | Error
            )
        }
        // Which variables: `settable`. In Continuous-Time Mode only
        // continuous inputs may be set (section 2.4.7), and only a Float64
        // can be continuous: a set of another type is out of sequence there
        // (as fmi2SetInteger/fmi2SetBoolean in the FMI 2.0 table).
        F3::SetFloat64 => matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepMode),
        F3::SetInt32 | F3::SetInt64 | F3::SetBoolean => {
            matches!(s, Instantiated | InitializationMode | EventMode | StepMode)
        }
        F3::EnterConfigurationMode => false,
        F3::EnterStepMode => false,
        F3::DoStep => cs && s == StepMode,
        F3::EnterContinuousTimeMode | F3::UpdateDiscreteStates => me && s == EventMode,
        F3::CompletedIntegratorStep | F3::SetContinuousStates => me && s == ContinuousTimeMode,
        F3::SetTime => me && matches!(s, EventMode | ContinuousTimeMode),
        F3::GetContinuousStateDerivatives | F3::GetEventIndicators | F3::GetContinuousStates => {
            me && matches!(s, InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error)
        }
        F3::GetNominalsOfContinuousStates => {
            me && matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error)
        }
        // (with fmi3GetNumberOfEventIndicators; the layer answers in both interfaces, in every state)
        F3::GetNumberOfContinuousStates => true,
    }
}

/// The state an fmi3OK of `f` leads to (None: it stays; SetFMUState: the
/// state the FMU state was taken in, handled by the driver).
pub fn next_state(kind: Kind, f: F3) -> Option<S3> {
    match f {
        F3::EnterInitializationMode => Some(S3::InitializationMode),
        F3::ExitInitializationMode => Some(match kind {
            Kind::ModelExchange => S3::EventMode,
            Kind::CoSimulation => S3::StepMode,
        }),
        F3::EnterEventMode => Some(S3::EventMode),
        F3::EnterContinuousTimeMode => Some(S3::ContinuousTimeMode),
        F3::Terminate => Some(S3::Terminated),
        F3::Reset => Some(S3::Instantiated),
        _ => None,
    }
}

/// May fmi3Set{VariableType} write `v` in state `s` (FMI 3.0 section 2.4.7,
/// the conditions on setting variables; `initial` defaulted as its table)?
pub fn settable(v: &VarInfo, s: S3) -> bool {
    if matches!(v.variability, Variability::Constant) || v.causality == Causality::Independent {
        return false;
    }
    let input = v.causality == Causality::Input;
    let initial = effective_initial(v);
    match s {
        S3::Instantiated => input || matches!(initial, Some(Initial::Exact | Initial::Approx)),
        S3::InitializationMode => input || initial == Some(Initial::Exact),
        S3::EventMode | S3::StepMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        S3::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_standard_on_key_cells() {
        use S3::*;
        let (me, cs) = (Kind::ModelExchange, Kind::CoSimulation);
        assert!(allowed(cs, StepMode, F3::DoStep) && !allowed(cs, InitializationMode, F3::DoStep));
        assert!(!allowed(me, StepMode, F3::DoStep));
        assert!(allowed(me, ContinuousTimeMode, F3::EnterEventMode) && !allowed(me, EventMode, F3::EnterEventMode));
        assert!(!allowed(cs, StepMode, F3::EnterEventMode) && !allowed(cs, StepMode, F3::EnterStepMode));
        assert!(!allowed(cs, InitializationMode, F3::Terminate) && allowed(cs, StepDiscarded, F3::Terminate));
        assert!(
            allowed(me, Error, F3::Reset) && allowed(me, Error, F3::SetFMUState) && !allowed(me, Error, F3::SetFloat64)
        );
        assert!(ALL_S3.iter().all(|s| !allowed(me, *s, F3::EnterConfigurationMode)));
        assert!(allowed(me, ContinuousTimeMode, F3::SetFloat64) && !allowed(me, ContinuousTimeMode, F3::SetInt32));
        assert_eq!(next_state(cs, F3::ExitInitializationMode), Some(StepMode));
        assert_eq!(next_state(me, F3::ExitInitializationMode), Some(EventMode));
        assert_eq!(F3::DeserializeFMUState.name(), "fmi3DeserializeFMUState");
    }
}
