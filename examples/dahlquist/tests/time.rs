//! The `time` variable is the layer's clock (the model keeps no time): the
//! start time before and in Initialization Mode, and in co-simulation the
//! Euler solver's grid time start + n step, as the Reference FMU's `time`
//! (a communication step of 0.25 takes two solver steps of 0.1: time 0.2).

use dahlquist::Dahlquist;
use fmi_export::core::instance::Instance;
use fmi_export::core::logging::Logger;
use std::ffi::CString;

const TIME: u32 = 0;
const X: u32 = 1;

fn read(inst: &mut Instance<Dahlquist>, vr: u32) -> f64 {
    let mut out = [f64::NAN];
    inst.get_real(&[vr], &mut out).unwrap();
    out[0]
}

fn instance(interface: fmi_export::Interface) -> Instance<Dahlquist> {
    Instance::new(CString::new("time").unwrap(), Logger::silent(), interface, &fmi_export::fmi2::NAMES)
}

#[test]
fn time_reads_the_start_time_then_the_solvers_grid() {
    let mut inst = instance(fmi_export::Interface::CoSimulation);
    inst.setup_experiment(None, 1.5, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert_eq!(read(&mut inst, TIME), 1.5);
    inst.exit_initialization_mode().unwrap();
    assert_eq!(read(&mut inst, TIME), 1.5);
    inst.do_step(1.5, 0.25).unwrap();
    // Two solver steps: x = 0.9^2, time = 1.5 + 2 * 0.1 (not the communication point 1.75).
    assert_eq!(read(&mut inst, X), 0.9 * 0.9);
    assert_eq!(read(&mut inst, TIME).to_bits(), (1.5 + 2.0 * 0.1f64).to_bits());
    assert_eq!(inst.time(), 1.75);
    // The fast path (all references Real) and the general path agree.
    let mut both = [f64::NAN; 2];
    inst.get_real(&[X, TIME], &mut both).unwrap();
    assert_eq!(both, [0.9 * 0.9, 1.5 + 2.0 * 0.1]);
}

#[test]
fn in_model_exchange_time_reads_what_the_master_set() {
    let mut inst = instance(fmi_export::Interface::ModelExchange);
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.enter_continuous_time_mode().unwrap();
    inst.set_time(0.37).unwrap();
    assert_eq!(read(&mut inst, TIME), 0.37);
}
