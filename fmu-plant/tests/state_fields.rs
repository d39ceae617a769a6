//! Restored FMU states, edited in a real serialized state with the checksum
//! recomputed: each internal field that save_state writes set to a value the
//! plant could never reach, and each kind of bad settable value the export
//! layer writes from the table (NaN, out of range, a changed value
//! reference), must be rejected by fmi2DeSerializeFMUstate with fmi2Error
//! and a message, the instance unchanged.

use fmi_export::StateReader;
use fmi_testing::harness::{self as ts, Fmu, Profile, SerialLayout, Sim};
use fmu_plant::AuvDepthPlant;

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)
}

const DELTA_E: u32 = 1;
const K11: u32 = 10;
const K14: u32 = 11;
const K29: u32 = 22;
const DELTA_MAX: u32 = 33;
const V_0: u32 = 34;
const TAU_DELTA: u32 = 40;
const DELTA_RATE_MAX: u32 = 41;

/// Byte offsets, within the model part, of the internal f64 fields, found
/// by walking save_state's write order: the state of eq. (1) (6, with its
/// length), then the servo position.
fn internal_fields(model: &[u8]) -> Vec<(String, usize)> {
    let mut r = StateReader::new(model);
    let at = |r: &StateReader| model.len() - r.remaining();
    r.u64().unwrap();
    let mut fields = Vec::new();
    for name in ["v", "alpha", "omega_z1", "theta", "y_e", "x_e"] {
        fields.push((format!("state {name}"), at(&r)));
        r.f64().unwrap();
    }
    fields.push(("servo position".into(), at(&r)));
    r.f64().unwrap();
    r.finish().unwrap();
    fields
}

/// A plant with the fin servo after 30 steps of a moving command, and its state.
fn stepped_plant() -> (Sim, Vec<u8>) {
    let p = Profile::of::<AuvDepthPlant>();
    let mut sim = Sim::start(&api(), &p, &[(TAU_DELTA, 0.1), (DELTA_RATE_MAX, 0.5)], 0.01).unwrap();
    for k in 0..30 {
        sim.step(&[(DELTA_E, 0.2 * (k as f64 * 0.3).sin())]).unwrap();
    }
    let bytes = sim.fmu.current_state_bytes().unwrap();
    (sim, bytes)
}

fn f64_at(b: &[u8], i: usize) -> f64 {
    f64::from_bits(u64::from_le_bytes(b[i..i + 8].try_into().unwrap()))
}

/// The servo position saved in `bytes`.
fn saved_servo(bytes: &[u8], layout: &SerialLayout) -> f64 {
    let fields = internal_fields(&bytes[layout.model.clone()]);
    f64_at(bytes, layout.model.start + fields[6].1)
}

/// `bytes` with the saved value of the Real `vr` replaced by `x`.
fn with_real(bytes: &[u8], layout: &SerialLayout, vr: u32, x: f64) -> Vec<u8> {
    let v = layout.saved_variable(bytes, vr).unwrap_or_else(|| panic!("value reference {vr} not saved"));
    assert_eq!(v.tag, fmi_export::core::snapshot::TAG_REAL, "value reference {vr}");
    layout.patched(bytes, v.value_at(), &x.to_bits().to_le_bytes())
}

/// Restore `bytes` into `fmu` and read the Real `vr`.
fn restored_real(fmu: &Fmu, bytes: &[u8], vr: u32) -> Result<f64, String> {
    let mut d = std::ptr::null_mut();
    let st = fmu.deserialize(bytes, &mut d);
    if st != ts::OK {
        return Err(format!("fmi2DeSerializeFMUstate returned {st}: {}", fmu.log.last()));
    }
    let set = fmu.set_state(d);
    fmu.free_state(&mut d);
    fmu.ok(set, "fmi2SetFMUstate")?;
    let mut x = [0.0];
    fmu.ok(fmu.get_reals(&[vr], &mut x), "fmi2GetReal")?;
    Ok(x[0])
}

