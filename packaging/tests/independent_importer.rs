//! Loads the packed `AuvDepthPlant.fmu` through an independent FMI 2.0
//! importer, the `fmi` crate (jondo2010/rust-fmi), and checks it against a
//! reference integration of eq. (1) written here from the equations alone:
//! nothing of `fmu-plant` or `fmi-export` is used, only what the importer
//! parses from the FMU's own modelDescription.xml and what the binary returns.
//!
//! The FMU is read from `$FMU_DIR/AuvDepthPlant.fmu` when FMU_DIR is set,
//! else from `<workspace>/target/fmu/AuvDepthPlant.fmu` (what `cargo run
//! --release -p packaging` writes) whatever CARGO_TARGET_DIR is; when neither
//! exists (a clean tree), the test packs it itself through the packaging
//! library, into `target/packaging-tests/fmu` (a target directory of its own,
//! since the running `cargo test` holds the lock of the workspace's).

use std::collections::HashMap;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, Fmi2ModelDescription, ScalarVariableElement, Variability};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

const MODEL_IDENTIFIER: &str = "AuvDepthPlant";
/// Communication step and number of steps of the main run: 2 s.
const H: f64 = 0.01;
const STEPS: usize = 200;
const DELTA_E: f64 = 0.1;

// ---------------------------------------------------------------------------
// Locating and importing the FMU

fn fmu_path() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        if let Some(dir) = std::env::var_os("FMU_DIR").filter(|d| !d.is_empty()) {
            let path = PathBuf::from(dir).join(format!("{MODEL_IDENTIFIER}.fmu"));
            assert!(path.is_file(), "{} not found (FMU_DIR is set)", path.display());
            return path;
        }
        let root = packaging::workspace_root();
        let packed = root.join("target").join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu"));
        if packed.is_file() {
            return packed;
        }
        let target = root.join("target").join("packaging-tests");
        eprintln!("{} not found: packing it into {}", packed.display(), target.display());
        let fmus = packaging::package_into(&root, &target, &["fmu-plant"])
            .unwrap_or_else(|e| panic!("cannot pack {MODEL_IDENTIFIER}.fmu: {e}"));
        fmus.into_iter().next().expect("package_into returns the packed FMU")
    })
    .clone()
}

fn import() -> Fmi2Import {
    let path = fmu_path();
    fmi::import::from_path::<Fmi2Import>(&path)
        .unwrap_or_else(|e| panic!("the fmi crate cannot import {}: {e}", path.display()))
}

// ---------------------------------------------------------------------------
// A logger for the `log` facade, which the fmi crate's fmi2 logger callback
// feeds: every message the FMU logs, keyed by instance name (the log target),
// so the tests running in parallel do not see each other's messages.

struct Capture;

static MESSAGES: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());
static LOGGER: Capture = Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let entry = (record.target().to_owned(), record.level(), record.args().to_string());
        MESSAGES.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
    }
    fn flush(&self) {}
}

fn install_logger() {
    // Only the first call installs it; the others get an error, which is fine.
    let _ = log::set_logger(&LOGGER);
    log::set_max_level(log::LevelFilter::Trace);
}

fn messages_of(instance: &str) -> Vec<(log::Level, String)> {
    MESSAGES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .filter(|(target, _, _)| target == instance)
        .map(|(_, level, msg)| (*level, msg.clone()))
        .collect()
}

// ---------------------------------------------------------------------------
// What the test takes from the parsed modelDescription

/// Value references and Real start values by variable name.
struct Description {
    vr: HashMap<String, u32>,
    start: HashMap<String, f64>,
}

impl Description {
    fn of(md: &Fmi2ModelDescription) -> Self {
        let mut vr = HashMap::new();
        let mut start = HashMap::new();
        for sv in md.get_model_variables() {
            assert!(vr.insert(sv.name.clone(), sv.value_reference).is_none(), "variable {} declared twice", sv.name);
            if let ScalarVariableElement::Real(real) = &sv.elem {
                if let Some(s) = real.start {
                    start.insert(sv.name.clone(), s);
                }
            }
        }
        Description { vr, start }
    }

