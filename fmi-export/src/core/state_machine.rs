//! The FMI 2.0 call sequences as bit masks in the style of the Reference
//! FMUs: co-simulation (standard section 4.2.4) and Model Exchange (section
//! 3.2.3) share Instantiated, InitializationMode, Terminated, Error and Fatal;
//! an instance of one interface never reaches the other's own states.

/// The states of an instance. `StepInProgress` never occurs: DoStep always
/// completes synchronously.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum MachineState {
    /// Created by fmi2Instantiate, before initialization: parameters and
    /// start values may be set.
    Instantiated = 1 << 0,
    /// Between enter and exit of Initialization Mode: the initial unknowns
    /// are computed from what is set.
    InitializationMode = 1 << 1,
    /// Co-simulation: the last step completed; the next may be taken (FMI 3.0:
    /// Step Mode).
    StepComplete = 1 << 2,
    /// Co-simulation: a step ended early (fmi2Discard, the model asked to stop):
    /// values can be read, no further step (FMI 3.0: Step Discarded).
    StepFailed = 1 << 3,
    /// Co-simulation: a step was cancelled (not reached: steps are synchronous).
    StepCanceled = 1 << 4,
    /// After fmi2Terminate: values can still be read, then freed or reset.
    Terminated = 1 << 5,
    /// After a call returned fmi2Error: values can be read; reset, a saved
    /// FMU state or free recover.
    Error = 1 << 6,
    /// After fmi2Fatal: only fmi2FreeInstance is allowed.
    Fatal = 1 << 7,
    /// Model Exchange: discrete states are updated (events, after initialization).
    EventMode = 1 << 8,
    /// Model Exchange: the master integrates the continuous states.
    ContinuousTimeMode = 1 << 9,
}

const ALL_STATES: [MachineState; 10] = {
    use MachineState::*;
    [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
        EventMode,
        ContinuousTimeMode,
    ]
};

impl MachineState {
    /// The state as a one-bit mask, to test against [`Function::allowed_states`].
    #[inline]
    pub const fn bit(self) -> u16 {
        self as u16
    }

    /// The core's name of the state (FMI 2.0's, sections 4.2.4 and 3.2.3).
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "Instantiated",
            MachineState::InitializationMode => "InitializationMode",
            MachineState::StepComplete => "StepComplete",
            MachineState::StepFailed => "StepFailed",
            MachineState::StepCanceled => "StepCanceled",
            MachineState::Terminated => "Terminated",
            MachineState::Error => "Error",
            MachineState::Fatal => "Fatal",
            MachineState::EventMode => "EventMode",
            MachineState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }

    /// The state's number in serialized FMU states (its bit position).
    pub fn code(self) -> u8 {
        self.bit().trailing_zeros() as u8
    }

    /// The state with serialized number `code` ([`MachineState::code`]); `None`
    /// for a number no state has (a corrupt serialized state).
    pub fn from_code(code: u8) -> Option<Self> {
        ALL_STATES.into_iter().find(|s| s.code() == code)
    }
}

use MachineState as S;

const INSTANTIATED: u16 = S::Instantiated as u16;
const INIT: u16 = S::InitializationMode as u16;
const STEP_COMPLETE: u16 = S::StepComplete as u16;
const STEP_FAILED: u16 = S::StepFailed as u16;
const STEP_CANCELED: u16 = S::StepCanceled as u16;
const TERMINATED: u16 = S::Terminated as u16;
const ERROR: u16 = S::Error as u16;
const FATAL: u16 = S::Fatal as u16;
const EVENT: u16 = S::EventMode as u16;
const CONTINUOUS: u16 = S::ContinuousTimeMode as u16;

/// Every state but Fatal: after fmi2Fatal only fmi2FreeInstance is allowed.
const ALIVE: u16 =
    INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | EVENT | CONTINUOUS;

/// Where values can be read: after initialization started, until freed
/// (an instance in the error state still shows its last values).
const READABLE: u16 = INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | EVENT | CONTINUOUS;

