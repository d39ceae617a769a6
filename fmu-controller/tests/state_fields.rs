//! Restored FMU states, edited in a real serialized state (after adaptation)
//! with the checksum recomputed: each internal field that save_state writes
//! set to a value the controller could never reach, and each kind of bad
//! settable value the export layer writes from the table (NaN, out of range,
//! no item of its enumeration, a changed value reference), must be rejected
//! by fmi2DeSerializeFMUstate with fmi2Error and a message, the instance
//! unchanged. Both structures (the depth law and the pitch cascade).

use fmi_export::core::snapshot::{TAG_BOOLEAN, TAG_INTEGER, TAG_REAL};
use fmi_export::StateReader;
use fmi_testing::harness::{self as ts, Fmu, Profile, SerialLayout, Sim};
use fmu_controller::{NnDepthController, DEPTH, PITCH_CASCADE};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_controller::__fmi2_exports)
}

const Y_E: u32 = 1;
const GAMMA_HO: u32 = 30;
const TAU_REF: u32 = 38;
const K_MIN: u32 = 41;
const K_MAX: u32 = 42;
const KNOWN_TERMS: u32 = 50;
const SIGMA: u32 = 51;
const STRUCTURE: u32 = 52;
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

/// Walk save_state's write order: [reference y, dy], p, W_ih (8 p), W_ho
/// (p), k_hat, b_hat (4), [z, filter y, dy], the estimator's [y_e, theta,
/// omega_z1, d, v, alpha, delta_lag] (arrays with their lengths).
fn fields(model: &[u8]) -> Fields {
    let mut r = StateReader::new(model);
    let at = |r: &StateReader| model.len() - r.remaining();
    let mut f64s = Vec::new();
    let mut named = |r: &mut StateReader, name: String| {
        f64s.push((name, at(r)));
        r.f64().unwrap();
    };
    r.u64().unwrap();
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
    r.u64().unwrap();
    named(&mut r, "z".into());
    named(&mut r, "filter y".into());
    named(&mut r, "filter dy".into());
    r.u64().unwrap();
    for name in ["y_e_hat", "theta_hat", "omega_z1_hat", "d_hat", "v_hat", "alpha_hat", "delta_lag"] {
        named(&mut r, name.into());
    }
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

fn real_of(fmu: &Fmu, vr: u32) -> f64 {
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
    assert_eq!(f.f64s.len(), 2 + 9 * f.p + 1 + 4 + 3 + 7);
    let value = |name: &str| f64_at(model, f.f64s.iter().find(|(n, _)| n == name).unwrap().1);
    // A real adapted state: it restores, and the weights and b_hat moved.
    let mut d = std::ptr::null_mut();
    assert_eq!(sim.fmu.deserialize(&bytes, &mut d), ts::OK, "{}", sim.fmu.log.last());
    sim.fmu.free_state(&mut d);
    assert!(value("W_ho[0]") != 0.0 && value("b_hat_1") > 0.0, "no adaptation");

    // The projection range of k_hat (depth) or k_hat_t (cascade).
    let (lo, hi) = if structure == DEPTH {
        (real_of(&sim.fmu, K_MIN), real_of(&sim.fmu, K_MAX))
    } else {
        let k39 = real_of(&sim.fmu, K39_PRIOR);
        (f64::min(0.5 * k39, 2.0 * k39), f64::max(0.5 * k39, 2.0 * k39))
    };
    let k = value("k_hat");
    assert!((lo..=hi).contains(&k), "k_hat {k} outside [{lo}, {hi}]");

    let mut failures = Vec::new();
    // Saved while stepping: the projection (18) holds, so k_hat just outside its range is refused.
    let k_at = f.f64s.iter().find(|(n, _)| n == "k_hat").unwrap().1;
    for x in [hi + (hi - lo) * 0.01, lo - (hi - lo) * 0.01] {
        let edited = layout.with_model_f64(&bytes, k_at, x);
        if let Err(e) = sim.fmu.expect_state_rejected(&edited, "projection range") {
            failures.push(format!("structure {structure}: k_hat = {x}: {e}"));
        }
    }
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

/// `bytes` with the saved value of `vr` (of type `tag`) replaced by `value`
/// (its little-endian bytes).
fn with_saved(bytes: &[u8], layout: &SerialLayout, vr: u32, tag: u8, value: &[u8]) -> Vec<u8> {
    let v = layout.saved_variable(bytes, vr).unwrap_or_else(|| panic!("value reference {vr} not saved"));
    assert_eq!(v.tag, tag, "value reference {vr}");
    layout.patched(bytes, v.value_at(), value)
}

#[test]
fn settable_values_that_fmi2_set_would_reject_are_rejected_on_restore() {
    let mut failures = Vec::new();
    for structure in [DEPTH, PITCH_CASCADE] {
        let (sim, bytes) = adapted(structure);
        let layout = SerialLayout::parse(&bytes).unwrap();
        // Every settable variable of the table is saved, in its order: the
        // inputs, the depth law's parameters, the cascade's.
        let saved: Vec<u32> = layout.saved_variables(&bytes).unwrap().iter().map(|v| v.value_reference).collect();
        let expected: Vec<u32> = (1..=6).chain(30..=49).chain([51, 50, 52]).chain(53..=67).chain(80..=88).collect();
        assert_eq!(saved, expected);
        let real = |vr, x: f64| with_saved(&bytes, &layout, vr, TAG_REAL, &x.to_bits().to_le_bytes());
        let integer = |vr, k: i32| with_saved(&bytes, &layout, vr, TAG_INTEGER, &k.to_le_bytes());
        let cases = [
            ("y_e = NaN", real(Y_E, f64::NAN), "'y_e' (value reference 1) = NaN is not finite"),
            ("tau_ref = inf", real(TAU_REF, f64::INFINITY), "'tau_ref' (value reference 38) = inf is not finite"),
            ("k39_prior = NaN", real(K39_PRIOR, f64::NAN), "'k39_prior' (value reference 63) = NaN is not finite"),
            (
                "Gamma_ho = -1",
                real(GAMMA_HO, -1.0),
                "'Gamma_ho' (value reference 30) = -1 is outside its range [0, inf]",
            ),
            ("sigma = -0.1", real(SIGMA, -0.1), "'sigma' (value reference 51) = -0.1 is outside its range"),
            ("structure = 0", integer(STRUCTURE, 0), "'structure' (value reference 52) = 0 is not one of the items"),
            ("structure = 3", integer(STRUCTURE, 3), "'structure' (value reference 52) = 3 is not one of the items"),
            ("known_terms = 2", with_saved(&bytes, &layout, KNOWN_TERMS, TAG_BOOLEAN, &[2]), "invalid boolean byte 2"),
            (
                "Gamma_ho saved under 29",
                layout.patched(&bytes, layout.saved_variable(&bytes, GAMMA_HO).unwrap().at, &29u32.to_le_bytes()),
                "missing: 'Gamma_ho' (30); unknown value references: 29",
            ),
        ];
        for (what, edited, fragment) in cases {
            if let Err(e) = sim.fmu.expect_state_rejected(&edited, fragment) {
                failures.push(format!("structure {structure}: {what}: {e}"));
            }
        }
        // The other structure in a state saved while stepping: its k range has the other sign, so the
        // adapted k_hat is outside it (no state the FMU could reach: structure is fixed after
        // initialization).
        let other = if structure == DEPTH { PITCH_CASCADE } else { DEPTH };
        let switched = with_saved(&bytes, &layout, STRUCTURE, TAG_INTEGER, &other.to_le_bytes());
        if let Err(e) = sim.fmu.expect_state_rejected(&switched, "projection range") {
            failures.push(format!("structure {structure}: switched to {other} while stepping: {e}"));
        }
        // Admissible edits restore as the values written.
        let fresh = Fmu::new(&api(), &Profile::of::<NnDepthController>().guid, false).unwrap();
        let mut d = std::ptr::null_mut();
        let edited = real(GAMMA_HO, 7.5);
        assert_eq!(fresh.deserialize(&edited, &mut d), ts::OK, "{}", fresh.log.last());
        fresh.ok(fresh.set_state(d), "fmi2SetFMUstate").unwrap();
        fresh.free_state(&mut d);
        assert_eq!(real_of(&fresh, GAMMA_HO), 7.5);
        let mut k = [0];
        fresh.ok(fresh.get_integers(&[STRUCTURE], &mut k), "fmi2GetInteger").unwrap();
        assert_eq!(k[0], structure);
    }
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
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
