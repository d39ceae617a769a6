//! Restored FMU states, edited in a real serialized state (after noisy,
//! delayed steps) with the checksum recomputed: each internal field that
//! save_state writes set to a value the sensors could never reach, and each
//! kind of bad settable value (NaN, out of range), must be rejected by
//! fmi2DeSerializeFMUstate with fmi2Error and a message, the instance unchanged.

use fmi_export::core::snapshot::{TAG_INTEGER, TAG_REAL};
use fmi_export::StateReader;
use fmi_testing::harness::{self as ts, Fmu, Profile, SerialLayout, Sim};
use fmu_sensors::{AuvSensors, CHANNELS};

fn api() -> ts::Fmi2Api {
    fmi_testing::fmi2_api!(fmu_sensors::__fmi2_exports)
}

/// Where save_state put each channel's fields (byte offsets in the model part).
struct ChannelFields {
    head: usize,
    len: usize,
    line: Vec<usize>,
    output: usize,
}

/// The start time's offset: save_state writes it first.
const START_TIME_AT: usize = 0;

/// Walk save_state's write order: start time, then per channel the next
/// sample index (u64), the head (u32), the delay line (length-prefixed) and
/// the output.
fn fields(model: &[u8]) -> Vec<ChannelFields> {
    let mut r = StateReader::new(model);
    let at = |r: &StateReader| model.len() - r.remaining();
    r.f64().unwrap();
    let mut channels = Vec::new();
    for _ in 0..5 {
        r.u64().unwrap();
        let head = at(&r);
        r.u32().unwrap();
        let len = at(&r);
        let mut line = Vec::new();
        for _ in 0..r.u64().unwrap() {
            line.push(at(&r));
            r.f64().unwrap();
        }
        let output = at(&r);
        r.f64().unwrap();
        channels.push(ChannelFields { head, len, line, output });
    }
    r.finish().unwrap();
    channels
}

const DELAY_Y_E: u32 = 33;
const DELAY_THETA: u32 = 53;

/// Sensors with delays of 3 (y_e) and 2 (theta) samples and noise, after 50
/// steps of 10 ms, and the serialized state.
fn stepped() -> (Sim, Vec<u8>) {
    let p = Profile::of::<AuvSensors>();
    let fmu = Fmu::new(&api(), &p.guid, false).unwrap();
    fmu.ok(fmu.setup(0.0, None), "setup").unwrap();
    fmu.ok(fmu.set_integers(&[DELAY_Y_E, DELAY_THETA], &[3, 2]), "delays").unwrap();
    fmu.ok(fmu.set_reals(&[30, 50], &[0.05, 0.002]), "sigmas").unwrap();
    fmu.ok(fmu.enter(), "enter").unwrap();
    fmu.ok(fmu.exit(), "exit").unwrap();
    let mut sim = Sim::resume(fmu, &p, 0.0, 0.01);
    for k in 0..50 {
        sim.step(&[(1, 10.0 + 0.1 * k as f64), (3, 0.01 * k as f64)]).unwrap();
    }
    let bytes = sim.fmu.current_state_bytes().unwrap();
    (sim, bytes)
}

#[test]
fn internal_fields_out_of_reach_are_rejected_on_restore() {
    let (sim, bytes) = stepped();
    let layout = SerialLayout::parse(&bytes).unwrap();
    let model = bytes[layout.model.clone()].to_vec();
    let channels = fields(&model);
    assert_eq!(channels.iter().map(|c| c.line.len()).collect::<Vec<_>>(), [3, 0, 2, 0, 0]);
    // The real state restores.
    let mut d = std::ptr::null_mut();
    assert_eq!(sim.fmu.deserialize(&bytes, &mut d), ts::OK, "{}", sim.fmu.log.last());
    sim.fmu.free_state(&mut d);

    let mut failures = Vec::new();
    let mut expect = |what: String, edited: Vec<u8>, fragment: &str| {
        if let Err(e) = sim.fmu.expect_state_rejected(&edited, fragment) {
            failures.push(format!("{what}: {e}"));
        }
    };
    for x in [f64::NAN, f64::INFINITY] {
        expect(format!("start time = {x}"), layout.with_model_f64(&bytes, START_TIME_AT, x), "start time");
    }
    for (c, name) in channels.iter().zip(CHANNELS) {
        for x in [f64::NAN, f64::NEG_INFINITY] {
            expect(format!("{name} output = {x}"), layout.with_model_f64(&bytes, c.output, x), "non-finite");
            for (j, at) in c.line.iter().enumerate() {
                expect(format!("{name} line[{j}] = {x}"), layout.with_model_f64(&bytes, *at, x), "non-finite");
            }
        }
        // The head outside the line.
        let head = (c.line.len() as u32 + 1).to_le_bytes();
        let mut m = model.clone();
        m[c.head..c.head + 4].copy_from_slice(&head);
        expect(format!("{name} head past the line"), layout.with_model(&bytes, &m), "head");
        // A line longer than MAX_DELAY (the bytes for its values missing or not: refused on the length).
        let mut m = model.clone();
        m[c.len..c.len + 8].copy_from_slice(&10_001u64.to_le_bytes());
        expect(format!("{name} line of 10001 samples"), layout.with_model(&bytes, &m), "10001 samples");
    }
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}

#[test]
fn settable_values_that_fmi2_set_would_reject_are_rejected_on_restore() {
    let (sim, bytes) = stepped();
    let layout = SerialLayout::parse(&bytes).unwrap();
    let with = |vr: u32, tag: u8, value: &[u8]| {
        let v = layout.saved_variable(&bytes, vr).unwrap_or_else(|| panic!("value reference {vr} not saved"));
        assert_eq!(v.tag, tag, "value reference {vr}");
        layout.patched(&bytes, v.value_at(), value)
    };
    let real = |vr, x: f64| with(vr, TAG_REAL, &x.to_bits().to_le_bytes());
    let integer = |vr, k: i32| with(vr, TAG_INTEGER, &k.to_le_bytes());
    let cases = [
        ("y_e = NaN", real(1, f64::NAN), "'y_e' (value reference 1) = NaN is not finite"),
        ("sigma_y_e = -1", real(30, -1.0), "'sigma_y_e' (value reference 30) = -1 is outside its range"),
        ("resolution_dy_e = -1", real(42, -1.0), "'resolution_dy_e' (value reference 42) = -1 is outside its range"),
        ("period_theta = 0", real(54, 0.0), "'period_theta' (value reference 54) = 0 is not positive"),
        ("dropout_v = 2", real(75, 2.0), "'dropout_v' (value reference 75) = 2 is outside its range"),
        ("delay_y_e = -1", integer(DELAY_Y_E, -1), "'delay_y_e' (value reference 33) = -1 is outside its range"),
    ];
    let mut failures = Vec::new();
    for (what, edited, fragment) in cases {
        if let Err(e) = sim.fmu.expect_state_rejected(&edited, fragment) {
            failures.push(format!("{what}: {e}"));
        }
    }
    assert!(failures.is_empty(), "accepted or badly rejected:\n{}", failures.join("\n"));
}
