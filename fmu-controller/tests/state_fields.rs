//! Restored FMU states: each internal (non-settable) field that save_state
//! writes, edited in a real serialized state (after adaptation) to a value
//! the controller could never reach, the checksum recomputed, must be
//! rejected by fmi2DeSerializeFMUstate with fmi2Error and a message, the
//! instance unchanged. Both structures (the depth law and the pitch cascade).

use fmi_export::StateReader;
use fmi_testing::harness::{self as ts, Fmu, Profile, SerialLayout, Sim};
use fmu_controller::{NnDepthController, DEPTH, PITCH_CASCADE};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports)
}

const STRUCTURE: u32 = 52;
const K_MIN: u32 = 41;
const K_MAX: u32 = 42;
const K39_PRIOR: u32 = 63;
const N_INPUTS: usize = 8;

/// Where save_state put each internal field (byte offsets in the model part).
struct Fields {
    /// Offset of the hidden-layer size (u32) and the size itself.
    p_at: usize,
    p: usize,
    /// (name, offset) of every internal f64.
    f64s: Vec<(String, usize)>,
}

/// Walk save_state's write order: 11 gains, known_terms, hidden, tau_ref,
/// k_hat_start, 7 scales, [5 sensors, y_cmd, reference y, dy], p, W_ih
/// (8 p), W_ho (p), k_hat, b_hat (4), structure, the cascade's gains,
/// [z, filter y, dy].
fn fields(model: &[u8]) -> Fields {
    let mut r = StateReader::new(model);
    let at = |r: &StateReader| model.len() - r.remaining();
    let mut f64s = Vec::new();
    let mut named = |r: &mut StateReader, name: String| {
        f64s.push((name, at(r)));
        r.f64().unwrap();
    };
    r.f64s_exact(11).unwrap();
    r.bool().unwrap();
    r.i32().unwrap();
    r.f64().unwrap();
    r.f64().unwrap();
    r.f64s_exact(7).unwrap();
    r.u64().unwrap();
    for _ in 0..6 {
        r.f64().unwrap();
    }
    named(&mut r, "reference y".into());
    named(&mut r, "reference dy".into());
    let p_at = at(&r);
    let p = r.u32().unwrap() as usize;
    r.u64().unwrap();
    for j in 0..p {
        for i in 0..N_INPUTS {
            named(&mut r, format!("W_ih[{j}][{i}]"));
        }
    }
    r.u64().unwrap();
    for j in 0..p {
        named(&mut r, format!("W_ho[{j}]"));
    }
    named(&mut r, "k_hat".into());
    r.u64().unwrap();
    for i in 1..=4 {
        named(&mut r, format!("b_hat_{i}"));
    }
    r.i32().unwrap();
    let n = r.u64().unwrap() as usize;
    for _ in 0..n {
        r.f64().unwrap();
    }
    r.u64().unwrap();
    named(&mut r, "z".into());
    named(&mut r, "filter y".into());
    named(&mut r, "filter dy".into());
    r.finish().unwrap();
    Fields { p_at, p, f64s }
}

/// A controller of `structure` after 200 steps of 10 ms towards y_cmd = 50 m
/// from a moving depth, and its serialized state.
fn adapted(structure: i32) -> (Sim, Vec<u8>) {
    let p = Profile::of::<NnDepthController>();
    let fmu = Fmu::new(&api(), &p.guid, false).unwrap();
    fmu.ok(fmu.setup(0.0, None), "setup").unwrap();
    fmu.ok(fmu.set_integers(&[STRUCTURE], &[structure]), "structure").unwrap();
    fmu.ok(fmu.enter(), "enter").unwrap();
    fmu.ok(fmu.exit(), "exit").unwrap();
    let mut sim = Sim::resume(fmu, &p, 0.0, 0.01);
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let (y, dy) = (2.0 * t, 2.0 + 0.3 * (3.0 * t).sin());
        sim.step(&[(1, y), (2, dy), (3, 0.05 * (2.0 * t).sin()), (4, 0.1 * (2.0 * t).cos()), (5, 30.0)]).unwrap();
    }
    let bytes = sim.fmu.current_state_bytes().unwrap();
    (sim, bytes)
}

fn real(fmu: &Fmu, vr: u32) -> f64 {
    let mut x = [0.0];
    fmu.ok(fmu.get_reals(&[vr], &mut x), "fmi2GetReal").unwrap();
    x[0]
}

fn f64_at(b: &[u8], i: usize) -> f64 {
    f64::from_bits(u64::from_le_bytes(b[i..i + 8].try_into().unwrap()))
}

