//! Every FMI 3.0 function the plant implements, called in every state of
//! both interfaces, against a table of allowed calls written here from the
//! FMI 3.0 standard's state machines (section 3.2: Model Exchange, section
//! 4.2: Co-Simulation; the function lists of each state), not from the
//! layer's `state_machine.rs`: allowed -> fmi3OK, refused -> fmi3Error with
//! "illegal call sequence" or the interface named. Where the layer is
//! stricter than the standard it is listed in [`stricter`], with the reason.

use fmi_export::fmi3::types::*;
use fmi_export::FmuModel;
use fmi_testing::log::{fmi3_log_message, Log};
use fmu_plant::__fmi3_exports::*;
use fmu_plant::AuvDepthPlant;
use std::ffi::CString;
use std::ptr;

const OK: fmi3Status = 0;
const ERROR: fmi3Status = 3;
const NX: usize = 7;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Interface {
    Me,
    Cs,
}

/// The FMI 3.0 states an instance of this FMU can be in (Co-Simulation
/// without Event Mode: hasEventMode is false).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    Terminated,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum F {
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat64,
    SetFloat64,
    GetFMUState,
    DoStep,
    EnterStepMode,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    UpdateDiscreteStates,
}

const ALL_F: [F; 18] = [
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::EnterEventMode,
    F::Terminate,
    F::Reset,
    F::GetFloat64,
    F::SetFloat64,
    F::GetFMUState,
    F::DoStep,
    F::EnterStepMode,
    F::EnterContinuousTimeMode,
    F::CompletedIntegratorStep,
    F::SetTime,
    F::SetContinuousStates,
    F::GetContinuousStateDerivatives,
    F::GetContinuousStates,
    F::GetNominalsOfContinuousStates,
    F::UpdateDiscreteStates,
];

/// The standard's table: may `f` be called in `s` of an instance of `i`?
/// (Model Exchange functions exist only for ME instances, DoStep and
/// EnterStepMode only for CS; fmi3EnterEventMode in CS needs
/// eventModeUsed, which this FMU refuses, so Step Mode never allows it;
/// fmi3EnterStepMode leaves Event Mode or Initialization Mode of a CS
/// instance with Event Mode only.)
fn standard(i: Interface, s: St, f: F) -> bool {
    use St::*;
    let me = i == Interface::Me;
    match f {
        F::EnterInitializationMode => s == Instantiated,
        F::ExitInitializationMode => s == InitializationMode,
        F::EnterEventMode => me && matches!(s, ContinuousTimeMode),
        F::Terminate => matches!(s, EventMode | ContinuousTimeMode | StepMode),
        F::Reset | F::GetFMUState => true,
        F::GetFloat64 => {
            matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepMode | Terminated)
        }
        // (a continuous input: settable in Continuous-Time Mode too)
        F::SetFloat64 => matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepMode),
        F::DoStep => !me && s == StepMode,
        F::EnterStepMode => false,
        F::EnterContinuousTimeMode => me && s == EventMode,
        F::CompletedIntegratorStep | F::SetContinuousStates => me && s == ContinuousTimeMode,
        F::SetTime => me && matches!(s, EventMode | ContinuousTimeMode),
        F::GetContinuousStateDerivatives | F::GetContinuousStates => {
            me && matches!(s, InitializationMode | EventMode | ContinuousTimeMode | Terminated)
        }
        F::GetNominalsOfContinuousStates => {
            me && matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated)
        }
        F::UpdateDiscreteStates => me && s == EventMode,
    }
}

/// Where the layer refuses what the standard allows, and why.
fn stricter(_i: Interface, s: St, f: F) -> Option<&'static str> {
    match (s, f) {
        (St::Instantiated, F::GetFloat64) => Some("values are readable from Initialization Mode on (as in FMI 2.0)"),
        _ => None,
    }
}

