//! The FMI 2.0 co-simulation call sequence (standard section 4.2.4, state
//! machine of the slave), as bit masks in the style of the Reference FMUs.

/// The states of a co-simulation slave. `StepInProgress` never occurs: DoStep
/// always completes synchronously.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum MachineState {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    StepCanceled = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
}

impl MachineState {
    pub fn bit(self) -> u8 {
        self as u8
    }
    pub fn from_u8(b: u8) -> Option<Self> {
        use MachineState::*;
        [Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error, Fatal]
            .into_iter()
            .find(|s| s.bit() == b)
    }
}

use MachineState as S;

const INSTANTIATED: u8 = S::Instantiated as u8;
const INIT: u8 = S::InitializationMode as u8;
const STEP_COMPLETE: u8 = S::StepComplete as u8;
const STEP_FAILED: u8 = S::StepFailed as u8;
const STEP_CANCELED: u8 = S::StepCanceled as u8;
const TERMINATED: u8 = S::Terminated as u8;
const ERROR: u8 = S::Error as u8;
const FATAL: u8 = S::Fatal as u8;

/// Every state but Fatal: after fmi2Fatal only fmi2FreeInstance is allowed.
const ALIVE: u8 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;

/// The functions of the API that take an instance, each with the states in
/// which it may be called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
    FmuState,
    FreeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

impl Function {
    pub fn allowed_states(self) -> u8 {
        use Function::*;
        match self {
            SetDebugLogging => ALIVE,
            FreeInstance => ALIVE | FATAL,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP_COMPLETE | STEP_FAILED,
            Reset => ALIVE,
            GetValues => INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
            SetValues => INSTANTIATED | INIT | STEP_COMPLETE,
            FmuState => ALIVE,
            // Freeing memory is always allowed, so a fatal instance leaks nothing.
            FreeFmuState => ALIVE | FATAL,
            GetDirectionalDerivative => INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
            SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR,
            DoStep => STEP_COMPLETE,
            // Only while a step is in progress, which never happens here.
            CancelStep => 0,
            GetStatus => STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED,
        }
    }

    pub fn allows(self, state: MachineState) -> bool {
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
                Function::GetRealOutputDerivatives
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
    fn state_bits_round_trip() {
        for s in [
            S::Instantiated,
            S::InitializationMode,
            S::StepComplete,
            S::StepFailed,
            S::StepCanceled,
            S::Terminated,
            S::Error,
            S::Fatal,
        ] {
            assert_eq!(MachineState::from_u8(s.bit()), Some(s));
        }
        assert_eq!(MachineState::from_u8(3), None);
    }

    const ALL: [Function; 17] = [
        Function::SetDebugLogging,
        Function::FreeInstance,
        Function::SetupExperiment,
        Function::EnterInitializationMode,
        Function::ExitInitializationMode,
        Function::Terminate,
        Function::Reset,
        Function::GetValues,
        Function::SetValues,
        Function::FmuState,
        Function::FreeFmuState,
        Function::GetDirectionalDerivative,
        Function::SetRealInputDerivatives,
        Function::GetRealOutputDerivatives,
        Function::DoStep,
        Function::CancelStep,
        Function::GetStatus,
    ];
}