/// Edit every internal f64 to NaN and +-inf, and the fields with a known
/// range (b_hat) out of it; every edit must be rejected.
fn check_structure(structure: i32) -> Vec<String> {
    let (sim, bytes) = adapted(structure);
    let layout = SerialLayout::parse(&bytes).unwrap();
    let model = &bytes[layout.model.clone()];
    let f = fields(model);
    assert_eq!(f.p, 10);
    assert_eq!(f.f64s.len(), 2 + 9 * f.p + 1 + 4 + 3);
    let value = |name: &str| f64_at(model, f.f64s.iter().find(|(n, _)| n == name).unwrap().1);
    // A real adapted state: it restores, and the weights and b_hat moved.
    let mut d = std::ptr::null_mut();
    assert_eq!(sim.fmu.deserialize(&bytes, &mut d), ts::OK, "{}", sim.fmu.log.last());
    sim.fmu.free_state(&mut d);
    assert!(value("W_ho[0]") != 0.0 && value("b_hat_1") > 0.0, "no adaptation");

    // The projection range of k_hat (depth) or k_hat_t (cascade).
    let (lo, hi) = if structure == DEPTH {
        (real(&sim.fmu, K_MIN), real(&sim.fmu, K_MAX))
    } else {
        let k39 = real(&sim.fmu, K39_PRIOR);
        (f64::min(0.5 * k39, 2.0 * k39), f64::max(0.5 * k39, 2.0 * k39))
    };
    let k = value("k_hat");
    assert!((lo..=hi).contains(&k), "k_hat {k} outside [{lo}, {hi}]");

    let mut failures = Vec::new();
    for (name, offset) in &f.f64s {
        let mut bad = vec![(f64::NAN, "non-finite"), (f64::INFINITY, "non-finite"), (f64::NEG_INFINITY, "non-finite")];
        if name.starts_with("b_hat") {
            // db_hat/dt = Gamma_w (|S_Delta| w - sigma b_hat) from 0, w >= 0:
            // never negative (sigma = 0 here).
            bad.push((-1e-6, "b_hat"));
        }
        for (x, fragment) in bad {
            let edited = layout.with_model_f64(&bytes, *offset, x);
            if let Err(e) = sim.fmu.expect_state_rejected(&edited, fragment) {
                failures.push(format!("structure {structure}: {name} = {x}: {e}"));
            }
        }
    }

    // The network size: none, or more than MAX_HIDDEN neurons.
    for p in [0, 1001] {
        let rest = f.p_at + 4 + 8 + 8 * N_INPUTS * f.p + 8 + 8 * f.p;
        let mut m = model[..f.p_at].to_vec();
        m.extend_from_slice(&(p as u32).to_le_bytes());
        m.extend_from_slice(&((p * N_INPUTS) as u64).to_le_bytes());
        m.extend(std::iter::repeat_n(0u8, 8 * N_INPUTS * p));
        m.extend_from_slice(&(p as u64).to_le_bytes());
        m.extend(std::iter::repeat_n(0u8, 8 * p));
        m.extend_from_slice(&model[rest..]);
        let edited = layout.with_model(&bytes, &m);
        if let Err(e) = sim.fmu.expect_state_rejected(&edited, "hidden layer") {
            failures.push(format!("structure {structure}: network of {p} neurons: {e}"));
        }
    }
    failures
}

#[test]
fn depth_law_internal_fields_out_of_reach_are_rejected_on_restore() {
    let failures = check_structure(DEPTH);
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}

#[test]
fn cascade_internal_fields_out_of_reach_are_rejected_on_restore() {
    let failures = check_structure(PITCH_CASCADE);
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}

#[test]
fn a_state_saved_before_initialization_still_restores() {
    // Before fmi2ExitInitializationMode the network has its default size and
    // k_hat its default start, whatever `hidden`, `structure` or the bounds
    // say: such states are reachable and must restore.
    let p = Profile::of::<NnDepthController>();
    let fmu = Fmu::new(&api(), &p.guid, false).unwrap();
    fmu.ok(fmu.setup(0.0, None), "setup").unwrap();
    fmu.ok(fmu.set_integers(&[STRUCTURE, 37], &[DEPTH, 20]), "structure, hidden").unwrap();
    fmu.ok(fmu.set_reals(&[K_MIN, K_MAX], &[0.1, 0.2]), "k_min, k_max").unwrap();
    for phase in ["instantiated", "initialization mode"] {
        if phase == "initialization mode" {
            fmu.ok(fmu.enter(), "enter").unwrap();
        }
        let bytes = fmu.current_state_bytes().unwrap();
        let mut d = std::ptr::null_mut();
        assert_eq!(fmu.deserialize(&bytes, &mut d), ts::OK, "{phase}: {}", fmu.log.last());
        fmu.ok(fmu.set_state(d), "fmi2SetFMUstate").unwrap();
        fmu.free_state(&mut d);
    }
}
