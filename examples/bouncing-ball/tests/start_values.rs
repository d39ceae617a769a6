//! The states h and v are outputs with initial = exact: a master sets their
//! start values before initialization ends (and only then), as in the
//! Reference FMU.

use bouncing_ball::BouncingBall;
use fmi_export::FmuModel;
use fmi_testing::fmi2_api;
use fmi_testing::harness::{Fmu, ERROR, OK};
use std::ffi::CString;

#[test]
fn start_height_is_set_before_initialization_and_refused_after() {
    let guid = CString::new(BouncingBall::info().guid.as_str()).unwrap();
    let fmu = Fmu::new(&fmi2_api!(bouncing_ball::__fmi2_exports), &guid, false).unwrap();
    let (h, v) = (1, 3);
    assert_eq!(fmu.set_reals(&[h, v], &[2.0, 0.5]), OK, "{}", fmu.log.last());
    assert_eq!(fmu.setup(0.0, Some(3.0)), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_reals(&[h], &[2.5]), OK, "{}", fmu.log.last());
    assert_eq!(fmu.exit(), OK);
    let mut x = [0.0; 2];
    assert_eq!(fmu.get_reals(&[h, v], &mut x), OK);
    assert_eq!(x, [2.5, 0.5]);
    // One Euler step of 1e-3 from the set start: h += 1e-3 v, v += 1e-3 g.
    assert_eq!(fmu.step(0.0, 1e-3), OK);
    assert_eq!(fmu.get_reals(&[h, v], &mut x), OK);
    assert_eq!(x, [2.5 + 1e-3 * 0.5, 0.5 + 1e-3 * -9.81]);
    assert_eq!(fmu.set_reals(&[h], &[1.0]), ERROR);
    let msg = fmu.log.last();
    assert!(msg.contains("cannot set 'h'") && msg.contains("output"), "{msg}");
}
