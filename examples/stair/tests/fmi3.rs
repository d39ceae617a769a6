//! Stair through its FMI 3.0 co-simulation API: the model's request to stop
//! (counter 10 at t = 9 s) ends fmi3DoStep with fmi3OK, terminateSimulation
//! and lastSuccessfulTime = 9 s (as the Reference FMUs' fmi3DoStep); the
//! instance then accepts fmi3Terminate.

use fmi_export::FmuModel;
use stair::__fmi3_exports::*;
use stair::Stair;
use std::ffi::CString;
use std::ptr;

#[test]
fn do_step_reports_the_models_request_to_stop() {
    let token = CString::new(Stair::info().guid.clone()).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"stair".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    let counter = [Stair::info().by_name("counter").unwrap().value_reference];
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(c), 0);
        let h = 0.2;
        let mut stopped = None;
        for k in 0..100 {
            let t = k as f64 * h;
            let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
            let status = fmi3DoStep(c, t, h, 1, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!(status, 0, "t = {t}");
            assert_eq!((event, early), (0, 0));
            if terminate != 0 {
                stopped = Some((t, last));
                break;
            }
            assert_eq!(last, t + h);
        }
        let (t, last) = stopped.expect("Stair asks to stop at counter 10");
        assert!(
            (last - 9.0).abs() < 1e-9 && t <= last && last <= t + 0.2 + 1e-12,
            "stopped at {last} in the step from {t}"
        );
        let mut k = [0i32];
        assert_eq!(fmi3GetInt32(c, counter.as_ptr(), 1, k.as_mut_ptr(), 1), 0);
        assert_eq!(k[0], 10);
        // Step Discarded: what follows is fmi3Terminate.
        assert_eq!(fmi3Terminate(c), 0);
        fmi3FreeInstance(c);
    }
}
