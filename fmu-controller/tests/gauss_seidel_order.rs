//! A Gauss-Seidel master's order through the C API: set the six inputs, get
//! delta_e (for the plant), fmi2DoStep. The step leaves the outputs to the
//! export layer, which evaluates the law when delta_e is read, and the next
//! step starts from that evaluation instead of making its own. Bit for bit
//! as without any reuse, in both structures:
//! - `gauss_seidel`: that order;
//! - `set_twice`: after the get, other inputs set and delta_e read, then
//!   the step's inputs set again: the evaluation the last get made is stale,
//!   the step must not reuse it;
//! - `jacobi`: set, fmi2DoStep, get (nothing read between set and step);
//! - the model driven in Rust through its variable table as the layer drove
//!   it before outputs were deferred: the outputs recomputed after the sets
//!   (`update_outputs_after_set`) and at the end of every step (`do_step`).

use fmi_export::{Access, FmuModel};
use fmi_testing::harness::{self as ts, Fmu, Profile};
use fmu_controller::{NnDepthController, DEPTH, PITCH_CASCADE};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports)
}

const INPUTS: [u32; 6] = [1, 2, 3, 4, 5, 6];
const STRUCTURE: u32 = 52;
const H: f64 = 0.01;
const STEPS: usize = 300;

fn vr_of(name: &str) -> u32 {
    NnDepthController::info().by_name(name).unwrap_or_else(|| panic!("no variable {name}")).value_reference
}

/// The inputs at step k: a vehicle near a depth command of 5 cm, with some
/// pitch motion (the law stays off its deflection limit a good part of the time).
fn inputs(k: usize) -> [f64; 6] {
    let t = k as f64 * H;
    let (y, dy) = (0.05 * (1.0 - (2.0 * t).cos()), 0.1 * (2.0 * t).sin());
    [y, dy, 0.002 * (3.0 * t).sin(), 0.006 * (3.0 * t).cos(), 30.0 - 0.1 * t, 0.05]
}

/// Equal bits, or where they first differ.
fn same(a: &[u64], b: &[u64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
        panic!("{what}: differ first at {i}: {} against {}", f64::from_bits(a[i]), f64::from_bits(b[i]));
    }
}

/// Every Real variable's value reference (outputs, locals and parameters).
fn real_vrs() -> Vec<u32> {
    let info = NnDepthController::info();
    info.variables().iter().filter(|v| matches!(v.access, Access::Real { .. })).map(|v| v.value_reference).collect()
}

fn running(structure: i32) -> Fmu {
    let p = Profile::of::<NnDepthController>();
    let fmu = Fmu::new(&api(), &p.guid, false).unwrap();
    fmu.ok(fmu.setup(0.0, None), "setup").unwrap();
    fmu.ok(fmu.set_integers(&[STRUCTURE], &[structure]), "structure").unwrap();
    fmu.ok(fmu.enter(), "enter").unwrap();
    fmu.ok(fmu.exit(), "exit").unwrap();
    fmu
}