    fn vr(&self, name: &str) -> u32 {
        *self.vr.get(name).unwrap_or_else(|| panic!("no variable {name} in the modelDescription"))
    }

    fn start(&self, name: &str) -> f64 {
        *self.start.get(name).unwrap_or_else(|| panic!("variable {name} has no start value in the modelDescription"))
    }
}

const COEFFICIENT_NAMES: [&str; 23] = [
    "k11", "k14", "k18", "k21", "k22", "k231", "k232", "k24", "k25", "k26", "k27", "k28", "k29", "k301", "k302", "k31",
    "k32", "k34", "k35", "k36", "k37", "k38", "k39",
];
const OUTPUTS: [&str; 8] = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "dy_e", "Theta"];
const INITIAL_CONDITIONS: [&str; 6] = ["v_0", "alpha_0", "omega_z1_0", "theta_0", "y_e_0", "x_e_0"];
/// The optional fin servo: its parameters and its output (after the eight of eq. (1)).
const SERVO_PARAMETERS: [&str; 2] = ["tau_delta", "delta_rate_max"];
const SERVO_OUTPUT: &str = "delta_applied";
/// The water current's inputs (issue 16), m/s, default 0.
const CURRENT_INPUTS: [&str; 2] = ["u_current", "w_current"];

// ---------------------------------------------------------------------------
// The reference: eq. (1), integrated here.

/// The coefficients of eq. (1), as read from the modelDescription's start values.
#[derive(Clone, Copy, Debug)]
struct K {
    k11: f64,
    k14: f64,
    k18: f64,
    k21: f64,
    k22: f64,
    k231: f64,
    k232: f64,
    k24: f64,
    k25: f64,
    k26: f64,
    k27: f64,
    k28: f64,
    k29: f64,
    k301: f64,
    k302: f64,
    k31: f64,
    k32: f64,
    k34: f64,
    k35: f64,
    k36: f64,
    k37: f64,
    k38: f64,
    k39: f64,
}

impl K {
    fn from_description(d: &Description) -> Self {
        let k = |n: &str| d.start(n);
        K {
            k11: k("k11"),
            k14: k("k14"),
            k18: k("k18"),
            k21: k("k21"),
            k22: k("k22"),
            k231: k("k231"),
            k232: k("k232"),
            k24: k("k24"),
            k25: k("k25"),
            k26: k("k26"),
            k27: k("k27"),
            k28: k("k28"),
            k29: k("k29"),
            k301: k("k301"),
            k302: k("k302"),
            k31: k("k31"),
            k32: k("k32"),
            k34: k("k34"),
            k35: k("k35"),
            k36: k("k36"),
            k37: k("k37"),
            k38: k("k38"),
            k39: k("k39"),
        }
    }
}

/// State [v, alpha, omega_z1, theta, y_e, x_e].
type X = [f64; 6];

/// Eq. (1) as printed, with the deflection `d` already clamped.
fn rhs(k: &K, x: &X, d: f64) -> X {
    let [v, a, w, q, _, _] = *x;
    let t = q - a; // path angle Theta
    let v2 = v * v;
    let dv = k.k11 * v2 + k.k14 * t.sin() + k.k18 * a.cos();
    let da = (k.k21 * v2 * a
        + k.k22 * v * w
        + k.k231 * a * a.cos()
        + k.k232 * a.sin()
        + k.k24 * a * t.sin()
        + k.k25 * t.cos()
        + k.k26 * q.cos()
        + k.k27 * q.sin()
        + k.k28
        + k.k29 * v2 * d)
        / v;
    let dw = k.k301 * a.sin()
        + k.k302 * a * a.cos()
        + k.k31 * v2 * a
        + k.k32 * v * w
        + k.k34 * a * t.sin()
        + k.k35 * t.cos()
        + k.k36 * q.cos()
        + k.k37 * q.sin()
        + k.k38
        + k.k39 * v2 * d;
    [dv, da, dw, w, v * t.sin(), v * t.cos()]
}