#[test]
fn non_finite_or_unreachable_internal_fields_are_rejected_on_restore() {
    let (sim, bytes) = stepped_plant();
    let layout = SerialLayout::parse(&bytes).unwrap();
    let fields = internal_fields(&bytes[layout.model.clone()]);
    assert_eq!(fields.len(), 7);
    // The state itself restores (so a rejection below is the edit's doing),
    // and the servo moved off 0 (so an edit there is an edit of a real value).
    let mut d = std::ptr::null_mut();
    assert_eq!(sim.fmu.deserialize(&bytes, &mut d), ts::OK);
    sim.fmu.free_state(&mut d);
    let servo = saved_servo(&bytes, &layout);
    assert!(servo.abs() > 0.01, "servo position {servo}");

    let delta_max = 30f64.to_radians();
    let mut failures = Vec::new();
    for (name, offset) in &fields {
        let mut bad = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        if name == "servo position" {
            // It moves towards a command clamped to +-delta_max, from 0.
            bad.extend([delta_max * 1.001, -delta_max * 1.001]);
        }
        for value in bad {
            let edited = layout.with_model_f64(&bytes, *offset, value);
            if let Err(e) = sim.fmu.expect_state_rejected(&edited, "rejected") {
                failures.push(format!("{name} = {value}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}

#[test]
fn settable_values_that_fmi2_set_real_would_reject_are_rejected_on_restore() {
    let (sim, bytes) = stepped_plant();
    let layout = SerialLayout::parse(&bytes).unwrap();
    // Every settable variable of the table is saved, in its order, by value reference.
    let saved: Vec<u32> = layout.saved_variables(&bytes).unwrap().iter().map(|v| v.value_reference).collect();
    let expected: Vec<u32> = std::iter::once(DELTA_E).chain(10..=41).collect();
    assert_eq!(saved, expected);

    let cases: [(&str, u32, f64, &str); 9] = [
        ("delta_e", DELTA_E, f64::NAN, "'delta_e' (value reference 1) = NaN is not finite"),
        ("k29", K29, f64::NEG_INFINITY, "'k29' (value reference 22) = -inf is not finite"),
        ("v_0", V_0, f64::INFINITY, "'v_0' (value reference 34) = inf is not finite"),
        ("delta_max", DELTA_MAX, f64::NAN, "'delta_max' (value reference 33) = NaN is not finite"),
        ("delta_max", DELTA_MAX, -0.1, "'delta_max' (value reference 33) = -0.1 is outside its range"),
        ("delta_max", DELTA_MAX, 2.0, "'delta_max' (value reference 33) = 2 is outside its range"),
        ("tau_delta", TAU_DELTA, -1e-9, "'tau_delta' (value reference 40) = -0.000000001 is outside its range"),
        ("delta_rate_max", DELTA_RATE_MAX, -0.5, "'delta_rate_max' (value reference 41) = -0.5 is outside"),
        // Admissible for delta_max alone, but the saved servo position lies beyond it:
        // the model checks its internal state against the restored value.
        ("delta_max", DELTA_MAX, saved_servo(&bytes, &layout).abs() / 2.0, "servo position"),
    ];
    let mut failures = Vec::new();
    for (name, vr, x, fragment) in cases {
        if let Err(e) = sim.fmu.expect_state_rejected(&with_real(&bytes, &layout, vr, x), fragment) {
            failures.push(format!("{name} = {x}: {e}"));
        }
    }

    // A value reference changed (k29 saved under 99) and two swapped (k11, k14).
    let k29 = layout.saved_variable(&bytes, K29).unwrap();
    let renamed = layout.patched(&bytes, k29.at, &99u32.to_le_bytes());
    if let Err(e) = sim.fmu.expect_state_rejected(&renamed, "missing: 'k29' (22); unknown value references: 99") {
        failures.push(format!("value reference 22 -> 99: {e}"));
    }
    let (k11, k14) = (layout.saved_variable(&bytes, K11).unwrap(), layout.saved_variable(&bytes, K14).unwrap());
    let swapped = layout.patched(&layout.patched(&bytes, k11.at, &K14.to_le_bytes()), k14.at, &K11.to_le_bytes());
    if let Err(e) =
        sim.fmu.expect_state_rejected(&swapped, "position 1 the state has value reference 11, the table 'k11'")
    {
        failures.push(format!("k11 and k14 swapped: {e}"));
    }
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}

#[test]
fn the_edit_helpers_change_only_the_field() {
    // With the field's own value written back, the rebuilt state is the same
    // bytes and restores: the helpers' envelope (lengths, checksum) is right.
    let (sim, bytes) = stepped_plant();
    let layout = SerialLayout::parse(&bytes).unwrap();
    for (name, offset) in internal_fields(&bytes[layout.model.clone()]) {
        let at = layout.model.start + offset;
        let own = f64_at(&bytes, at);
        assert_eq!(layout.with_model_f64(&bytes, offset, own), bytes, "{name}");
        let moved = layout.with_model_f64(&bytes, offset, own * (1.0 + 1e-9));
        let mut d = std::ptr::null_mut();
        assert_eq!(sim.fmu.deserialize(&moved, &mut d), ts::OK, "{name}: {}", sim.fmu.log.last());
        sim.fmu.free_state(&mut d);
    }
    // A settable value edited to an admissible one restores as that value.
    let own = f64_at(&bytes, layout.saved_variable(&bytes, DELTA_MAX).unwrap().value_at());
    assert_eq!(own, 30f64.to_radians());
    assert_eq!(with_real(&bytes, &layout, DELTA_MAX, own), bytes);
    let fresh = Fmu::new(&api(), &Profile::of::<AuvDepthPlant>().guid, false).unwrap();
    assert_eq!(restored_real(&fresh, &with_real(&bytes, &layout, DELTA_MAX, 0.45), DELTA_MAX), Ok(0.45));
    assert_eq!(restored_real(&fresh, &with_real(&bytes, &layout, K29, -0.02), K29), Ok(-0.02));
}