fn get(fmu: &Fmu, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    fmu.ok(fmu.get_reals(vrs, &mut out), "fmi2GetReal").unwrap();
    out
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// How a master drives an instance through one step.
#[derive(Clone, Copy, Debug)]
enum Order {
    GaussSeidel,
    SetTwice,
    Jacobi,
}

/// delta_e as the plant would see it at each step (read after the step's
/// sets; for Jacobi, the read after the step before), then every Real and
/// the serialized state at the end.
fn run(order: Order, structure: i32) -> (Vec<u64>, Vec<u64>, Vec<u8>) {
    let fmu = running(structure);
    let delta_e = [vr_of("delta_e")];
    let mut seen = Vec::new();
    for k in 0..STEPS {
        let u = inputs(k);
        match order {
            Order::GaussSeidel => {
                fmu.ok(fmu.set_reals(&INPUTS, &u), "set").unwrap();
                seen.push(get(&fmu, &delta_e)[0].to_bits());
            }
            Order::SetTwice => {
                fmu.ok(fmu.set_reals(&INPUTS, &u), "set").unwrap();
                seen.push(get(&fmu, &delta_e)[0].to_bits());
                // Other inputs evaluated, then the step's set again (three
                // in one call, three one by one): the step follows a set.
                let other: Vec<f64> = u.iter().map(|x| x + 0.5).collect();
                fmu.ok(fmu.set_reals(&INPUTS, &other), "set").unwrap();
                get(&fmu, &delta_e);
                fmu.ok(fmu.set_reals(&INPUTS[..3], &u[..3]), "set").unwrap();
                for i in 3..6 {
                    fmu.ok(fmu.set_reals(&INPUTS[i..=i], &u[i..=i]), "set").unwrap();
                }
            }
            Order::Jacobi => fmu.ok(fmu.set_reals(&INPUTS, &u), "set").unwrap(),
        }
        fmu.ok(fmu.step(k as f64 * H, H), "fmi2DoStep").unwrap();
        if let Order::Jacobi = order {
            seen.push(get(&fmu, &delta_e)[0].to_bits());
        }
    }
    let all = bits(&get(&fmu, &real_vrs()));
    (seen, all, fmu.current_state_bytes().unwrap())
}

/// The model in Rust, outputs recomputed after every set and step.
fn reference(structure: i32) -> (Vec<u64>, Vec<u64>) {
    let info = NnDepthController::info();
    let mut m = NnDepthController::default();
    m.structure = structure;
    m.update_initial_unknowns();
    m.update_outputs();
    m.exit_initialization(0.0).unwrap();
    m.update_outputs();
    let set = |m: &mut NnDepthController, vr: u32, x: f64| match info.variable(vr).map(|v| &v.access) {
        Some(Access::Real { set: Some(set), .. }) => set(m, x),
        _ => panic!("{vr} is no settable Real"),
    };
    let get = |m: &NnDepthController, vr: u32| match info.variable(vr).map(|v| &v.access) {
        Some(Access::Real { get, .. }) => get(m),
        _ => panic!("{vr} is no Real"),
    };
    let mut seen = Vec::new();
    for k in 0..STEPS {
        for (&vr, x) in INPUTS.iter().zip(inputs(k)) {
            set(&mut m, vr, x);
        }
        m.update_outputs_after_set();
        seen.push(get(&m, vr_of("delta_e")).to_bits());
        m.do_step(k as f64 * H, H).unwrap();
    }
    let all = real_vrs().iter().map(|&vr| get(&m, vr).to_bits()).collect();
    (seen, all)
}

fn check(structure: i32) {
    let (expected, expected_all) = reference(structure);
    let (gs, gs_all, gs_state) = run(Order::GaussSeidel, structure);
    same(&gs, &expected, &format!("structure {structure}: delta_e in the Gauss-Seidel order"));
    same(&gs_all, &expected_all, &format!("structure {structure}: every Real after the Gauss-Seidel run"));
    let (twice, twice_all, twice_state) = run(Order::SetTwice, structure);
    same(&twice, &expected, &format!("structure {structure}: delta_e, the inputs set again before each step"));
    same(&twice_all, &expected_all, &format!("structure {structure}: every Real, the inputs set again"));
    assert!(twice_state == gs_state, "structure {structure}: serialized states (inputs set again)");
    let (jacobi, jacobi_all, jacobi_state) = run(Order::Jacobi, structure);
    same(&jacobi_all, &expected_all, &format!("structure {structure}: every Real after the Jacobi run"));
    assert!(jacobi_state == gs_state, "structure {structure}: serialized states (Jacobi)");
    // The read after step k is not the Gauss-Seidel read of step k + 1: the inputs changed between.
    assert!(jacobi[..STEPS - 1] != gs[1..], "structure {structure}: the two orders read different values");
    // The law works off its deflection limit a good part of the time, so its evaluations show in delta_e.
    let mut distinct = expected.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(distinct.len() > STEPS / 3, "structure {structure}: {} distinct delta_e", distinct.len());
}

#[test]
fn gauss_seidel_order_is_bit_identical_to_recomputing_everything_pitch_cascade() {
    check(PITCH_CASCADE);
}

#[test]
fn gauss_seidel_order_is_bit_identical_to_recomputing_everything_depth_law() {
    check(DEPTH);
}