fn add(x: &X, h: f64, d: &X) -> X {
    std::array::from_fn(|i| x[i] + h * d[i])
}

/// Classical RK4 over `duration` in `n` equal steps.
fn rk4(k: &K, x0: &X, d: f64, duration: f64, n: usize) -> X {
    let h = duration / n as f64;
    let mut x = *x0;
    for _ in 0..n {
        let k1 = rhs(k, &x, d);
        let k2 = rhs(k, &add(&x, 0.5 * h, &k1), d);
        let k3 = rhs(k, &add(&x, 0.5 * h, &k2), d);
        let k4 = rhs(k, &add(&x, h, &k3), d);
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    x
}

/// RK4 with one Richardson extrapolation (step h and h/2): sixth-order
/// accurate for this smooth right-hand side.
fn richardson(k: &K, x0: &X, d: f64, duration: f64, n: usize) -> X {
    let coarse = rk4(k, x0, d, duration, n);
    let fine = rk4(k, x0, d, duration, 2 * n);
    std::array::from_fn(|i| fine[i] + (fine[i] - coarse[i]) / 15.0)
}

/// The high-accuracy reference solution at `duration`, with a check that it
/// has converged far below the tolerances the FMU is held to.
fn reference(k: &K, x0: &X, d: f64, duration: f64) -> X {
    // 1 ms and 0.5 ms RK4 steps, extrapolated; then the same at half the steps.
    let n = (duration / 1e-3).round() as usize;
    let a = richardson(k, x0, d, duration, n);
    let b = richardson(k, x0, d, duration, 2 * n);
    for i in 0..6 {
        let scale = b[i].abs().max(1.0);
        assert!((a[i] - b[i]).abs() < 1e-11 * scale, "reference not converged in component {i}: {} vs {}", a[i], b[i]);
    }
    b
}

// ---------------------------------------------------------------------------
// Driving an instance

struct Plant {
    inst: InstanceCS,
    name: String,
    t: f64,
    steps: usize,
    t0: f64,
}

impl Plant {
    fn new(imp: &Fmi2Import, name: &str) -> Self {
        let inst =
            imp.instantiate_cs(name, false, false).unwrap_or_else(|e| panic!("fmi2Instantiate of {name} failed: {e}"));
        Plant { inst, name: name.to_owned(), t: 0.0, steps: 0, t0: 0.0 }
    }

    fn set(&mut self, d: &Description, name: &str, value: f64) -> Result<Fmi2Res, Fmi2Error> {
        self.inst.set_real(&[d.vr(name)], &[value])
    }

    fn get(&mut self, d: &Description, name: &str) -> f64 {
        let mut out = [f64::NAN];
        self.inst
            .get_real(&[d.vr(name)], &mut out)
            .unwrap_or_else(|e| panic!("{}: fmi2GetReal({name}) failed: {e:?}", self.name));
        out[0]
    }

    fn outputs(&mut self, d: &Description) -> [f64; 8] {
        let vrs: Vec<u32> = OUTPUTS.iter().map(|n| d.vr(n)).collect();
        let mut out = [f64::NAN; 8];
        self.inst
            .get_real(&vrs, &mut out)
            .unwrap_or_else(|e| panic!("{}: fmi2GetReal(outputs) failed: {e:?}", self.name));
        out
    }

    /// fmi2SetupExperiment (start 0, stop 60 as in the DefaultExperiment) and
    /// fmi2EnterInitializationMode.
    fn enter_initialization(&mut self, md: &Fmi2ModelDescription) {
        let exp = md.default_experiment.as_ref().expect("DefaultExperiment");
        let (start, stop) = (exp.start_time(), exp.stop_time());
        self.inst
            .setup_experiment(Some(1e-6), start, Some(stop))
            .unwrap_or_else(|e| panic!("{}: fmi2SetupExperiment failed: {e:?}", self.name));
        self.inst
            .enter_initialization_mode()
            .unwrap_or_else(|e| panic!("{}: fmi2EnterInitializationMode failed: {e:?}", self.name));
        self.t = start;
        self.t0 = start;
        self.steps = 0;
    }

    fn exit_initialization(&mut self) {
        self.inst
            .exit_initialization_mode()
            .unwrap_or_else(|e| panic!("{}: fmi2ExitInitializationMode failed: {e:?}", self.name));
    }

    /// `n` communication steps of H, communication points computed as
    /// t0 + i*H so they do not drift.
    fn step(&mut self, n: usize) {
        for _ in 0..n {
            let r = self.inst.do_step(self.t, H, true);
            assert!(
                matches!(r, Ok(Fmi2Res::OK)),
                "{}: fmi2DoStep({}, {H}) returned {r:?}; log: {:?}",
                self.name,
                self.t,
                messages_of(&self.name)
            );
            self.steps += 1;
            self.t = self.t0 + self.steps as f64 * H;
        }
    }
}

/// Reference outputs [v, alpha, omega_z1, theta, y_e, x_e, dy_e, Theta] from a state.
fn outputs_of(x: &X) -> [f64; 8] {
    let t = x[3] - x[1];
    [x[0], x[1], x[2], x[3], x[4], x[5], x[0] * t.sin(), t]
}

/// Compare every output with the reference; y_e within 1e-6 m as specified,
/// the others within bounds of the same (RK4 at 10 ms) accuracy class.
fn assert_matches_reference(label: &str, got: &[f64; 8], want: &[f64; 8]) {
    // v, alpha, omega_z1, theta, y_e, x_e, dy_e, Theta
    // (The FMU's RK4 at 10 ms leaves truncation errors of order 1e-9 in the
    // rates during the short-period transient; the reference's are ~1e-12.)
    let tol = [1e-7, 1e-8, 1e-7, 1e-8, 1e-6, 1e-6, 1e-7, 1e-8];
    let mut report = String::new();
    let mut ok = true;
    for i in 0..8 {
        let err = (got[i] - want[i]).abs();
        let pass = err <= tol[i];
        ok &= pass;
        report += &format!(
            "\n  {:>8}: FMU {:+.12e}  reference {:+.12e}  |diff| {:.2e} (tol {:.0e}){}",
            OUTPUTS[i],
            got[i],
            want[i],
            err,
            tol[i],
            if pass { "" } else { "  <-- FAIL" }
        );
    }
    assert!(ok, "{label}: the FMU differs from the reference integration of eq. (1):{report}");
    eprintln!("{label}:{report}");
}

fn initial_state(d: &Description) -> X {
    std::array::from_fn(|i| d.start(INITIAL_CONDITIONS[i]))
}

// ---------------------------------------------------------------------------
// The tests

#[test]
fn model_description_as_parsed_by_the_fmi_crate() {
    let imp = import();
    let md = imp.model_description();

    assert_eq!(md.fmi_version, "2.0");
    let cs = md.co_simulation.as_ref().expect("the FMU must declare <CoSimulation>");
    assert_eq!(cs.model_identifier, MODEL_IDENTIFIER);
    let me = md.model_exchange.as_ref().expect("the plant also declares <ModelExchange>");
    assert_eq!(me.model_identifier, MODEL_IDENTIFIER, "one binary serves both interfaces");
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));

    // GUID: "{8-4-4-4-12}" lower-case hex.
    let guid = md.guid.as_str();
    let inner = guid
        .strip_prefix('{')
        .and_then(|g| g.strip_suffix('}'))
        .unwrap_or_else(|| panic!("GUID {guid:?} is not in braces"));
    let groups: Vec<&str> = inner.split('-').collect();
    assert_eq!(groups.iter().map(|g| g.len()).collect::<Vec<_>>(), [8, 4, 4, 4, 12], "GUID {guid:?}");
    assert!(
        groups.iter().all(|g| g.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))),
        "GUID {guid:?}"
    );

    // The binary must accept the description's GUID (it checks it in fmi2Instantiate).
    install_logger();
    drop(Plant::new(&imp, "guid-ok"));

    // Expected variables, causalities and variabilities.
    let by_name: HashMap<&str, &fmi::fmi2::schema::ScalarVariable> =
        md.get_model_variables().map(|sv| (sv.name.as_str(), sv)).collect();
    let expect = |name: &str, causality: Causality, variability: Variability| {
        let sv = by_name.get(name).unwrap_or_else(|| panic!("variable {name} missing"));
        assert_eq!(sv.causality, causality, "{name}: causality");
        assert_eq!(sv.variability.unwrap_or_default(), variability, "{name}: variability");
        assert!(matches!(sv.elem, ScalarVariableElement::Real(_)), "{name} must be Real");
    };
    for name in std::iter::once(&"delta_e").chain(&CURRENT_INPUTS) {
        expect(name, Causality::Input, Variability::Continuous);
    }
    for name in OUTPUTS.iter().chain(&[SERVO_OUTPUT]) {
        expect(name, Causality::Output, Variability::Continuous);
    }
    for name in COEFFICIENT_NAMES.iter().chain(&["delta_max"]).chain(&INITIAL_CONDITIONS).chain(&SERVO_PARAMETERS) {
        expect(name, Causality::Parameter, Variability::Fixed);
    }
    // Model Exchange: the six states of eq. (1) and the servo position, each with its derivative.
    let states = ["v", "alpha", "omega_z1", "theta", "y_e", "x_e", "servo_position"];
    expect("servo_position", Causality::Local, Variability::Continuous);
    for s in states {
        expect(&format!("der({s})"), Causality::Local, Variability::Continuous);
    }
    assert_eq!(
        md.num_variables(),
        1 + CURRENT_INPUTS.len()
            + OUTPUTS.len()
            + 1
            + COEFFICIENT_NAMES.len()
            + 1
            + INITIAL_CONDITIONS.len()
            + SERVO_PARAMETERS.len()
            + 1
            + states.len()
    );
    let names: Vec<&str> = md.get_model_variables().map(|sv| sv.name.as_str()).collect();
    let derivatives: Vec<&str> =
        md.model_structure.derivatives.unknowns.iter().map(|u| names[u.index as usize - 1]).collect();
    let want: Vec<String> = states.iter().map(|s| format!("der({s})")).collect();
    assert_eq!(derivatives, want, "ModelStructure/Derivatives in the order of the states");

    let d = Description::of(md);
    // Unique value references.
    let mut vrs: Vec<u32> = d.vr.values().copied().collect();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), md.num_variables(), "value references must be unique");
    // Every parameter has a start value; the documented defaults.
    for name in COEFFICIENT_NAMES.iter().chain(&["delta_max"]).chain(&INITIAL_CONDITIONS) {
        assert!(d.start(name).is_finite(), "{name}: start value");
    }
    assert_eq!(d.start("v_0"), 30.0);
    assert_eq!((d.start("tau_delta"), d.start("delta_rate_max")), (0.0, 0.0), "the servo is off by default");
    assert_eq!(d.start("delta_e"), 0.0);
    assert!((d.start("delta_max") - 30f64.to_radians()).abs() < 1e-15);

    // ModelStructure: the eight outputs and delta_applied, in the order of
    // the variable list (indices are 1-based into ModelVariables).
    let listed: Vec<&str> = md.model_structure.outputs.unknowns.iter().map(|u| names[u.index as usize - 1]).collect();
    let mut want = OUTPUTS.to_vec();
    want.push(SERVO_OUTPUT);
    assert_eq!(listed, want);
}

