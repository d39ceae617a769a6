//! The reference model of an FMI 2.0 instance, written from the standard
//! (FMI 2.0.4: the state machines and function tables of section 4.2.4
//! (co-simulation) and section 3.2.3 (Model Exchange), the settability
//! footnotes of those tables and the `initial` rules of section 2.2.7), not
//! from the exporter's `state_machine.rs`.
//!
//! The state machines are data: [`RefState`] lists the states of both
//! interfaces, [`CO_SIMULATION`] and [`MODEL_EXCHANGE`] are one row per C
//! function with the states that allow it and the state an fmi2OK leads to
//! (a function of the other interface has a row that allows no state),
//! [`SET_RULES`] says per state which variables fmi2SetXXX may write.
//!
//! Where the standard leaves the FMU a choice, the reference takes one
//! documented policy (see [`Policy`]) and requires it, so that every call has
//! exactly one expected status.

use crate::description::{Causality, Initial, Variability};
pub use crate::expect::{Expect, Quality};

/// The states of an FMI 2.0 instance: a co-simulation slave's (section
/// 4.2.4) and a Model Exchange instance's (section 3.2.3: EventMode and
/// ContinuousTimeMode of its own; Instantiated, InitializationMode,
/// Terminated, Error and Fatal shared). StepInProgress cannot occur:
/// fmi2DoStep never returns fmi2Pending when the description says
/// canRunAsynchronuously = false (checked before a run).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange: after initialization and at events (discrete states are updated).
    EventMode,
    /// Model Exchange: the master's integrator advances the continuous states.
    ContinuousTimeMode,
}

pub const ALL_STATES: [RefState; 10] = [
    RefState::Instantiated,
    RefState::InitializationMode,
    RefState::StepComplete,
    RefState::StepFailed,
    RefState::StepCanceled,
    RefState::Terminated,
    RefState::Error,
    RefState::Fatal,
    RefState::EventMode,
    RefState::ContinuousTimeMode,
];

impl RefState {
    pub fn index(self) -> usize {
        ALL_STATES.iter().position(|s| *s == self).unwrap()
    }

    /// The names of [`ALL_STATES`], in order (for reports).
    pub fn names() -> Vec<String> {
        ALL_STATES.iter().map(|s| format!("{s:?}")).collect()
    }

    /// The encoding of the state in a serialized FMU state (a format detail
    /// of this exporter: number i for the i-th state of [`ALL_STATES`]).
    pub fn from_serialized(b: u8) -> Option<RefState> {
        ALL_STATES.iter().copied().find(|s| s.index() as u8 == b)
    }
}

/// A set of states, one bit per [`ALL_STATES`] index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(u32);

impl States {
    pub const fn of(states: &[RefState]) -> States {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= 1 << states[i] as u32;
            i += 1;
        }
        States(bits)
    }
    pub const fn contains(self, s: RefState) -> bool {
        self.0 & (1 << s as u32) != 0
    }
}

/// Every FMI 2.0 function that takes an instance (common, co-simulation and
/// Model Exchange functions).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    // Model Exchange (section 3.2.1 / 3.2.2)
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

/// Where an fmi2OK (or fmi2Warning) leads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    Stay,
    To(RefState),
    /// fmi2SetFMUstate: the state the FMU state was taken in.
    Restored,
}

/// One row of the table of section 4.2.4.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    pub function: Function,
    /// The C name, which an error message must contain.
    pub name: &'static str,
    pub allowed: States,
    pub next: Next,
}

use RefState::*;

/// Every state but Fatal.
const ALIVE: &[RefState] =
    &[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error];
/// Where fmi2GetXXX may read (footnote: in Error only for debugging, which the standard allows).
const READABLE: &[RefState] = &[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error];
const WRITABLE: &[RefState] = &[Instantiated, InitializationMode, StepComplete];
/// fmi2Get*Status: after a step (StepInProgress never occurs).
const AFTER_STEP: &[RefState] = &[StepComplete, StepFailed, StepCanceled, Terminated];