/// The functions of the API that take an instance, each with the states in
/// which it may be called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// fmi2SetDebugLogging.
    SetDebugLogging,
    /// fmi2FreeInstance.
    FreeInstance,
    /// fmi2SetupExperiment.
    SetupExperiment,
    /// fmi2EnterInitializationMode.
    EnterInitializationMode,
    /// fmi2ExitInitializationMode.
    ExitInitializationMode,
    /// fmi2Terminate.
    Terminate,
    /// fmi2Reset.
    Reset,
    /// fmi2GetReal, fmi2GetInteger, fmi2GetBoolean, fmi2GetString.
    GetValues,
    /// fmi2SetReal.
    SetValues,
    /// fmi2SetInteger, fmi2SetBoolean, fmi2SetString: discrete variables,
    /// not in Continuous-Time Mode (FMI 2.0.4 section 3.2.3: those rows have
    /// no "x" there; only continuous inputs change between events).
    SetDiscreteValues,
    /// fmi2GetFMUstate, fmi2SetFMUstate and the serialization calls.
    FmuState,
    /// fmi2FreeFMUstate.
    FreeFmuState,
    /// fmi2GetDirectionalDerivative.
    GetDirectionalDerivative,
    /// fmi2SetRealInputDerivatives.
    SetRealInputDerivatives,
    /// fmi2GetRealOutputDerivatives.
    GetRealOutputDerivatives,
    /// fmi2DoStep.
    DoStep,
    /// fmi2CancelStep.
    CancelStep,
    /// fmi2GetStatus and its typed variants.
    GetStatus,
    // Model Exchange
    /// fmi2EnterEventMode.
    EnterEventMode,
    /// fmi2NewDiscreteStates.
    NewDiscreteStates,
    /// fmi2EnterContinuousTimeMode.
    EnterContinuousTimeMode,
    /// fmi2CompletedIntegratorStep.
    CompletedIntegratorStep,
    /// fmi2SetTime.
    SetTime,
    /// fmi2SetContinuousStates.
    SetContinuousStates,
    /// fmi2GetEventIndicators.
    GetEventIndicators,
    /// fmi2GetContinuousStates.
    GetContinuousStates,
    /// fmi2GetDerivatives.
    GetDerivatives,
    /// fmi2GetNominalsOfContinuousStates.
    GetNominalsOfContinuousStates,
}

impl Function {
    /// The states in which the function may be called, as a mask of
    /// [`MachineState::bit`]s (FMI 2.0 sections 4.2.4 and 3.2.3).
    #[inline]
    pub const fn allowed_states(self) -> u16 {
        use Function::*;
        match self {
            SetDebugLogging => ALIVE,
            FreeInstance => ALIVE | FATAL,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP_COMPLETE | STEP_FAILED | EVENT | CONTINUOUS,
            Reset => ALIVE,
            GetValues => READABLE,
            SetValues => INSTANTIATED | INIT | STEP_COMPLETE | EVENT | CONTINUOUS,
            SetDiscreteValues => INSTANTIATED | INIT | STEP_COMPLETE | EVENT,
            FmuState => ALIVE,
            // Freeing memory is always allowed, so a fatal instance leaks nothing.
            FreeFmuState => ALIVE | FATAL,
            GetDirectionalDerivative => READABLE,
            SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
            DoStep => STEP_COMPLETE,
            // Only while a step is in progress, which never happens here.
            CancelStep => 0,
            GetStatus => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED,
            EnterEventMode => EVENT | CONTINUOUS,
            NewDiscreteStates | EnterContinuousTimeMode => EVENT,
            CompletedIntegratorStep | SetContinuousStates => CONTINUOUS,
            SetTime => EVENT | CONTINUOUS,
            GetEventIndicators | GetContinuousStates => INIT | EVENT | CONTINUOUS | TERMINATED | ERROR,
            GetDerivatives => INIT | EVENT | CONTINUOUS | TERMINATED | ERROR,
            GetNominalsOfContinuousStates => INSTANTIATED | INIT | EVENT | CONTINUOUS | TERMINATED | ERROR,
        }
    }

    /// The Model Exchange functions: a co-simulation instance rejects them.
    #[inline]
    pub const fn model_exchange_only(self) -> bool {
        use Function::*;
        matches!(
            self,
            EnterEventMode
                | NewDiscreteStates
                | EnterContinuousTimeMode
                | CompletedIntegratorStep
                | SetTime
                | SetContinuousStates
                | GetEventIndicators
                | GetContinuousStates
                | GetDerivatives
                | GetNominalsOfContinuousStates
        )
    }

