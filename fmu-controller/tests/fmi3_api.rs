//! NnDepthController through its FMI 3.0 symbols: co-simulation against the
//! FMI 2.0 calls of the same binary bit for bit (both structures, the
//! Enumeration `structure` written with fmi3SetInt64), no Model Exchange,
//! and the refusals of the FMI 3.0 types.

use fmi_export::fmi2::types::fmi2Component;
use fmi_export::fmi3::types::*;
use fmi_export::FmuModel;
use fmi_testing::log::{callbacks, fmi3_log_message, Log};
use fmu_controller::__fmi2_exports as fmi2;
use fmu_controller::__fmi3_exports::*;
use fmu_controller::NnDepthController;
use std::ffi::CString;
use std::ptr;

const OK: fmi3Status = 0;
const ERROR: fmi3Status = 3;

fn vr(name: &str) -> u32 {
    NnDepthController::info().by_name(name).unwrap_or_else(|| panic!("no variable {name}")).value_reference
}

fn token() -> CString {
    CString::new(NnDepthController::info().guid.clone()).unwrap()
}

fn cs3(log: &Log) -> fmi3Instance {
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"c3".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            log.environment(),
            Some(fmi3_log_message),
            None,
        )
    };
    assert!(!c.is_null(), "{:?}", log.entries());
    c
}

/// Run both APIs over 20 s at 10 ms with the same synthetic sensor signals;
/// `structure` is set before initialization (FMI 2.0: Integer, FMI 3.0: Int64).
fn compare(structure: i32) {
    let log3 = Log::fmi3();
    let c3 = cs3(&log3);
    let log2 = Box::<Log>::default();
    let functions = Box::new(callbacks(&log2));
    let c2: fmi2Component =
        unsafe { fmi2::fmi2Instantiate(c"c2".as_ptr(), 1, token().as_ptr(), ptr::null(), &*functions, 0, 0) };
    assert!(!c2.is_null());
    let sensors: Vec<u32> = ["y_e", "dy_e", "theta", "omega_z1", "v"].iter().map(|n| vr(n)).collect();
    let outputs: Vec<u32> = NnDepthController::info()
        .variables()
        .iter()
        .filter(|v| v.causality == fmi_export::Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    let s = [vr("structure")];
    unsafe {
        assert_eq!(fmi3SetInt64(c3, s.as_ptr(), 1, [i64::from(structure)].as_ptr(), 1), OK, "{:?}", log3.entries());
        assert_eq!(fmi2::fmi2SetInteger(c2, s.as_ptr(), 1, [structure].as_ptr()), OK);
        assert_eq!(fmi3EnterInitializationMode(c3, 0, 0.0, 0.0, 1, 20.0), OK);
        assert_eq!(fmi2::fmi2SetupExperiment(c2, 0, 0.0, 0.0, 1, 20.0), OK);
        assert_eq!(fmi2::fmi2EnterInitializationMode(c2), OK);
        let mut k3 = [0i64];
        assert_eq!(fmi3GetInt64(c3, s.as_ptr(), 1, k3.as_mut_ptr(), 1), OK);
        assert_eq!(k3[0], i64::from(structure));
        assert_eq!(fmi3ExitInitializationMode(c3), OK, "{:?}", log3.entries());
        assert_eq!(fmi2::fmi2ExitInitializationMode(c2), OK);
        let (mut o3, mut o2) = (vec![0.0; outputs.len()], vec![0.0; outputs.len()]);
        let mut moved = 0.0f64;
        for k in 0..2000 {
            let t = k as f64 * 0.01;
            let y = 50.0 * (1.0 - (-t / 5.0).exp());
            let x = [y, 10.0 * (-t / 5.0).exp(), 0.05 * (t * 0.9).sin(), 0.02 * (t * 1.3).cos(), 30.0];
            assert_eq!(fmi3SetFloat64(c3, sensors.as_ptr(), 5, x.as_ptr(), 5), OK);
            assert_eq!(fmi2::fmi2SetReal(c2, sensors.as_ptr(), 5, x.as_ptr()), OK);
            assert_eq!(fmi3GetFloat64(c3, outputs.as_ptr(), outputs.len(), o3.as_mut_ptr(), o3.len()), OK);
            assert_eq!(fmi2::fmi2GetReal(c2, outputs.as_ptr(), outputs.len(), o2.as_mut_ptr()), OK);
            for (i, (a, b)) in o3.iter().zip(&o2).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "output {} at t = {t}", outputs[i]);
            }
            moved = moved.max(o3[0].abs());
            let (mut e, mut term, mut early, mut last) = (9u8, 9u8, 9u8, 0.0);
            assert_eq!(fmi3DoStep(c3, t, 0.01, 1, &mut e, &mut term, &mut early, &mut last), OK);
            assert_eq!((e, term, early, last), (0, 0, 0, t + 0.01));
            assert_eq!(fmi2::fmi2DoStep(c2, t, 0.01, 1), OK);
        }
        assert!(moved > 1e-3, "the controller must act (max |delta_e| = {moved})");
        fmi3FreeInstance(c3);
        fmi2::fmi2FreeInstance(c2);
    }
}

#[test]
fn co_simulation_equals_fmi2_bit_for_bit_pitch_cascade() {
    compare(fmu_controller::PITCH_CASCADE);
}

#[test]
fn co_simulation_equals_fmi2_bit_for_bit_depth_law() {
    compare(fmu_controller::DEPTH);
}

#[test]
fn no_model_exchange_and_fmi3_types_are_checked() {
    let log = Log::fmi3();
    let me = unsafe {
        fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            0,
            0,
            log.environment(),
            Some(fmi3_log_message),
        )
    };
    assert!(me.is_null());
    assert!(log.entries()[0].message.contains("co-simulation FMU only"));
    let c = cs3(&log);
    unsafe {
        let mut k = [0i32];
        assert_eq!(fmi3SetInt32(c, [vr("hidden")].as_ptr(), 1, [12].as_ptr(), 1), OK);
        assert_eq!(fmi3SetInt32(c, [vr("structure")].as_ptr(), 1, [1].as_ptr(), 1), ERROR);
        let msg = log.last();
        assert!(msg.contains("'structure'") && msg.contains("fmi3SetInt64"), "{msg}");
        fmi3Reset(c);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3GetInt32(c, [vr("hidden")].as_ptr(), 1, k.as_mut_ptr(), 1), OK);
        assert_eq!(k[0], 10, "Reset restored the default");
        let mut b = [9u8];
        assert_eq!(fmi3GetBoolean(c, [vr("known_terms")].as_ptr(), 1, b.as_mut_ptr(), 1), OK);
        assert!(b[0] <= 1);
        fmi3FreeInstance(c);
    }
}