#[test]
fn tampered_guid_is_refused_at_instantiation() {
    // Repack the FMU with a different GUID in its modelDescription.xml: the
    // binary must refuse to instantiate it (and log why), not misbehave.
    let src = fmu_path();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&src).unwrap()).unwrap();
    let dir = std::env::temp_dir().join(format!("independent-importer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dst = dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    {
        let mut out = zip::ZipWriter::new(std::fs::File::create(&dst).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        for i in 0..archive.len() {
            let mut f = archive.by_index(i).unwrap();
            let name = f.name().to_owned();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            if name == "modelDescription.xml" {
                let xml = String::from_utf8(bytes).unwrap();
                let start = xml.find("guid=\"{").expect("guid attribute") + "guid=\"{".len();
                let mut tampered = xml.clone();
                tampered.replace_range(start..start + 8, "00000000");
                assert_ne!(tampered, xml);
                bytes = tampered.into_bytes();
            }
            out.start_file(name, options).unwrap();
            out.write_all(&bytes).unwrap();
        }
        out.finish().unwrap();
    }
    let imp = fmi::import::from_path::<Fmi2Import>(&dst).expect("the repacked FMU imports");
    std::fs::remove_dir_all(&dir).ok();
    install_logger();
    let r = imp.instantiate_cs("guid-tampered", false, false);
    assert!(matches!(r, Err(fmi::Error::Instantiation)), "instantiation with a wrong GUID must fail: {r:?}");
    let log = messages_of("guid-tampered");
    assert!(
        log.iter().any(|(level, m)| *level == log::Level::Error && m.contains("GUID")),
        "the refusal must be logged as an error naming the GUID: {log:?}"
    );
}

#[test]
fn steps_match_an_independent_integration_of_eq_1() {
    install_logger();
    let imp = import();
    let md = imp.model_description();
    let d = Description::of(md);
    let k = K::from_description(&d);
    let x0 = initial_state(&d);

    let mut p = Plant::new(&imp, "steps");
    p.enter_initialization(md);
    p.exit_initialization();

    // Initial outputs: at rest at the default v_0 = 30 m/s, at the surface.
    let y0 = p.outputs(&d);
    assert_eq!(y0[0], 30.0, "v after initialization");
    assert_eq!(y0[4], 0.0, "y_e after initialization");
    assert_eq!(y0, outputs_of(&x0), "initial outputs must be the initial conditions");

    assert!(matches!(p.set(&d, "delta_e", DELTA_E), Ok(Fmi2Res::OK)));
    p.step(STEPS);
    assert!((p.t - 2.0).abs() < 1e-12);
    let got = p.outputs(&d);
    let want = outputs_of(&reference(&k, &x0, DELTA_E, STEPS as f64 * H));
    assert_matches_reference("delta_e = 0.1 for 2 s", &got, &want);
    // The comparison is not trivial: the input has visibly moved the vehicle.
    assert!(want[4].abs() > 0.1, "y_e = {} m: the plane deflection must change the depth", want[4]);
    assert!(want[3].abs() > 0.01, "theta = {} rad", want[3]);
    // And the FMU's named outputs the brief calls out, read one by one.
    assert_eq!(p.get(&d, "y_e"), got[4]);
    assert_eq!(p.get(&d, "v"), got[0]);
    assert_eq!(p.get(&d, "theta"), got[3]);
    assert_eq!(p.get(&d, "delta_e"), DELTA_E, "the input reads back as set");

    p.inst.terminate().expect("fmi2Terminate");
}

#[test]
fn deflection_is_clamped_to_delta_max() {
    install_logger();
    let imp = import();
    let md = imp.model_description();
    let d = Description::of(md);
    let k = K::from_description(&d);
    let x0 = initial_state(&d);
    let delta_max = d.start("delta_max");

    for (i, command) in [1.0, -1.0].into_iter().enumerate() {
        let mut p = Plant::new(&imp, &format!("clamp-{i}"));
        p.enter_initialization(md);
        p.exit_initialization();
        p.set(&d, "delta_e", command).expect("set delta_e");
        p.step(100);
        let got = p.outputs(&d);
        let want = outputs_of(&reference(&k, &x0, command.clamp(-delta_max, delta_max), 100.0 * H));
        assert_matches_reference(&format!("delta_e = {command} (clamped to +-{delta_max}) for 1 s"), &got, &want);
    }
}

#[test]
fn every_term_of_eq_1_with_parameters_set_through_the_importer() {
    // The default coefficients leave 13 terms of eq. (1) at zero, so the run
    // above cannot see a wrong sin/cos or sign in them. Here every
    // coefficient and initial condition is set (fmi2SetReal before
    // initialization) to a non-zero value and the run is compared again.
    install_logger();
    let imp = import();
    let md = imp.model_description();
    let d = Description::of(md);
    let mut k = K::from_description(&d);
    (k.k14, k.k231, k.k24, k.k25, k.k26, k.k27, k.k28) = (-0.5, -0.3, 0.2, -0.4, 0.1, 0.15, 0.05);
    (k.k301, k.k302, k.k34, k.k35, k.k36, k.k38) = (-0.02, 0.03, 0.01, -0.02, 0.015, 0.005);
    (k.k11, k.k18, k.k22, k.k37) = (k.k11 * 1.1, k.k18 * 0.9, k.k22 * 1.2, k.k37 * 2.0);
    let values = [
        k.k11, k.k14, k.k18, k.k21, k.k22, k.k231, k.k232, k.k24, k.k25, k.k26, k.k27, k.k28, k.k29, k.k301, k.k302,
        k.k31, k.k32, k.k34, k.k35, k.k36, k.k37, k.k38, k.k39,
    ];
    let x0: X = [25.0, 0.02, -0.01, 0.05, 3.0, -7.0];
    let delta_max = 0.2;

    let mut p = Plant::new(&imp, "all-terms");
    let vrs: Vec<u32> = COEFFICIENT_NAMES.iter().map(|n| d.vr(n)).collect();
    p.inst.set_real(&vrs, &values).expect("set the coefficients");
    let vrs: Vec<u32> = INITIAL_CONDITIONS.iter().map(|n| d.vr(n)).collect();
    p.inst.set_real(&vrs, &x0).expect("set the initial conditions");
    p.set(&d, "delta_max", delta_max).expect("set delta_max");
    p.enter_initialization(md);
    p.exit_initialization();
    assert_eq!(p.outputs(&d), outputs_of(&x0), "initial outputs from the set initial conditions");
    for (name, value) in COEFFICIENT_NAMES.iter().zip(values) {
        assert_eq!(p.get(&d, name), value, "{name} reads back as set");
    }

    // 0.5 s inside the limit, then 0.5 s clamped at delta_max.
    p.set(&d, "delta_e", 0.15).unwrap();
    p.step(50);
    let x_half = reference(&k, &x0, 0.15, 50.0 * H);
    assert_matches_reference("all terms, delta_e = 0.15 for 0.5 s", &p.outputs(&d), &outputs_of(&x_half));
    p.set(&d, "delta_e", 0.35).unwrap();
    p.step(50);
    let want = outputs_of(&reference(&k, &x_half, delta_max, 50.0 * H));
    assert_matches_reference("all terms, then delta_e = 0.35 clamped to 0.2 for 0.5 s", &p.outputs(&d), &want);
}

#[test]
fn fmu_state_get_set_and_serialize_round_trip() {
    install_logger();
    let imp = import();
    let md = imp.model_description();
    let d = Description::of(md);
    let k = K::from_description(&d);
    let x0 = initial_state(&d);

    let mut p = Plant::new(&imp, "state");
    p.enter_initialization(md);
    p.exit_initialization();
    p.set(&d, "delta_e", DELTA_E).unwrap();
    p.step(STEPS / 2);
    let at_1s = p.outputs(&d);
    let saved = p.inst.get_fmu_state().expect("fmi2GetFMUstate");
    let bytes = p.inst.serialize_fmu_state(&saved).expect("fmi2SerializeFMUstate");
    assert!(!bytes.is_empty());

    // A different second half: another input.
    p.set(&d, "delta_e", -0.3).unwrap();
    p.step(STEPS / 2);
    let other_2s = p.outputs(&d);
    assert_ne!(other_2s, at_1s);

    // Back to t = 1 s: outputs, input and time are restored.
    p.inst.set_fmu_state(&saved).ok().expect("fmi2SetFMUstate");
    assert_eq!(p.outputs(&d), at_1s, "outputs after fmi2SetFMUstate");
    assert_eq!(p.get(&d, "delta_e"), DELTA_E, "the input value is part of the FMU state");
    p.steps = STEPS / 2;
    p.t = p.t0 + p.steps as f64 * H;
    // Continuing with the restored input reproduces the uninterrupted run.
    p.step(STEPS / 2);
    let want = outputs_of(&reference(&k, &x0, DELTA_E, STEPS as f64 * H));
    assert_matches_reference("restored at 1 s, continued to 2 s", &p.outputs(&d), &want);

    // Restore again and replay the other branch: bit for bit the same.
    p.inst.set_fmu_state(&saved).ok().expect("fmi2SetFMUstate (second time)");
    p.steps = STEPS / 2;
    p.t = p.t0 + p.steps as f64 * H;
    p.set(&d, "delta_e", -0.3).unwrap();
    p.step(STEPS / 2);
    assert_eq!(p.outputs(&d), other_2s, "replay after fmi2SetFMUstate must be deterministic");

    // Serialized state, deserialized into a fresh instance.
    let mut q = Plant::new(&imp, "state-copy");
    q.enter_initialization(md);
    q.exit_initialization();
    let restored = q.inst.deserialize_fmu_state(&bytes).expect("fmi2DeSerializeFMUstate");
    q.inst.set_fmu_state(&restored).ok().expect("fmi2SetFMUstate (deserialized)");
    assert_eq!(q.outputs(&d), at_1s, "outputs of the deserialized state");
    q.steps = STEPS / 2;
    q.t = q.t0 + q.steps as f64 * H;
    q.step(STEPS / 2);
    assert_matches_reference("deserialized at 1 s, continued to 2 s", &q.outputs(&d), &want);

    // Damaged buffers are refused with an error, never a crash.
    let truncated = &bytes[..bytes.len() / 2];
    assert!(q.inst.deserialize_fmu_state(truncated).is_err(), "a truncated state must be refused");
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x55;
    assert!(q.inst.deserialize_fmu_state(&flipped).is_err(), "a corrupted state must be refused");
}

#[test]
fn non_positive_v_0_is_refused_by_the_set() {
    install_logger();
    let imp = import();
    let md = imp.model_description();
    let d = Description::of(md);
    // (v_0 > 0 is its declared range: min = the smallest positive double.)
    for (i, v_0) in [-1.0, 0.0].into_iter().enumerate() {
        let name = format!("bad-v0-{i}");
        let mut p = Plant::new(&imp, &name);
        let r = p.set(&d, "v_0", v_0);
        assert!(r.is_err(), "setting v_0 = {v_0} returned {r:?}");
        let log = messages_of(&name);
        assert!(
            log.iter().any(|(level, m)| *level == log::Level::Error && m.contains("v_0")),
            "the rejection must be logged as an error naming v_0: {log:?}"
        );

        // After fmi2Error the instance may be reset (FMI 2.0, 2.1.3): then it is
        // as newly instantiated, with the default v_0, and runs normally.
        p.inst.reset().expect("fmi2Reset after the error");
        p.enter_initialization(md);
        p.exit_initialization();
        assert_eq!(p.get(&d, "v"), 30.0, "after fmi2Reset, v_0 is back to its start value");
        p.step(1);
    }
}