struct Inst {
    log: Box<Log>,
    c: fmi3Instance,
    x: [f64; NX],
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

/// A fresh instance brought to `s` by legal calls (None: `s` does not occur in `i`).
fn reach(i: Interface, s: St) -> Option<Inst> {
    let token = CString::new(AuvDepthPlant::info().guid.clone()).unwrap();
    let log: Box<Log> = Box::new(Log::fmi3());
    let env = log.environment();
    let c = unsafe {
        match i {
            Interface::Me => fmi3InstantiateModelExchange(
                c"t".as_ptr(),
                token.as_ptr(),
                ptr::null(),
                0,
                0,
                env,
                Some(fmi3_log_message),
            ),
            Interface::Cs => fmi3InstantiateCoSimulation(
                c"t".as_ptr(),
                token.as_ptr(),
                ptr::null(),
                0,
                0,
                0,
                0,
                ptr::null(),
                0,
                env,
                Some(fmi3_log_message),
                None,
            ),
        }
    };
    assert!(!c.is_null());
    let mut inst = Inst { log, c, x: [0.0; NX] };
    let ok = |st: fmi3Status, what: &str| assert_eq!(st, OK, "reaching {s:?} in {i:?}: {what}");
    let occurs =
        !matches!((i, s), (Interface::Me, St::StepMode) | (Interface::Cs, St::EventMode | St::ContinuousTimeMode));
    if !occurs {
        return None;
    }
    unsafe {
        if s == St::Instantiated {
            return Some(inst);
        }
        ok(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), "enter");
        if s == St::InitializationMode {
            return Some(inst);
        }
        ok(fmi3ExitInitializationMode(c), "exit");
        if i == Interface::Me {
            ok(fmi3GetContinuousStates(c, inst.x.as_mut_ptr(), NX), "x");
            if s == St::ContinuousTimeMode {
                ok(fmi3EnterContinuousTimeMode(c), "continuous");
            }
        }
        if s == St::Terminated {
            ok(fmi3Terminate(c), "terminate");
        }
    }
    Some(inst)
}

fn call(inst: &mut Inst, f: F) -> fmi3Status {
    let c = inst.c;
    let vr = [AuvDepthPlant::info().by_name("delta_e").unwrap().value_reference];
    let (mut b1, mut b2, mut b3, mut b4, mut b5) = (0u8, 0u8, 0u8, 0u8, 0u8);
    let mut r = 0.0;
    let mut buf = [0.0; NX];
    unsafe {
        match f {
            F::EnterInitializationMode => fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
            F::ExitInitializationMode => fmi3ExitInitializationMode(c),
            F::EnterEventMode => fmi3EnterEventMode(c),
            F::Terminate => fmi3Terminate(c),
            F::Reset => fmi3Reset(c),
            F::GetFloat64 => fmi3GetFloat64(c, vr.as_ptr(), 1, &mut r, 1),
            F::SetFloat64 => fmi3SetFloat64(c, vr.as_ptr(), 1, [0.01].as_ptr(), 1),
            F::GetFMUState => {
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = fmi3GetFMUState(c, &mut s);
                fmi3FreeFMUState(c, &mut s);
                st
            }
            F::DoStep => fmi3DoStep(c, 0.0, 0.01, 1, &mut b1, &mut b2, &mut b3, &mut r),
            F::EnterStepMode => fmi3EnterStepMode(c),
            F::EnterContinuousTimeMode => fmi3EnterContinuousTimeMode(c),
            F::CompletedIntegratorStep => fmi3CompletedIntegratorStep(c, 1, &mut b1, &mut b2),
            F::SetTime => fmi3SetTime(c, 0.0),
            F::SetContinuousStates => fmi3SetContinuousStates(c, inst.x.as_ptr(), NX),
            F::GetContinuousStateDerivatives => fmi3GetContinuousStateDerivatives(c, buf.as_mut_ptr(), NX),
            F::GetContinuousStates => fmi3GetContinuousStates(c, buf.as_mut_ptr(), NX),
            F::GetNominalsOfContinuousStates => fmi3GetNominalsOfContinuousStates(c, buf.as_mut_ptr(), NX),
            F::UpdateDiscreteStates => fmi3UpdateDiscreteStates(c, &mut b1, &mut b2, &mut b3, &mut b4, &mut b5, &mut r),
        }
    }
}

#[test]
fn every_function_in_every_state_as_the_standard_says() {
    let mut checked = 0;
    let mut problems = Vec::new();
    for i in [Interface::Me, Interface::Cs] {
        for s in [
            St::Instantiated,
            St::InitializationMode,
            St::EventMode,
            St::ContinuousTimeMode,
            St::StepMode,
            St::Terminated,
        ] {
            for f in ALL_F {
                let Some(mut inst) = reach(i, s) else { continue };
                inst.log.clear();
                let allowed = standard(i, s, f) && stricter(i, s, f).is_none();
                let status = call(&mut inst, f);
                let last = inst.log.last();
                checked += 1;
                if allowed && status != OK {
                    problems.push(format!("{i:?} {s:?} {f:?}: allowed, got {status}: {last}"));
                } else if !allowed {
                    let named = last.contains("illegal call sequence") || last.contains("not available in an instance");
                    if status != ERROR || !named || last.contains("fmi2") {
                        problems.push(format!("{i:?} {s:?} {f:?}: refused expected, got {status}: {last:?}"));
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} of {checked} calls differ from the table:\n{}",
        problems.len(),
        problems.join("\n")
    );
    assert_eq!(checked, (5 + 4) * ALL_F.len(), "ME: 5 states, CS: 4 states, every function in each");
}