const fn row(function: Function, name: &'static str, allowed: &[RefState], next: Next) -> Row {
    Row { function, name, allowed: States::of(allowed), next }
}

/// FMI 2.0.4, section 4.2.4, the table of the co-simulation slave's calling
/// sequence ("x": the function may be called in the state). After fmi2Fatal
/// the standard allows no call; freeing memory is allowed here
/// ([`Policy::FREE_AFTER_FATAL`]) so that a fatal instance leaks nothing.
pub const CO_SIMULATION: &[Row] = &[
    row(Function::SetDebugLogging, "fmi2SetDebugLogging", ALIVE, Next::Stay),
    row(
        Function::FreeInstance,
        "fmi2FreeInstance",
        &[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error, Fatal],
        Next::Stay,
    ),
    row(Function::SetupExperiment, "fmi2SetupExperiment", &[Instantiated], Next::Stay),
    row(
        Function::EnterInitializationMode,
        "fmi2EnterInitializationMode",
        &[Instantiated],
        Next::To(InitializationMode),
    ),
    row(Function::ExitInitializationMode, "fmi2ExitInitializationMode", &[InitializationMode], Next::To(StepComplete)),
    row(Function::Terminate, "fmi2Terminate", &[StepComplete, StepFailed], Next::To(Terminated)),
    row(Function::Reset, "fmi2Reset", ALIVE, Next::To(Instantiated)),
    row(Function::GetReal, "fmi2GetReal", READABLE, Next::Stay),
    row(Function::GetInteger, "fmi2GetInteger", READABLE, Next::Stay),
    row(Function::GetBoolean, "fmi2GetBoolean", READABLE, Next::Stay),
    row(Function::GetString, "fmi2GetString", READABLE, Next::Stay),
    row(Function::SetReal, "fmi2SetReal", WRITABLE, Next::Stay),
    row(Function::SetInteger, "fmi2SetInteger", WRITABLE, Next::Stay),
    row(Function::SetBoolean, "fmi2SetBoolean", WRITABLE, Next::Stay),
    row(Function::SetString, "fmi2SetString", WRITABLE, Next::Stay),
    row(Function::GetFMUstate, "fmi2GetFMUstate", ALIVE, Next::Stay),
    row(Function::SetFMUstate, "fmi2SetFMUstate", ALIVE, Next::Restored),
    row(
        Function::FreeFMUstate,
        "fmi2FreeFMUstate",
        &[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error, Fatal],
        Next::Stay,
    ),
    row(Function::SerializedFMUstateSize, "fmi2SerializedFMUstateSize", ALIVE, Next::Stay),
    row(Function::SerializeFMUstate, "fmi2SerializeFMUstate", ALIVE, Next::Stay),
    row(Function::DeSerializeFMUstate, "fmi2DeSerializeFMUstate", ALIVE, Next::Stay),
    row(Function::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", READABLE, Next::Stay),
    row(Function::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", WRITABLE, Next::Stay),
    row(
        Function::GetRealOutputDerivatives,
        "fmi2GetRealOutputDerivatives",
        &[StepComplete, StepFailed, StepCanceled, Terminated, Error],
        Next::Stay,
    ),
    row(Function::DoStep, "fmi2DoStep", &[StepComplete], Next::Stay),
    // Only in StepInProgress, which never occurs.
    row(Function::CancelStep, "fmi2CancelStep", &[], Next::Stay),
    row(Function::GetStatus, "fmi2GetStatus", AFTER_STEP, Next::Stay),
    row(Function::GetRealStatus, "fmi2GetRealStatus", AFTER_STEP, Next::Stay),
    row(Function::GetIntegerStatus, "fmi2GetIntegerStatus", AFTER_STEP, Next::Stay),
    row(Function::GetBooleanStatus, "fmi2GetBooleanStatus", AFTER_STEP, Next::Stay),
    row(Function::GetStringStatus, "fmi2GetStringStatus", AFTER_STEP, Next::Stay),
    // Model Exchange only: a co-simulation slave allows them nowhere.
    row(Function::EnterEventMode, "fmi2EnterEventMode", &[], Next::Stay),
    row(Function::NewDiscreteStates, "fmi2NewDiscreteStates", &[], Next::Stay),
    row(Function::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", &[], Next::Stay),
    row(Function::CompletedIntegratorStep, "fmi2CompletedIntegratorStep", &[], Next::Stay),
    row(Function::SetTime, "fmi2SetTime", &[], Next::Stay),
    row(Function::SetContinuousStates, "fmi2SetContinuousStates", &[], Next::Stay),
    row(Function::GetDerivatives, "fmi2GetDerivatives", &[], Next::Stay),
    row(Function::GetEventIndicators, "fmi2GetEventIndicators", &[], Next::Stay),
    row(Function::GetContinuousStates, "fmi2GetContinuousStates", &[], Next::Stay),
    row(Function::GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates", &[], Next::Stay),
];

use RefState::{ContinuousTimeMode as Ctm, EventMode as Event};

/// Every Model Exchange state but Fatal.
const ME_ALIVE: &[RefState] = &[Instantiated, InitializationMode, Event, Ctm, Terminated, Error];
/// Where fmi2GetXXX, fmi2GetEventIndicators, fmi2GetContinuousStates and
/// fmi2GetDerivatives may be called (in Error for debugging only, footnote
/// 7). fmi2GetDerivatives in Initialization Mode: the table's "x" (the
/// figure omitted it; fmi-standard issues #288, #301 settled on the table).
const ME_READABLE: &[RefState] = &[InitializationMode, Event, Ctm, Terminated, Error];

/// FMI 2.0.4, section 3.2.3, the table of the Model Exchange calling
/// sequence. As for co-simulation, freeing memory is allowed after fmi2Fatal
/// ([`Policy::FREE_AFTER_FATAL`]). The co-simulation functions allow no state.
pub const MODEL_EXCHANGE: &[Row] = &[
    row(Function::SetDebugLogging, "fmi2SetDebugLogging", ME_ALIVE, Next::Stay),
    row(
        Function::FreeInstance,
        "fmi2FreeInstance",
        &[Instantiated, InitializationMode, Event, Ctm, Terminated, Error, Fatal],
        Next::Stay,
    ),
    row(Function::SetupExperiment, "fmi2SetupExperiment", &[Instantiated], Next::Stay),
    row(
        Function::EnterInitializationMode,
        "fmi2EnterInitializationMode",
        &[Instantiated],
        Next::To(InitializationMode),
    ),
    // Initialization ends in Event Mode (the first event iteration at the start time).
    row(Function::ExitInitializationMode, "fmi2ExitInitializationMode", &[InitializationMode], Next::To(Event)),
    row(Function::Terminate, "fmi2Terminate", &[Event, Ctm], Next::To(Terminated)),
    row(Function::Reset, "fmi2Reset", ME_ALIVE, Next::To(Instantiated)),
    row(Function::GetReal, "fmi2GetReal", ME_READABLE, Next::Stay),
    row(Function::GetInteger, "fmi2GetInteger", ME_READABLE, Next::Stay),
    row(Function::GetBoolean, "fmi2GetBoolean", ME_READABLE, Next::Stay),
    row(Function::GetString, "fmi2GetString", ME_READABLE, Next::Stay),
    // Continuous-Time Mode: fmi2SetReal only (footnote 5: continuous inputs);
    // Integer, Boolean and String variables are discrete and change only at events.
    row(Function::SetReal, "fmi2SetReal", &[Instantiated, InitializationMode, Event, Ctm], Next::Stay),
    row(Function::SetInteger, "fmi2SetInteger", &[Instantiated, InitializationMode, Event], Next::Stay),
    row(Function::SetBoolean, "fmi2SetBoolean", &[Instantiated, InitializationMode, Event], Next::Stay),
    row(Function::SetString, "fmi2SetString", &[Instantiated, InitializationMode, Event], Next::Stay),
    row(Function::GetFMUstate, "fmi2GetFMUstate", ME_ALIVE, Next::Stay),
    row(Function::SetFMUstate, "fmi2SetFMUstate", ME_ALIVE, Next::Restored),
    row(
        Function::FreeFMUstate,
        "fmi2FreeFMUstate",
        &[Instantiated, InitializationMode, Event, Ctm, Terminated, Error, Fatal],
        Next::Stay,
    ),
    row(Function::SerializedFMUstateSize, "fmi2SerializedFMUstateSize", ME_ALIVE, Next::Stay),
    row(Function::SerializeFMUstate, "fmi2SerializeFMUstate", ME_ALIVE, Next::Stay),
    row(Function::DeSerializeFMUstate, "fmi2DeSerializeFMUstate", ME_ALIVE, Next::Stay),
    row(Function::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", ME_READABLE, Next::Stay),
    row(Function::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", &[], Next::Stay),
    row(Function::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", &[], Next::Stay),
    row(Function::DoStep, "fmi2DoStep", &[], Next::Stay),
    row(Function::CancelStep, "fmi2CancelStep", &[], Next::Stay),
    row(Function::GetStatus, "fmi2GetStatus", &[], Next::Stay),
    row(Function::GetRealStatus, "fmi2GetRealStatus", &[], Next::Stay),
    row(Function::GetIntegerStatus, "fmi2GetIntegerStatus", &[], Next::Stay),
    row(Function::GetBooleanStatus, "fmi2GetBooleanStatus", &[], Next::Stay),
    row(Function::GetStringStatus, "fmi2GetStringStatus", &[], Next::Stay),
    row(Function::EnterEventMode, "fmi2EnterEventMode", &[Event, Ctm], Next::To(Event)),
    row(Function::NewDiscreteStates, "fmi2NewDiscreteStates", &[Event], Next::Stay),
    row(Function::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", &[Event], Next::To(Ctm)),
    row(Function::CompletedIntegratorStep, "fmi2CompletedIntegratorStep", &[Ctm], Next::Stay),
    row(Function::SetTime, "fmi2SetTime", &[Event, Ctm], Next::Stay),
    row(Function::SetContinuousStates, "fmi2SetContinuousStates", &[Ctm], Next::Stay),
    row(Function::GetDerivatives, "fmi2GetDerivatives", ME_READABLE, Next::Stay),
    row(Function::GetEventIndicators, "fmi2GetEventIndicators", ME_READABLE, Next::Stay),
    row(Function::GetContinuousStates, "fmi2GetContinuousStates", ME_READABLE, Next::Stay),
    // Also before initialization (the table's "x" under instantiated).
    row(
        Function::GetNominalsOfContinuousStates,
        "fmi2GetNominalsOfContinuousStates",
        &[Instantiated, InitializationMode, Event, Ctm, Terminated, Error],
        Next::Stay,
    ),
];

impl Function {
    /// This function's row of `table`.
    pub fn row_in(self, table: &'static [Row]) -> Option<&'static Row> {
        table.iter().find(|r| r.function == self)
    }
    /// This function's row of the co-simulation table.
    pub fn row(self) -> &'static Row {
        self.row_in(CO_SIMULATION).expect("every function has a row")
    }
    /// This function's row of the Model Exchange table.
    pub fn me_row(self) -> &'static Row {
        self.row_in(MODEL_EXCHANGE).expect("every function has a row")
    }
    pub fn name(self) -> &'static str {
        self.row().name
    }
    /// The index of this function (in the order of [`CO_SIMULATION`]).
    pub fn index(self) -> usize {
        self as usize
    }
    /// The functions of `table` as (index, name), for reports.
    pub fn names_in(table: &[Row]) -> Vec<(usize, String)> {
        table
            .iter()
            .filter(|r| ALL_STATES.iter().any(|s| r.allowed.contains(*s)))
            .map(|r| (r.function.index(), r.name.to_string()))
            .collect()
    }
    /// Legal in a co-simulation slave in state `s`.
    pub fn legal_in(self, s: RefState) -> bool {
        self.row().allowed.contains(s)
    }
    /// Legal in a Model Exchange instance in state `s`.
    pub fn me_legal_in(self, s: RefState) -> bool {
        self.me_row().allowed.contains(s)
    }
}

/// Which variables fmi2SetXXX may write in a state (footnotes of the table
/// in section 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetRule {
    /// Instantiated: variability != constant with initial exact or approx,
    /// and inputs (whose start value the master may set before
    /// initialization).
    StartValues,
    /// Initialization Mode: variability != constant with initial exact, or causality input.
    Initialization,
    /// Step Complete (co-simulation), Event Mode (Model Exchange, footnote
    /// 4 of section 3.2.3): causality input, or parameter with variability tunable.
    Stepping,
    /// Continuous-Time Mode (footnote 5 of section 3.2.3): causality input
    /// with variability continuous, nothing else (tunable parameters change
    /// at events, states through fmi2SetContinuousStates).
    ContinuousInputs,
    Nothing,
}

/// The rule of each state in which fmi2SetXXX is legal.
pub const SET_RULES: &[(RefState, SetRule)] = &[
    (Instantiated, SetRule::StartValues),
    (InitializationMode, SetRule::Initialization),
    (StepComplete, SetRule::Stepping),
    (Event, SetRule::Stepping),
    (Ctm, SetRule::ContinuousInputs),
];

pub fn set_rule(s: RefState) -> SetRule {
    SET_RULES.iter().find(|(t, _)| *t == s).map_or(SetRule::Nothing, |(_, r)| *r)
}

/// The facts of one variable that the rules need.
pub trait VarFacts {
    fn causality(&self) -> Causality;
    fn variability(&self) -> Variability;
    fn initial(&self) -> Option<Initial>;
}

/// The `initial` that applies when the attribute is absent (section 2.2.7, table of defaults).
pub fn effective_initial(v: &impl VarFacts) -> Option<Initial> {
    v.initial().or(match (v.causality(), v.variability()) {
        (Causality::Parameter, _) => Some(Initial::Exact),
        (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
        (Causality::Input | Causality::Independent, _) => None,
        (_, Variability::Constant) => Some(Initial::Exact),
        _ => Some(Initial::Calculated),
    })
}

/// May fmi2Set{Real,...} write `v` in state `s`?
pub fn settable(v: &impl VarFacts, s: RefState) -> bool {
    if v.variability() == Variability::Constant {
        return false;
    }
    let initial = effective_initial(v);
    let input = v.causality() == Causality::Input;
    match set_rule(s) {
        SetRule::StartValues => input || matches!(initial, Some(Initial::Exact | Initial::Approx)),
        SetRule::Initialization => input || initial == Some(Initial::Exact),
        SetRule::Stepping => {
            input || (v.causality() == Causality::Parameter && v.variability() == Variability::Tunable)
        }
        SetRule::ContinuousInputs => input && v.variability() == Variability::Continuous,
        SetRule::Nothing => false,
    }
}

/// The choices the standard leaves to an FMU, as this reference requires them.
pub struct Policy;

impl Policy {
    /// fmi2FreeInstance and fmi2FreeFMUstate are accepted after fmi2Fatal.
    pub const FREE_AFTER_FATAL: bool = true;
    /// A communication point within this relative distance (of max(1, |t|))
    /// of the instance's time, or a step ending this close past the stop
    /// time, is the master's rounding and must be accepted.
    pub const ROUNDING: f64 = 1e-12;
    /// Beyond this relative distance a communication point, or the end of a
    /// step past the stop time, is wrong and must be rejected. (Between the
    /// two the FMU may decide; the generator never goes there.)
    pub const WRONG_TIME: f64 = 1e-6;
    /// fmi2Boolean is a C int: any value other than fmi2False (0) is true
    /// and reads back as fmi2True (1).
    pub const NONZERO_IS_TRUE: bool = true;
    /// fmi2Get*Status: the kinds an FMU without asynchronous steps can
    /// deliver are fmi2LastSuccessfulTime (fmi2GetRealStatus: the last
    /// communication point) and fmi2Terminated (fmi2GetBooleanStatus:
    /// fmi2False, the slave never asks to stop); any other valid kind gives
    /// fmi2Discard ("the status cannot be retrieved", section 4.2.3).
    pub const DELIVERABLE_STATUS: &'static [(Function, i32)] = &[
        (Function::GetRealStatus, crate::fmi2::FMI2_LAST_SUCCESSFUL_TIME),
        (Function::GetBooleanStatus, crate::fmi2::FMI2_TERMINATED),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_one_row_per_function_and_matches_the_standard_on_key_cells() {
        for r in CO_SIMULATION {
            assert_eq!(CO_SIMULATION.iter().filter(|q| q.function == r.function).count(), 1, "{}", r.name);
        }
        assert!(!Function::Terminate.legal_in(InitializationMode));
        assert!(Function::Terminate.legal_in(StepFailed));
        assert!(Function::GetReal.legal_in(Error) && !Function::SetReal.legal_in(Error));
        assert!(!Function::GetReal.legal_in(Instantiated));
        assert!(Function::DeSerializeFMUstate.legal_in(Error) && !Function::DeSerializeFMUstate.legal_in(Fatal));
        assert!(ALL_STATES.iter().all(|s| !Function::CancelStep.legal_in(*s)));
        assert!(!Function::GetStatus.legal_in(Error));
        assert!(ALL_STATES.iter().all(|s| !Function::SetTime.legal_in(*s)));
    }

    #[test]
    fn the_model_exchange_table_has_one_row_per_function_and_matches_the_standard_on_key_cells() {
        assert_eq!(MODEL_EXCHANGE.len(), CO_SIMULATION.len());
        for r in MODEL_EXCHANGE {
            assert_eq!(MODEL_EXCHANGE.iter().filter(|q| q.function == r.function).count(), 1, "{}", r.name);
            assert_eq!(r.name, r.function.name());
        }
        use Function as F;
        assert_eq!(F::ExitInitializationMode.me_row().next, Next::To(Event));
        assert!(F::SetContinuousStates.me_legal_in(Ctm) && !F::SetContinuousStates.me_legal_in(Event));
        assert!(F::NewDiscreteStates.me_legal_in(Event) && !F::NewDiscreteStates.me_legal_in(Ctm));
        assert!(F::CompletedIntegratorStep.me_legal_in(Ctm) && !F::CompletedIntegratorStep.me_legal_in(Event));
        assert!(F::SetReal.me_legal_in(Ctm) && !F::SetInteger.me_legal_in(Ctm));
        assert!(
            F::GetNominalsOfContinuousStates.me_legal_in(Instantiated) && !F::GetDerivatives.me_legal_in(Instantiated)
        );
        assert!(F::Terminate.me_legal_in(Ctm) && !F::Terminate.me_legal_in(InitializationMode));
        assert!(ALL_STATES.iter().all(|s| !F::DoStep.me_legal_in(*s) && !F::GetRealStatus.me_legal_in(*s)));
        assert!(ALL_STATES.iter().all(|s| !F::me_legal_in(F::SetFMUstate, *s) || *s != Fatal));
    }
}
