//! Restored FMU states: each internal (non-settable) field that save_state
//! writes, edited in a real serialized state to a value the plant could
//! never reach (the checksum recomputed), must be rejected by
//! fmi2DeSerializeFMUstate with fmi2Error and a message, the instance
//! unchanged. (The settable values are checked like fmi2SetReal by the
//! export layer; see fmi-export's tests.)

use fmi_export::StateReader;
use fmi_testing::harness::{self as ts, Profile, SerialLayout, Sim};
use fmu_plant::AuvDepthPlant;

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_plant::__fmi2_exports)
}

const DELTA_E: u32 = 1;
const TAU_DELTA: u32 = 40;
const DELTA_RATE_MAX: u32 = 41;

/// Byte offsets, within the model part, of the internal f64 fields, found
/// by walking save_state's write order: 23 coefficients, delta_max, the
/// initial conditions (6), the state of eq. (1) (6), delta_e, then tau_delta,
/// delta_rate_max and the servo position.
fn internal_fields(model: &[u8]) -> Vec<(String, usize)> {
    let mut r = StateReader::new(model);
    let at = |r: &StateReader| model.len() - r.remaining();
    r.f64s_exact(23).unwrap();
    r.f64().unwrap();
    r.f64s_exact(6).unwrap();
    r.u64().unwrap();
    let mut fields = Vec::new();
    for name in ["v", "alpha", "omega_z1", "theta", "y_e", "x_e"] {
        fields.push((format!("state {name}"), at(&r)));
        r.f64().unwrap();
    }
    r.f64().unwrap();
    r.u64().unwrap();
    r.f64().unwrap();
    r.f64().unwrap();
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
    let servo_at = fields[6].1 + layout.model.start;
    let servo = f64::from_bits(u64::from_le_bytes(bytes[servo_at..servo_at + 8].try_into().unwrap()));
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
fn the_edit_helper_changes_only_the_field() {
    // With the field's own value written back, the rebuilt state is the same
    // bytes and restores: the helper's envelope (lengths, checksum) is right.
    let (sim, bytes) = stepped_plant();
    let layout = SerialLayout::parse(&bytes).unwrap();
    for (name, offset) in internal_fields(&bytes[layout.model.clone()]) {
        let at = layout.model.start + offset;
        let own = f64::from_bits(u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()));
        assert_eq!(layout.with_model_f64(&bytes, offset, own), bytes, "{name}");
        let moved = layout.with_model_f64(&bytes, offset, own * (1.0 + 1e-9));
        let mut d = std::ptr::null_mut();
        assert_eq!(sim.fmu.deserialize(&moved, &mut d), ts::OK, "{name}: {}", sim.fmu.log.last());
        sim.fmu.free_state(&mut d);
    }
}
