//! The port reproduces the Reference FMU's result (tests/data, with its
//! license): in co-simulation through fmi2DoStep at the reference step, and
//! in Model Exchange under an explicit-Euler master at the Reference FMU's
//! fixed solver step, both through the C API.

use fmi_export::FmuModel;
use reference_master::{api, assert_matches, co_simulation, columns, model_exchange, Reference};
use vanderpol::{VanDerPol, FIXED_SOLVER_STEP};

const REFERENCE: &str = include_str!("data/VanDerPol_out.csv");

fn reference() -> Reference {
    Reference::parse(REFERENCE)
}

#[test]
fn co_simulation_reproduces_the_reference() {
    let r = reference();
    let e = VanDerPol::default_experiment();
    let result = co_simulation(
        &api!(vanderpol::__fmi2_exports),
        &VanDerPol::info().guid,
        &columns::<VanDerPol>(&r.names),
        e.stop_time,
        e.step_size,
    );
    assert_matches("VanDerPol CS", &result, &r, 1e-9);
}

#[test]
fn model_exchange_with_explicit_euler_reproduces_the_reference() {
    let r = reference();
    let e = VanDerPol::default_experiment();
    let result = model_exchange(
        &api!(vanderpol::__fmi2_exports),
        &VanDerPol::info().guid,
        &columns::<VanDerPol>(&r.names),
        (VanDerPol::info().n_states(), VanDerPol::EVENT_INDICATORS),
        e.stop_time,
        FIXED_SOLVER_STEP,
        e.step_size,
    );
    assert_matches("VanDerPol ME", &result, &r, 1e-9);
}