    /// The co-simulation functions: a Model Exchange instance rejects them.
    #[inline]
    pub const fn co_simulation_only(self) -> bool {
        use Function::*;
        matches!(self, DoStep | CancelStep | GetStatus | SetRealInputDerivatives | GetRealOutputDerivatives)
    }

    /// Whether the function may be called in `state`.
    #[inline]
    pub const fn allows(self, state: MachineState) -> bool {
        self.allowed_states() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_state_allows_only_get_reset_free_and_fmu_state() {
        let allowed: Vec<Function> = ALL.iter().copied().filter(|f| f.allows(S::Error)).collect();
        assert_eq!(
            allowed,
            vec![
                Function::SetDebugLogging,
                Function::FreeInstance,
                Function::Reset,
                Function::GetValues,
                Function::FmuState,
                Function::FreeFmuState,
                Function::GetDirectionalDerivative,
                Function::GetRealOutputDerivatives,
                Function::GetEventIndicators,
                Function::GetContinuousStates,
                Function::GetDerivatives,
                Function::GetNominalsOfContinuousStates,
            ]
        );
    }

    #[test]
    fn fatal_state_allows_only_free() {
        let allowed: Vec<Function> = ALL.iter().copied().filter(|f| f.allows(S::Fatal)).collect();
        assert_eq!(allowed, vec![Function::FreeInstance, Function::FreeFmuState]);
    }

    #[test]
    fn do_step_only_after_initialization() {
        for s in [S::Instantiated, S::InitializationMode, S::Terminated, S::Error, S::StepFailed] {
            assert!(!Function::DoStep.allows(s), "{s:?}");
        }
        assert!(Function::DoStep.allows(S::StepComplete));
    }

    #[test]
    fn state_codes_round_trip() {
        for s in ALL_STATES {
            assert_eq!(MachineState::from_code(s.code()), Some(s));
        }
        assert_eq!(MachineState::from_code(10), None);
    }

    #[test]
    fn co_simulation_and_model_exchange_functions_stay_in_their_own_states() {
        for f in [Function::DoStep, Function::GetStatus, Function::GetRealOutputDerivatives] {
            assert!(!f.allows(S::EventMode) && !f.allows(S::ContinuousTimeMode), "{f:?}");
        }
        for f in ALL.iter().copied().filter(|f| {
            matches!(
                f,
                Function::EnterEventMode
                    | Function::NewDiscreteStates
                    | Function::EnterContinuousTimeMode
                    | Function::CompletedIntegratorStep
                    | Function::SetTime
                    | Function::SetContinuousStates
            )
        }) {
            for s in [S::StepComplete, S::StepFailed, S::StepCanceled, S::Instantiated, S::InitializationMode] {
                assert!(!f.allows(s), "{f:?} in {s:?}");
            }
        }
        assert!(Function::SetContinuousStates.allows(S::ContinuousTimeMode));
        assert!(!Function::SetContinuousStates.allows(S::EventMode));
        assert!(Function::NewDiscreteStates.allows(S::EventMode));
        assert!(!Function::NewDiscreteStates.allows(S::ContinuousTimeMode));
        assert!(Function::SetValues.allows(S::ContinuousTimeMode));
        assert!(!Function::SetDiscreteValues.allows(S::ContinuousTimeMode));
        assert!(Function::SetDiscreteValues.allows(S::EventMode));
    }

    const ALL: [Function; 28] = [
        Function::SetDebugLogging,
        Function::FreeInstance,
        Function::SetupExperiment,
        Function::EnterInitializationMode,
        Function::ExitInitializationMode,
        Function::Terminate,
        Function::Reset,
        Function::GetValues,
        Function::SetValues,
        Function::SetDiscreteValues,
        Function::FmuState,
        Function::FreeFmuState,
        Function::GetDirectionalDerivative,
        Function::SetRealInputDerivatives,
        Function::GetRealOutputDerivatives,
        Function::DoStep,
        Function::CancelStep,
        Function::GetStatus,
        Function::EnterEventMode,
        Function::NewDiscreteStates,
        Function::EnterContinuousTimeMode,
        Function::CompletedIntegratorStep,
        Function::SetTime,
        Function::SetContinuousStates,
        Function::GetEventIndicators,
        Function::GetContinuousStates,
        Function::GetDerivatives,
        Function::GetNominalsOfContinuousStates,
    ];
}
