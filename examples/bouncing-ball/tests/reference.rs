//! The port reproduces the Reference FMU's result (tests/data, with its
//! license): in co-simulation through fmi2DoStep at the reference step, and
//! in Model Exchange under an explicit-Euler master at the Reference FMU's
//! fixed solver step, both through the C API.

use bouncing_ball::{BouncingBall, FIXED_SOLVER_STEP};
use fmi_export::FmuModel;
use reference_master::{api, assert_matches, co_simulation, columns, model_exchange, Reference};

const REFERENCE: &str = include_str!("data/BouncingBall_out.csv");

fn reference() -> Reference {
    Reference::parse(REFERENCE)
}

#[test]
fn co_simulation_reproduces_the_reference() {
    let r = reference();
    let e = BouncingBall::default_experiment();
    let result = co_simulation(
        &api!(bouncing_ball::__fmi2_exports),
        &BouncingBall::info().guid,
        &columns::<BouncingBall>(&r.names),
        e.stop_time,
        e.step_size,
    );
    assert_matches("BouncingBall CS", &result, &r, 1e-9);
}

#[test]
fn model_exchange_with_explicit_euler_reproduces_the_reference() {
    let r = reference();
    let e = BouncingBall::default_experiment();
    let result = model_exchange(
        &api!(bouncing_ball::__fmi2_exports),
        &BouncingBall::info().guid,
        &columns::<BouncingBall>(&r.names),
        (BouncingBall::info().n_states(), BouncingBall::EVENT_INDICATORS),
        e.stop_time,
        FIXED_SOLVER_STEP,
        e.step_size,
    );
    assert_matches("BouncingBall ME", &result, &r, 1e-9);
}

/// The bounces of the C Reference FMU (solver time and v just after).
const BOUNCES: &str = include_str!("data/BouncingBall_bounces.csv");

#[test]
fn bounces_happen_when_the_reference_fmus_do() {
    let reference = Reference::parse(BOUNCES);
    assert_eq!(reference.names, ["v"]);
    let api = api!(bouncing_ball::__fmi2_exports);
    let guid = &BouncingBall::info().guid;
    let cols = columns::<BouncingBall>(&["v".to_string()]);
    let stop = BouncingBall::default_experiment().stop_time;
    // Co-simulation sampled at every solver step: a bounce is where v rises.
    let cs = co_simulation(&api, guid, &cols, stop, FIXED_SOLVER_STEP);
    let cs_bounces: Vec<(f64, f64)> = (1..cs.time.len())
        .filter(|&i| cs.rows[i][0] > cs.rows[i - 1][0])
        .map(|i| (cs.time[i], cs.rows[i][0]))
        .collect();
    // Model Exchange: the events at which the states were reinitialised.
    let me = model_exchange(&api, guid, &cols, (2, 1), stop, FIXED_SOLVER_STEP, FIXED_SOLVER_STEP);
    let me_bounces: Vec<(f64, f64)> = me
        .state_resets
        .iter()
        .map(|&t| {
            let i = me.time.iter().position(|&s| (s - t).abs() < 1e-12).expect("a sample at the event");
            (t, me.rows[i][0])
        })
        .collect();
    for (what, bounces) in [("CS", &cs_bounces), ("ME", &me_bounces)] {
        assert_eq!(bounces.len(), reference.time.len(), "{what}: bounces at {bounces:?}");
        let mut worst = (0.0f64, 0.0f64);
        for ((t, v), (t_ref, v_ref)) in bounces.iter().zip(reference.time.iter().zip(&reference.rows)) {
            worst = (worst.0.max((t - t_ref).abs()), worst.1.max((v - v_ref[0]).abs()));
        }
        println!(
            "BouncingBall {what}: {} bounces, max |t - t_ref| = {:e} s, max |v - v_ref| = {:e}",
            bounces.len(),
            worst.0,
            worst.1
        );
        assert!(worst.0 <= 1e-9 && worst.1 <= 1e-9, "{what}: bounces {bounces:?}");
    }
}
