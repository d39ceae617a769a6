//! Random call sequences through the FMI 3.0 C API of an FMU exported with
//! `fmi-export`, each call checked against an independent reference model of
//! an FMI 3.0 instance, and a memory test of FMI 3.0 lifecycles.
//!
//! The reference ([`allowed`], [`next_state`], [`settable`]) is written from
//! the FMI 3.0 standard (section 3.2: the Model Exchange state machine,
//! section 4.2: the Co-Simulation state machine, section 2.3.x: the functions
//! allowed in each state; section 2.4.7: which variables fmi3Set{VariableType}
//! may write in which state), not from the exporter's `state_machine.rs`.
//! The facts of the FMU (variables, ranges, start values, continuous states,
//! event indicators, log categories, capabilities) come from the FMI 3.0
//! modelDescription.xml it ships ([`Facts3::shipped`] runs its describe tool
//! with `--fmi3`).
//!
//! Every call has exactly one expected status: fmi3OK for a legal call with
//! good arguments, fmi3Error, logged with a message that names the function
//! (and the variable where one is at fault) and no FMI 2.0 name, for a call
//! in the wrong state, an unknown value reference, a value of the wrong type,
//! NaN/Inf or a value outside [min, max], a wrong nValues/nx/nz, a corrupted
//! serialized state.
//!
//! Choices (the standard leaves them, or this FMU declares them):
//! * Error state. After fmi3Error "the simulation must not be continued";
//!   the standard names fmi3SetFMUState, fmi3Reset and fmi3FreeInstance as
//!   the ways on. The instance here enters an Error state in which, besides
//!   those, the other FMU-state functions, fmi3SetDebugLogging and the getters
//!   (values, and for Model Exchange states, derivatives, event indicators,
//!   nominals: for diagnostics, as FMI 2.0 allows) answer; every other call
//!   is refused. The reference requires exactly that.
//! * Values are readable from Initialization Mode on (the standard also
//!   allows fmi3Get{VariableType} in Instantiated; this layer refuses it, as
//!   in FMI 2.0; `fmu-plant/tests/fmi3_call_table.rs` lists it).
//! * Configuration Mode and Reconfiguration Mode: the FMUs have no
//!   structural parameters, so fmi3EnterConfigurationMode is always refused
//!   and both states are never reached (the coverage report shows 0).
//! * Co-Simulation without Event Mode (hasEventMode = false, eventModeUsed
//!   refused at instantiation): fmi3EnterEventMode and fmi3EnterStepMode are
//!   never legal; fmi3ExitInitializationMode enters Step Mode.
//! * fmi3GetNumberOfContinuousStates / EventIndicators: the layer answers in
//!   every state of both interfaces with the description's counts (the
//!   ContinuousStateDerivative and EventIndicator elements); the reference
//!   requires that. (The fmi3 headers group them with the Model Exchange
//!   functions; answering a co-simulation instance too is taken as harmless,
//!   not checked against the standard's text.)
//! * A DoStep past a defined stop time is refused; a step to which the model
//!   answers terminateSimulation leads to Step Discarded (not expected with
//!   good values; counted).
//! * fmi3Boolean is C bool: any non-zero byte is true and reads back as 1.

// Test code: FMU states and instances are opaque handles passed straight to
// the FMU's C functions (never dereferenced here).
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments, clippy::type_complexity)]

use crate::description::{Causality, Initial, VarType, Variability};
use crate::driver::{OpWords, Picker};
use crate::harness::{counting_installed, rss_bytes, thread_live, VarInfo};
use crate::reference::{effective_initial, mentions};
use fmi_export::fmi3::types::*;
use proptest::prelude::any;
use proptest::test_runner::{Config, TestCaseError, TestError, TestRunner};
use std::collections::BTreeMap;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::Mutex;
use xml::reader::{EventReader, XmlEvent};

pub const OK: fmi3Status = 0;
pub const WARNING: fmi3Status = 1;
pub const ERROR: fmi3Status = 3;

// ===========================================================================
// The C API as a table of function pointers
// ===========================================================================

type I = fmi3Instance;

/// The FMI 3.0 functions (the export layer's one list of fmi3FunctionTypes.h),
/// built from a model crate's `export_fmu!` symbols with `fmi_export::fmi3_api!`.
pub use fmi_export::fmi3::api::Fmi3Api;

// ===========================================================================
// The FMI 3.0 modelDescription.xml the FMU ships
// ===========================================================================

/// One interface element's capability flags (xsd defaults: false).
#[derive(Debug, Clone, Default)]
pub struct Caps3 {
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub has_event_mode: bool,
}

/// What the driver knows about an FMU: its FMI 3.0 description, plus the
/// test's good ranges and steps.
#[derive(Debug, Clone)]
pub struct Facts3 {
    pub model: String,
    pub token: CString,
    /// Float64 (VarType::Real), Int32 (Integer), Enumeration (Integer with
    /// items: accessed with fmi3Get/SetInt64), Boolean.
    pub vars: Vec<VarInfo>,
    pub unknown_vrs: Vec<u32>,
    pub categories: Vec<String>,
    pub co_simulation: Option<Caps3>,
    pub model_exchange: Option<Caps3>,
    /// The continuous states (value references), in the order of
    /// `<ContinuousStateDerivative>` (the order of the state vector).
    pub state_vrs: Vec<u32>,
    /// The number of `<EventIndicator>` elements.
    pub ni: usize,
    /// Communication steps (s) that must succeed from a good state.
    pub good_steps: Vec<f64>,
    /// Steps longer than this must be refused.
    pub max_step: Option<f64>,
    /// Time increments of fmi3SetTime and the Euler steps of fmi3SetContinuousStates.
    pub me_steps: Vec<f64>,
}

type Attrs = BTreeMap<String, String>;

fn num(a: &Attrs, k: &str) -> Result<Option<f64>, String> {
    a.get(k).map(|s| s.trim().parse::<f64>().map_err(|e| format!("{k}={s:?}: {e}"))).transpose()
}

fn flag(a: &Attrs, k: &str) -> bool {
    a.get(k).is_some_and(|s| s == "true")
}

impl Facts3 {
    /// Parse an FMI 3.0 modelDescription.xml. Good values default to the
    /// start value +-1 % (+-1e-3 for 0) within [min, max], integers +-2,
    /// every item of an enumeration, both Booleans.
    pub fn parse(xml: &str) -> Result<Facts3, String> {
        let mut token = None;
        let mut model = String::new();
        let (mut cs, mut me) = (None, None);
        let mut categories = Vec::new();
        let mut enums: BTreeMap<String, Vec<i32>> = BTreeMap::new();
        let mut current_enum: Option<(String, Vec<i32>)> = None;
        let mut vars = Vec::new();
        let mut derivative_of = BTreeMap::new(); // derivative vr -> state vr
        let mut state_vrs = Vec::new();
        let mut ni = 0;
        let mut path: Vec<String> = Vec::new();
        for ev in EventReader::new(xml.as_bytes()) {
            match ev.map_err(|e| format!("modelDescription.xml: {e}"))? {
                XmlEvent::StartElement { name, attributes, .. } => {
                    let local = name.local_name;
                    let a: Attrs = attributes.into_iter().map(|a| (a.name.local_name, a.value)).collect();
                    let parent = path.last().map(String::as_str).unwrap_or("");
                    match (parent, local.as_str()) {
                        ("", "fmiModelDescription") => {
                            let v = a.get("fmiVersion").cloned().unwrap_or_default();
                            if !v.starts_with("3.") {
                                return Err(format!("fmiVersion {v:?}, not 3.x"));
                            }
                            token = a.get("instantiationToken").cloned();
                            model = a.get("modelName").cloned().unwrap_or_default();
                        }
                        ("fmiModelDescription", "CoSimulation" | "ModelExchange") => {
                            let caps = Caps3 {
                                can_get_and_set_fmu_state: flag(&a, "canGetAndSetFMUState"),
                                can_serialize_fmu_state: flag(&a, "canSerializeFMUState"),
                                has_event_mode: flag(&a, "hasEventMode"),
                            };
                            model = a.get("modelIdentifier").cloned().unwrap_or(model);
                            if local == "CoSimulation" {
                                cs = Some(caps)
                            } else {
                                me = Some(caps)
                            }
                        }
                        ("TypeDefinitions", "EnumerationType") => {
                            current_enum = Some((a.get("name").cloned().unwrap_or_default(), Vec::new()))
                        }
                        ("EnumerationType", "Item") => {
                            let v = num(&a, "value")?.ok_or("<Item> without value")?;
                            if let Some((_, items)) = current_enum.as_mut() {
                                items.push(v as i32);
                            }
                        }
                        ("LogCategories", "Category") => {
                            categories.push(a.get("name").cloned().ok_or("<Category> without name")?)
                        }
                        ("ModelVariables", ty) => vars.push(Self::variable(ty, &a, &enums)?),
                        ("ModelStructure", "ContinuousStateDerivative") => {
                            let vr = num(&a, "valueReference")?.ok_or("no valueReference")? as u32;
                            state_vrs.push(vr);
                        }
                        ("ModelStructure", "EventIndicator") => ni += 1,
                        _ => {}
                    }
                    // A Float64's `derivative`: the state it is the derivative of.
                    if parent == "ModelVariables" {
                        if let (Some(d), Some(vr)) = (num(&a, "derivative")?, num(&a, "valueReference")?) {
                            derivative_of.insert(vr as u32, d as u32);
                        }
                    }
                    path.push(local);
                }
                XmlEvent::EndElement { name } => {
                    path.pop();
                    if name.local_name == "EnumerationType" {
                        if let Some((n, items)) = current_enum.take() {
                            enums.insert(n, items);
                        }
                    }
                }
                _ => {}
            }
        }
        let token = token.ok_or("no instantiationToken")?;
        let state_vrs = state_vrs
            .iter()
            .map(|d| derivative_of.get(d).copied().ok_or(format!("ContinuousStateDerivative {d} has no derivative")))
            .collect::<Result<Vec<u32>, String>>()?;
        let max = vars.iter().map(|v: &VarInfo| v.vr).max().unwrap_or(0);
        let mut unknown_vrs: Vec<u32> = (0..=max + 2).filter(|vr| !vars.iter().any(|v| v.vr == *vr)).collect();
        unknown_vrs.extend([max + 1000, u32::MAX - 1, u32::MAX]);
        Ok(Facts3 {
            model,
            token: CString::new(token).map_err(|_| "a token with NUL")?,
            vars,
            unknown_vrs,
            categories,
            co_simulation: cs,
            model_exchange: me,
            state_vrs,
            ni,
            good_steps: vec![1e-3, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0],
            max_step: None,
            me_steps: vec![1e-3, 2e-3, 5e-3, 0.01],
        })
    }

    fn variable(ty: &str, a: &Attrs, enums: &BTreeMap<String, Vec<i32>>) -> Result<VarInfo, String> {
        let name = a.get("name").cloned().ok_or("a variable without name")?;
        let at = |e: String| format!("variable {name}: {e}");
        let vr = num(a, "valueReference").map_err(at)?.ok_or(format!("{name}: no valueReference"))? as u32;
        let items = if ty == "Enumeration" {
            let t = a.get("declaredType").ok_or(format!("{name}: an Enumeration without declaredType"))?;
            Some(enums.get(t).cloned().ok_or(format!("{name}: unknown type {t}"))?)
        } else {
            None
        };
        let vty = match ty {
            "Float64" => VarType::Real,
            "Int32" | "Enumeration" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            _ => VarType::String,
        };
        let causality = match a.get("causality").map(String::as_str).unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            c => return Err(format!("{name}: causality {c:?} (the driver knows no structural parameters)")),
        };
        let default_variability = if ty == "Float64" { "continuous" } else { "discrete" };
        let variability = match a.get("variability").map(String::as_str).unwrap_or(default_variability) {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            v => return Err(format!("{name}: variability {v:?}")),
        };
        let initial = match a.get("initial").map(String::as_str) {
            None => None,
            Some("exact") => Some(Initial::Exact),
            Some("approx") => Some(Initial::Approx),
            Some("calculated") => Some(Initial::Calculated),
            Some(i) => return Err(format!("{name}: initial {i:?}")),
        };
        let start = match (vty, a.get("start").map(String::as_str)) {
            (VarType::Boolean, Some(s)) => {
                if s == "true" || s == "1" {
                    1.0
                } else {
                    0.0
                }
            }
            (_, Some(s)) => s.trim().parse::<f64>().map_err(|e| format!("{name}: start {s:?}: {e}"))?,
            (_, None) => f64::NAN,
        };
        let (min, max) = match &items {
            Some(items) => (items.iter().min().map(|x| *x as f64), items.iter().max().map(|x| *x as f64)),
            None => (num(a, "min").map_err(at)?, num(a, "max").map_err(at)?),
        };
        let good = match vty {
            VarType::Boolean => (0.0, 1.0),
            _ if !start.is_finite() => (f64::NAN, f64::NAN),
            _ if items.is_some() => (min.unwrap_or(start), max.unwrap_or(start)),
            VarType::Integer => {
                ((start - 2.0).max(min.unwrap_or(f64::MIN)), (start + 2.0).min(max.unwrap_or(f64::MAX)))
            }
            _ => {
                let d = if start == 0.0 { 1e-3 } else { start.abs() * 1e-2 };
                ((start - d).max(min.unwrap_or(f64::NEG_INFINITY)), (start + d).min(max.unwrap_or(f64::INFINITY)))
            }
        };
        Ok(VarInfo { name, vr, ty: vty, causality, variability, initial, min, max, items, start, good })
    }

    /// The FMI 3.0 description the FMU ships: written by the crate's describe
    /// tool (`env!("CARGO_BIN_EXE_<crate>-describe")`) with `--fmi3` into a
    /// temporary directory, and read from there.
    pub fn shipped(describe_tool: &str) -> Facts3 {
        static N: Mutex<u32> = Mutex::new(0);
        let n = {
            let mut n = N.lock().unwrap_or_else(|e| e.into_inner());
            *n += 1;
            *n
        };
        let dir = std::env::temp_dir().join(format!("fmi-testing-fmi3-{}-{n}", std::process::id()));
        let out = std::process::Command::new(describe_tool)
            .arg("--fmi3")
            .arg(&dir)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {describe_tool}: {e}"));
        assert!(out.status.success(), "{describe_tool} --fmi3 failed: {}", String::from_utf8_lossy(&out.stderr));
        let path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let _ = std::fs::remove_dir_all(&dir);
        Facts3::parse(&xml).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// Override the good range of the variable `name`.
    pub fn good(mut self, name: &str, lo: f64, hi: f64) -> Facts3 {
        let model = self.model.clone();
        let v = self.vars.iter_mut().find(|v| v.name == name).unwrap_or_else(|| panic!("{model}: no {name}"));
        v.good = (lo, hi);
        self
    }

    /// Steps longer than `h` must be refused.
    pub fn max_step(mut self, h: f64) -> Facts3 {
        self.max_step = Some(h);
        self
    }

    pub fn var(&self, vr: u32) -> Option<&VarInfo> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    /// Whether `f` (a get or set of one type) has variables to access (true for other functions).
    pub fn has_variables_for(&self, f: F3) -> bool {
        match f {
            F3::GetInt32 | F3::SetInt32 => self.vars.iter().any(|v| v.ty == VarType::Integer && v.items.is_none()),
            F3::GetInt64 | F3::SetInt64 => self.vars.iter().any(|v| v.items.is_some()),
            F3::GetBoolean | F3::SetBoolean => self.vars.iter().any(|v| v.ty == VarType::Boolean),
            _ => true,
        }
    }

    pub fn nx(&self) -> usize {
        self.state_vrs.len()
    }
}

// ===========================================================================
// The reference: FMI 3.0 states and functions
// ===========================================================================

/// The states of an FMI 3.0 instance (sections 3.2 and 4.2), and the Error
/// state this reference adds (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum S3 {
    Instantiated,
    ConfigurationMode,
    InitializationMode,
    EventMode,
    StepMode,
    StepDiscarded,
    ContinuousTimeMode,
    ReconfigurationMode,
    Terminated,
    Error,
}

pub const ALL_S3: [S3; 10] = [
    S3::Instantiated,
    S3::ConfigurationMode,
    S3::InitializationMode,
    S3::EventMode,
    S3::StepMode,
    S3::StepDiscarded,
    S3::ContinuousTimeMode,
    S3::ReconfigurationMode,
    S3::Terminated,
    S3::Error,
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    ModelExchange,
    CoSimulation,
}

/// The FMI 3.0 functions the driver calls; `fmi3` + the variant's name is the C name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F3 {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat64,
    SetFloat64,
    GetInt32,
    SetInt32,
    GetInt64,
    SetInt64,
    GetBoolean,
    SetBoolean,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializeFMUState,
    DeserializeFMUState,
    EnterConfigurationMode,
    EnterStepMode,
    DoStep,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfContinuousStates,
    UpdateDiscreteStates,
}

pub const ALL_F3: [F3; 32] = {
    use F3::*;
    [
        SetDebugLogging,
        EnterInitializationMode,
        ExitInitializationMode,
        EnterEventMode,
        Terminate,
        Reset,
        GetFloat64,
        SetFloat64,
        GetInt32,
        SetInt32,
        GetInt64,
        SetInt64,
        GetBoolean,
        SetBoolean,
        GetFMUState,
        SetFMUState,
        FreeFMUState,
        SerializeFMUState,
        DeserializeFMUState,
        EnterConfigurationMode,
        EnterStepMode,
        DoStep,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetContinuousStateDerivatives,
        GetEventIndicators,
        GetContinuousStates,
        GetNominalsOfContinuousStates,
        GetNumberOfContinuousStates,
        UpdateDiscreteStates,
    ]
};

impl F3 {
    /// The C name (SerializeFMUState stands for fmi3SerializedFMUStateSize
    /// followed by fmi3SerializeFMUState; messages of either name it).
    pub fn name(self) -> String {
        format!("fmi3{self:?}")
    }
    fn index(self) -> usize {
        ALL_F3.iter().position(|f| *f == self).unwrap()
    }
}

/// May `f` be called in state `s` of an instance of `kind` (FMI 3.0
/// sections 3.2 / 4.2; Co-Simulation without Event Mode, no structural
/// parameters; the Error state as in the module documentation)?
pub fn allowed(kind: Kind, s: S3, f: F3) -> bool {
    use S3::*;
    let me = kind == Kind::ModelExchange;
    let cs = !me;
    match f {
        // Any state (FMU-state functions: in every state of both state machines).
        F3::SetDebugLogging
        | F3::Reset
        | F3::GetFMUState
        | F3::SetFMUState
        | F3::FreeFMUState
        | F3::SerializeFMUState
        | F3::DeserializeFMUState => true,
        F3::EnterInitializationMode => s == Instantiated,
        F3::ExitInitializationMode => s == InitializationMode,
        // ME: from Continuous-Time Mode; CS: only with eventModeUsed (never here).
        F3::EnterEventMode => me && s == ContinuousTimeMode,
        F3::Terminate => matches!(s, EventMode | ContinuousTimeMode | StepMode | StepDiscarded),
        F3::GetFloat64 | F3::GetInt32 | F3::GetInt64 | F3::GetBoolean => {
            matches!(
                s,
                InitializationMode | EventMode | ContinuousTimeMode | StepMode | StepDiscarded | Terminated | Error
            )
        }
        // Which variables: `settable`.
        F3::SetFloat64 | F3::SetInt32 | F3::SetInt64 | F3::SetBoolean => {
            matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepMode)
        }
        F3::EnterConfigurationMode => false,
        F3::EnterStepMode => false,
        F3::DoStep => cs && s == StepMode,
        F3::EnterContinuousTimeMode | F3::UpdateDiscreteStates => me && s == EventMode,
        F3::CompletedIntegratorStep | F3::SetContinuousStates => me && s == ContinuousTimeMode,
        F3::SetTime => me && matches!(s, EventMode | ContinuousTimeMode),
        F3::GetContinuousStateDerivatives | F3::GetEventIndicators | F3::GetContinuousStates => {
            me && matches!(s, InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error)
        }
        F3::GetNominalsOfContinuousStates => {
            me && matches!(s, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error)
        }
        // (with fmi3GetNumberOfEventIndicators; the layer answers in both interfaces, in every state)
        F3::GetNumberOfContinuousStates => true,
    }
}

/// The state an fmi3OK of `f` leads to (None: it stays; SetFMUState: the
/// state the FMU state was taken in, handled by the driver).
pub fn next_state(kind: Kind, f: F3) -> Option<S3> {
    match f {
        F3::EnterInitializationMode => Some(S3::InitializationMode),
        F3::ExitInitializationMode => Some(match kind {
            Kind::ModelExchange => S3::EventMode,
            Kind::CoSimulation => S3::StepMode,
        }),
        F3::EnterEventMode => Some(S3::EventMode),
        F3::EnterContinuousTimeMode => Some(S3::ContinuousTimeMode),
        F3::Terminate => Some(S3::Terminated),
        F3::Reset => Some(S3::Instantiated),
        _ => None,
    }
}

/// May fmi3Set{VariableType} write `v` in state `s` (FMI 3.0 section 2.4.7,
/// the conditions on setting variables; `initial` defaulted as its table)?
pub fn settable(v: &VarInfo, s: S3) -> bool {
    if matches!(v.variability, Variability::Constant) || v.causality == Causality::Independent {
        return false;
    }
    let input = v.causality == Causality::Input;
    let initial = effective_initial(v);
    match s {
        S3::Instantiated => input || matches!(initial, Some(Initial::Exact | Initial::Approx)),
        S3::InitializationMode => input || initial == Some(Initial::Exact),
        S3::EventMode | S3::StepMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        S3::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}

// ===========================================================================
// The logger
// ===========================================================================

#[derive(Default)]
struct Log3 {
    entries: Mutex<Vec<(fmi3Status, String, String)>>,
    violations: Mutex<Vec<String>>,
    categories: Vec<String>,
}

unsafe extern "C" fn log3(env: fmi3InstanceEnvironment, status: fmi3Status, category: fmi3String, msg: fmi3String) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: the environment is the driver's boxed Log3, alive as long as the instance.
        let log = unsafe { &*(env as *const Log3) };
        let text =
            |p: *const c_char| (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        let category = text(category).unwrap_or_default();
        let message = text(msg).unwrap_or_default();
        let mut v = log.violations.lock().unwrap_or_else(|e| e.into_inner());
        if !log.categories.contains(&category) {
            v.push(format!("undeclared category {category:?}: {message}"));
        }
        if !(0..=4).contains(&status) {
            v.push(format!("status {status} is not an fmi3Status: {message}"));
        }
        if message.contains("fmi2") {
            v.push(format!("an FMI 2.0 name in an FMI 3.0 message: {message}"));
        }
        log.entries.lock().unwrap_or_else(|e| e.into_inner()).push((status, category, message));
    });
}

// ===========================================================================
// The driver
// ===========================================================================

/// Calls per state before the call, and per function the fmi3OK and fmi3Error answers.
#[derive(Debug, Clone, Copy, Default)]
pub struct Coverage3 {
    pub in_state: [u64; 10],
    pub ok: [u64; 32],
    pub error: [u64; 32],
    pub sequences: u64,
    pub step_discarded: u64,
}

impl Coverage3 {
    pub fn merge(&mut self, o: &Coverage3) {
        for i in 0..10 {
            self.in_state[i] += o.in_state[i];
        }
        for i in 0..32 {
            self.ok[i] += o.ok[i];
            self.error[i] += o.error[i];
        }
        self.sequences += o.sequences;
        self.step_discarded += o.step_discarded;
    }
    pub fn total(&self) -> u64 {
        self.in_state.iter().sum()
    }
    pub fn share(&self, s: S3) -> f64 {
        self.in_state[ALL_S3.iter().position(|t| *t == s).unwrap()] as f64 / self.total().max(1) as f64
    }
    pub fn report(&self, name: &str) -> String {
        let mut out =
            format!("{name}: {} sequences, {} calls; share of calls per state:", self.sequences, self.total());
        for s in ALL_S3 {
            out += &format!(" {s:?} {:.1} %,", 100.0 * self.share(s));
        }
        let ok: u64 = self.ok.iter().sum();
        let err: u64 = self.error.iter().sum();
        out += &format!(" answers: {ok} fmi3OK, {err} fmi3Error; Step Discarded {}", self.step_discarded);
        let never: Vec<String> = ALL_F3.iter().filter(|f| self.ok[f.index()] == 0).map(|f| f.name()).collect();
        out += &format!("; never fmi3OK: {never:?}");
        let refused: Vec<String> = ALL_F3
            .iter()
            .filter(|f| self.error[f.index()] > 0)
            .map(|f| format!("{} {}", f.name(), self.error[f.index()]))
            .collect();
        out += &format!("; fmi3Error answers: {}", refused.join(", "));
        out
    }
    /// The run went where it should: the main states of `kind` reached
    /// often, Error below 10 %, every function legal in `kind` answered
    /// fmi3OK at least once and every one refused at least once.
    pub fn assert_meaningful(&self, kind: Kind, f3: &Facts3) {
        let main: &[S3] = match kind {
            Kind::CoSimulation => &[S3::Instantiated, S3::InitializationMode, S3::StepMode, S3::Terminated],
            Kind::ModelExchange => {
                &[S3::Instantiated, S3::InitializationMode, S3::EventMode, S3::ContinuousTimeMode, S3::Terminated]
            }
        };
        for s in main {
            assert!(self.share(*s) > 0.02, "{s:?}: {:.2} % of the calls", 100.0 * self.share(*s));
        }
        assert!(self.share(S3::Error) < 0.10, "Error: {:.1} % of the calls", 100.0 * self.share(S3::Error));
        for f in ALL_F3 {
            let can_succeed = ALL_S3.iter().any(|s| allowed(kind, *s, f));
            if can_succeed && f3.has_variables_for(f) {
                assert!(self.ok[f.index()] > 0, "{} never answered fmi3OK", f.name());
            }
            // Legal everywhere and without a bad argument the driver passes: never refused.
            let refusable =
                !matches!(f, F3::Reset | F3::GetFMUState | F3::FreeFMUState | F3::GetNumberOfContinuousStates);
            if refusable {
                assert!(self.error[f.index()] > 0, "{} was never refused", f.name());
            }
        }
    }
}

/// What the reference knows of an instance: its state and time, the values
/// it must read back, its continuous states when known.
#[derive(Debug, Clone, PartialEq)]
struct Model {
    state: S3,
    time: f64,
    stop: Option<f64>,
    /// Parameters and inputs: value bits (Float64), or the integer / Boolean value as i64 bits.
    /// None after an error (the values are undefined then).
    values: Option<BTreeMap<u32, u64>>,
    /// The continuous states as last set or read (ME).
    x: Option<Vec<f64>>,
}

/// What a call must answer.
#[derive(Debug, Clone)]
enum Exp {
    Ok,
    /// fmi3Error, the message naming the function and, if any are given, one of the names.
    Error(Vec<String>),
}

pub struct Driver3<'a> {
    api: &'a Fmi3Api,
    f: &'a Facts3,
    kind: Kind,
    log: Box<Log3>,
    c: I,
    m: Model,
    states: Vec<(fmi3FMUState, Model)>,
    blobs: Vec<(Vec<u8>, Model)>,
    cov: Coverage3,
    trace: Vec<String>,
}

fn starts(f: &Facts3) -> BTreeMap<u32, u64> {
    f.vars
        .iter()
        .filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input) && v.start.is_finite())
        .map(|v| (v.vr, value_bits(v, v.start)))
        .collect()
}

/// The bits the reference keeps of a value of `v`.
fn value_bits(v: &VarInfo, x: f64) -> u64 {
    match v.ty {
        VarType::Real => x.to_bits(),
        _ => (x as i64) as u64,
    }
}

const BAD_REALS: [f64; 5] =
    [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::from_bits(0x7ff0_0000_0000_0001)];

impl<'a> Driver3<'a> {
    pub fn new(api: &'a Fmi3Api, f: &'a Facts3, kind: Kind, logging_on: bool) -> Result<Driver3<'a>, String> {
        let log = Box::new(Log3 { categories: f.categories.clone(), ..Log3::default() });
        let env = &*log as *const Log3 as fmi3InstanceEnvironment;
        let on = logging_on as fmi3Boolean;
        let c = unsafe {
            match kind {
                Kind::ModelExchange => (api.instantiate_model_exchange)(
                    c"me".as_ptr(),
                    f.token.as_ptr(),
                    ptr::null(),
                    0,
                    on,
                    env,
                    Some(log3),
                ),
                Kind::CoSimulation => (api.instantiate_co_simulation)(
                    c"cs".as_ptr(),
                    f.token.as_ptr(),
                    ptr::null(),
                    0,
                    on,
                    0,
                    0,
                    ptr::null(),
                    0,
                    env,
                    Some(log3),
                    None,
                ),
            }
        };
        if c.is_null() {
            return Err(format!("fmi3Instantiate{kind:?} returned NULL"));
        }
        let m = Model { state: S3::Instantiated, time: 0.0, stop: None, values: Some(starts(f)), x: None };
        Ok(Driver3 {
            api,
            f,
            kind,
            log,
            c,
            m,
            states: Vec::new(),
            blobs: Vec::new(),
            cov: Coverage3::default(),
            trace: Vec::new(),
        })
    }

    fn mark(&self) -> usize {
        self.log.entries.lock().unwrap().len()
    }

    fn fail(&self, what: &str) -> String {
        let n = self.trace.len();
        let recent = self.trace[n.saturating_sub(8)..].join("\n  ");
        let log: Vec<String> = self.log.entries.lock().unwrap().iter().rev().take(3).map(|e| e.2.clone()).collect();
        format!("{what}\n  in state {:?}; the last calls:\n  {recent}\n  last messages: {log:?}", self.m.state)
    }

    /// Check a call's answer against `exp`; Ok(true) for fmi3OK.
    fn done(&mut self, f: F3, what: String, exp: &Exp, st: fmi3Status, mark: usize) -> Result<bool, String> {
        self.cov.in_state[ALL_S3.iter().position(|s| *s == self.m.state).unwrap()] += 1;
        self.trace.push(format!("{what} -> {st}"));
        if let Some(v) = self.log.violations.lock().unwrap().first() {
            return Err(self.fail(&format!("{what}: logger contract: {v}")));
        }
        let entries: Vec<(i32, String, String)> = self.log.entries.lock().unwrap()[mark..].to_vec();
        match exp {
            Exp::Ok => {
                if st != OK {
                    return Err(self.fail(&format!("{what}: expected fmi3OK, got {st}")));
                }
                if let Some(e) = entries.iter().find(|e| e.0 >= ERROR) {
                    return Err(self.fail(&format!("{what}: fmi3OK but logged an error: {}", e.2)));
                }
                self.cov.ok[f.index()] += 1;
                Ok(true)
            }
            Exp::Error(names) => {
                if st != ERROR {
                    return Err(self.fail(&format!("{what}: expected fmi3Error, got {st}")));
                }
                let Some(msg) = entries.iter().rev().find(|e| e.0 == ERROR).map(|e| e.2.clone()) else {
                    return Err(self.fail(&format!("{what}: fmi3Error without an error message")));
                };
                let fname = f.name();
                let named_fn = mentions(&msg, &fname)
                    || (f == F3::SerializeFMUState && mentions(&msg, "fmi3SerializedFMUStateSize"));
                if !named_fn {
                    return Err(self.fail(&format!("{what}: the message does not name {fname}: {msg:?}")));
                }
                if !names.is_empty() && !names.iter().any(|n| mentions(&msg, n)) {
                    return Err(self.fail(&format!("{what}: the message names none of {names:?}: {msg:?}")));
                }
                self.cov.error[f.index()] += 1;
                self.m.state = S3::Error;
                self.m.values = None;
                self.m.x = None;
                Ok(false)
            }
        }
    }

    fn state_exp(&self, f: F3) -> Option<Exp> {
        (!allowed(self.kind, self.m.state, f)).then(|| Exp::Error(Vec::new()))
    }

    /// One operation from proptest's words.
    pub fn op(&mut self, (sel, a, b, c): OpWords) -> Result<(), String> {
        let mut pk = Picker::new([a, b, c]);
        let r = sel % 100;
        let legal: Vec<F3> = ALL_F3
            .iter()
            .copied()
            .filter(|f| allowed(self.kind, self.m.state, *f) && self.f.has_variables_for(*f))
            .collect();
        let (f, good) = if self.m.state == S3::Error && r < 95 {
            // Recover: the ways on after fmi3Error.
            if !self.states.is_empty() && pk.pick(2) == 0 {
                (F3::SetFMUState, true)
            } else {
                (F3::Reset, true)
            }
        } else if r < 87 {
            (self.weighted(&legal, &mut pk), true)
        } else if r < 94 {
            (pk.one_of(&legal), false)
        } else {
            (pk.one_of(&ALL_F3), pk.pick(4) != 0)
        };
        self.call(f, good, &mut pk)
    }

    /// A legal function, weighted towards the normal path of the state.
    fn weighted(&self, legal: &[F3], pk: &mut Picker) -> F3 {
        let prefer: &[F3] = match (self.kind, self.m.state) {
            (_, S3::Instantiated) => &[F3::SetFloat64, F3::EnterInitializationMode, F3::EnterInitializationMode],
            (_, S3::InitializationMode) => &[F3::SetFloat64, F3::GetFloat64, F3::ExitInitializationMode],
            (Kind::CoSimulation, S3::StepMode) => {
                &[F3::DoStep, F3::DoStep, F3::DoStep, F3::SetFloat64, F3::GetFloat64, F3::GetFMUState, F3::Terminate]
            }
            (Kind::ModelExchange, S3::EventMode) => {
                &[F3::UpdateDiscreteStates, F3::EnterContinuousTimeMode, F3::EnterContinuousTimeMode, F3::Terminate]
            }
            (Kind::ModelExchange, S3::ContinuousTimeMode) => &[
                F3::GetContinuousStates,
                F3::GetContinuousStateDerivatives,
                F3::SetTime,
                F3::SetContinuousStates,
                F3::CompletedIntegratorStep,
                F3::SetFloat64,
                F3::EnterEventMode,
            ],
            (_, S3::Terminated) => &[F3::Reset, F3::GetFloat64],
            _ => &[],
        };
        if !prefer.is_empty() && pk.pick(3) != 0 {
            pk.one_of(prefer)
        } else {
            pk.one_of(legal)
        }
    }

    fn call(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        match f {
            F3::GetFloat64 | F3::GetInt32 | F3::GetInt64 | F3::GetBoolean => self.get_values(f, good, pk),
            F3::SetFloat64 | F3::SetInt32 | F3::SetInt64 | F3::SetBoolean => self.set_values(f, good, pk),
            F3::SetDebugLogging => self.debug_logging(good, pk),
            F3::EnterInitializationMode => self.enter_initialization(good, pk),
            F3::DoStep => self.do_step(good, pk),
            F3::GetFMUState | F3::SetFMUState | F3::FreeFMUState | F3::SerializeFMUState | F3::DeserializeFMUState => {
                self.fmu_state(f, good, pk)
            }
            F3::SetTime => self.set_time(good, pk),
            F3::SetContinuousStates => self.set_continuous_states(good, pk),
            F3::GetContinuousStateDerivatives
            | F3::GetEventIndicators
            | F3::GetContinuousStates
            | F3::GetNominalsOfContinuousStates => self.get_vector(f, good, pk),
            F3::GetNumberOfContinuousStates => self.get_number(),
            F3::CompletedIntegratorStep => self.completed_integrator_step(pk),
            F3::UpdateDiscreteStates => self.update_discrete_states(),
            _ => self.plain(f),
        }
    }

    /// The functions that take only the instance.
    fn plain(&mut self, f: F3) -> Result<(), String> {
        let a = self.api;
        let g = match f {
            F3::ExitInitializationMode => a.exit_initialization_mode,
            F3::EnterEventMode => a.enter_event_mode,
            F3::Terminate => a.terminate,
            F3::Reset => a.reset,
            F3::EnterConfigurationMode => a.enter_configuration_mode,
            F3::EnterStepMode => a.enter_step_mode,
            F3::EnterContinuousTimeMode => a.enter_continuous_time_mode,
            _ => unreachable!("{f:?}"),
        };
        let exp = self.state_exp(f).unwrap_or(Exp::Ok);
        let mark = self.mark();
        let st = unsafe { g(self.c) };
        if self.done(f, f.name(), &exp, st, mark)? {
            if let Some(s) = next_state(self.kind, f) {
                self.m.state = s;
            }
            match f {
                F3::Reset => {
                    self.m =
                        Model { state: S3::Instantiated, time: 0.0, stop: None, values: Some(starts(self.f)), x: None }
                }
                // The initial states follow from the parameters.
                F3::ExitInitializationMode => self.m.x = None,
                _ => {}
            }
        }
        Ok(())
    }

    fn vars_of(&self, f: F3) -> Vec<&'a VarInfo> {
        let fs: &'a Facts3 = self.f;
        fs.vars
            .iter()
            .filter(|v| match f {
                F3::GetFloat64 | F3::SetFloat64 => v.ty == VarType::Real,
                F3::GetInt32 | F3::SetInt32 => v.ty == VarType::Integer && v.items.is_none(),
                F3::GetInt64 | F3::SetInt64 => v.items.is_some(),
                _ => v.ty == VarType::Boolean,
            })
            .collect()
    }

    /// 1 to 3 distinct variables of `pool`.
    fn pick_vars(pool: &[&'a VarInfo], pk: &mut Picker) -> Vec<&'a VarInfo> {
        let n = 1 + pk.pick(3.min(pool.len()));
        let mut out: Vec<&VarInfo> = Vec::new();
        for _ in 0..n {
            let v = pk.one_of(pool);
            if !out.iter().any(|o| o.vr == v.vr) {
                out.push(v);
            }
        }
        out
    }

    fn good_value(v: &VarInfo, pk: &mut Picker) -> f64 {
        if let Some(items) = &v.items {
            return pk.one_of(items) as f64;
        }
        let (lo, hi) = v.good;
        if !(lo <= hi) {
            // No good range (an output, no start value): the set is refused anyway.
            return 0.0;
        }
        match v.ty {
            VarType::Boolean => pk.one_of(&[0.0, 1.0, 2.0, 255.0]),
            VarType::Integer => (lo.ceil() as i64 + pk.pick((hi.floor() - lo.ceil()) as usize + 1) as i64) as f64,
            _ if pk.rare(1, 8) => v.start.clamp(lo, hi),
            _ => (lo + pk.frac() * (hi - lo)).clamp(lo, hi),
        }
    }

    /// A value that fmi3Set must refuse for `v` (None: it has none).
    fn bad_value(v: &VarInfo, pk: &mut Picker) -> Option<f64> {
        match (v.ty, &v.items) {
            (VarType::Boolean, _) => None,
            (_, Some(items)) => Some((items.iter().max().unwrap() + 1 + pk.pick(3) as i32) as f64),
            (VarType::Integer, None) => {
                let mut xs = Vec::new();
                xs.extend(v.min.filter(|m| *m > i32::MIN as f64).map(|m| m - 1.0));
                xs.extend(v.max.filter(|m| *m < i32::MAX as f64).map(|m| m + 1.0));
                (!xs.is_empty()).then(|| pk.one_of(&xs))
            }
            _ => {
                let mut xs = BAD_REALS.to_vec();
                xs.extend(v.min.map(|m| m - 1.0 - m.abs() * 1e-3));
                xs.extend(v.max.map(|m| m + 1.0 + m.abs() * 1e-3));
                Some(pk.one_of(&xs))
            }
        }
    }

    fn values_call(&mut self, f: F3, vrs: &[u32], nv: usize, values: &[f64]) -> (fmi3Status, Vec<f64>) {
        let (a, c, n) = (self.api, self.c, vrs.len());
        let mut out = vec![0.0f64; nv.max(n) + 1];
        let st = unsafe {
            match f {
                F3::GetFloat64 => (a.get_float64)(c, vrs.as_ptr(), n, out.as_mut_ptr(), nv),
                F3::SetFloat64 => (a.set_float64)(c, vrs.as_ptr(), n, values.as_ptr(), nv),
                F3::GetInt32 | F3::SetInt32 => {
                    let mut b: Vec<i32> = values.iter().map(|x| *x as i32).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetInt32 {
                        (a.get_int32)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_int32)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
                F3::GetInt64 | F3::SetInt64 => {
                    let mut b: Vec<i64> = values.iter().map(|x| *x as i64).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetInt64 {
                        (a.get_int64)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_int64)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
                _ => {
                    let mut b: Vec<u8> = values.iter().map(|x| *x as u8).collect();
                    b.resize(out.len(), 0);
                    let st = if f == F3::GetBoolean {
                        (a.get_boolean)(c, vrs.as_ptr(), n, b.as_mut_ptr(), nv)
                    } else {
                        (a.set_boolean)(c, vrs.as_ptr(), n, b.as_ptr(), nv)
                    };
                    out = b.iter().map(|x| *x as f64).collect();
                    st
                }
            }
        };
        (st, out)
    }

    /// A wrong nValues for `n` value references.
    fn wrong_nv(n: usize, pk: &mut Picker) -> usize {
        if n > 1 && pk.pick(2) == 0 {
            n - 1
        } else if pk.pick(2) == 0 {
            n + 1
        } else {
            0
        }
    }

    fn get_values(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let pool = self.vars_of(f);
        if pool.is_empty() {
            return self.get_unknown(f, pk);
        }
        let vars = Self::pick_vars(&pool, pk);
        let mut vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let mut nv = vrs.len();
        let mut exp = self.state_exp(f);
        if !good {
            match pk.pick(3) {
                0 => {
                    let u = pk.one_of(&self.f.unknown_vrs);
                    let i = pk.pick(vrs.len());
                    vrs[i] = u;
                    exp.get_or_insert(Exp::Error(vec![u.to_string()]));
                }
                1 => {
                    nv = Self::wrong_nv(vrs.len(), pk);
                    exp.get_or_insert(Exp::Error(Vec::new()));
                }
                _ => {
                    // A variable of another type.
                    let other: Vec<&VarInfo> =
                        self.f.vars.iter().filter(|v| !pool.iter().any(|p| p.vr == v.vr)).collect();
                    if other.is_empty() {
                        nv += 1;
                        exp.get_or_insert(Exp::Error(Vec::new()));
                    } else {
                        let o = pk.one_of(&other);
                        let i = pk.pick(vrs.len());
                        vrs[i] = o.vr;
                        exp.get_or_insert(Exp::Error(vec![o.name.clone()]));
                    }
                }
            }
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let mark = self.mark();
        let (st, out) = self.values_call(f, &vrs, nv, &[]);
        let what = format!("{}({vrs:?}, nValues {nv})", f.name());
        if self.done(f, what.clone(), &exp, st, mark)? {
            for (i, v) in vars.iter().enumerate() {
                let x = out[i];
                if v.ty == VarType::Boolean && x != 0.0 && x != 1.0 {
                    return Err(self.fail(&format!("{what}: {} reads {x}, not a C bool", v.name)));
                }
                if !x.is_finite() {
                    return Err(self.fail(&format!("{what}: {} reads {x}", v.name)));
                }
                if let Some(known) = self.m.values.as_ref().and_then(|m| m.get(&v.vr)) {
                    if value_bits(v, x) != *known {
                        return Err(
                            self.fail(&format!("{what}: {} reads {x}, the reference holds bits {known:#x}", v.name))
                        );
                    }
                }
            }
        }
        Ok(())
    }

    /// A getter of a type the FMU has no variable of: any value reference is unknown.
    fn get_unknown(&mut self, f: F3, pk: &mut Picker) -> Result<(), String> {
        let u = pk.one_of(&self.f.unknown_vrs);
        let exp = self.state_exp(f).unwrap_or(Exp::Error(vec![u.to_string()]));
        let mark = self.mark();
        let (st, _) = self.values_call(f, &[u], 1, &[0.0]);
        self.done(f, format!("{}([{u}])", f.name()), &exp, st, mark).map(|_| ())
    }

    fn set_values(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let pool = self.vars_of(f);
        if pool.is_empty() {
            return self.get_unknown(f, pk);
        }
        let s = self.m.state;
        let settable_pool: Vec<&VarInfo> = pool.iter().copied().filter(|v| settable(v, s)).collect();
        let mut exp = self.state_exp(f);
        let vars =
            if settable_pool.is_empty() { Self::pick_vars(&pool, pk) } else { Self::pick_vars(&settable_pool, pk) };
        let mut vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let mut values: Vec<f64> = vars.iter().map(|v| Self::good_value(v, pk)).collect();
        let mut nv = vrs.len();
        if settable_pool.is_empty() && exp.is_none() {
            // Nothing of this type may be written now: a refusal naming the variable.
            exp = Some(Exp::Error(vars.iter().map(|v| v.name.clone()).collect()));
        }
        if !good && !settable_pool.is_empty() {
            match pk.pick(4) {
                0 => {
                    let u = pk.one_of(&self.f.unknown_vrs);
                    let i = pk.pick(vrs.len());
                    vrs[i] = u;
                    exp.get_or_insert(Exp::Error(vec![u.to_string()]));
                }
                1 => {
                    nv = Self::wrong_nv(vrs.len(), pk);
                    exp.get_or_insert(Exp::Error(Vec::new()));
                }
                2 => {
                    let i = pk.pick(vars.len());
                    match Self::bad_value(vars[i], pk) {
                        Some(x) => {
                            values[i] = x;
                            exp.get_or_insert(Exp::Error(vec![vars[i].name.clone()]));
                        }
                        None => {
                            nv += 1;
                            exp.get_or_insert(Exp::Error(Vec::new()));
                        }
                    }
                }
                _ => {
                    // A variable not settable in this state (e.g. an output).
                    let fixed: Vec<&VarInfo> = pool.iter().copied().filter(|v| !settable(v, s)).collect();
                    if fixed.is_empty() {
                        nv += 1;
                        exp.get_or_insert(Exp::Error(Vec::new()));
                    } else {
                        let o = pk.one_of(&fixed);
                        let i = pk.pick(vrs.len());
                        if !vrs.contains(&o.vr) {
                            vrs[i] = o.vr;
                        }
                        exp.get_or_insert(Exp::Error(vec![o.name.clone()]));
                    }
                }
            }
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let mark = self.mark();
        let (st, _) = self.values_call(f, &vrs, nv, &values);
        let what = format!("{}({vrs:?}, {values:?}, nValues {nv})", f.name());
        if self.done(f, what, &exp, st, mark)? {
            if let Some(m) = self.m.values.as_mut() {
                for (v, x) in vars.iter().zip(&values) {
                    let x = if v.ty == VarType::Boolean && *x != 0.0 { 1.0 } else { *x };
                    m.insert(v.vr, value_bits(v, x));
                }
            }
            if s == S3::InitializationMode {
                // Initial states follow from parameters.
                self.m.x = None;
            }
        }
        Ok(())
    }

    fn debug_logging(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let on = pk.pick(2) as fmi3Boolean;
        let n = pk.pick(3);
        let cats = &self.f.categories;
        let mut names: Vec<CString> =
            (0..n).map(|_| CString::new(cats[pk.pick(cats.len())].as_str()).unwrap()).collect();
        let mut exp = self.state_exp(F3::SetDebugLogging);
        if !good {
            names.push(CString::new("logNothingSuchDeclared").unwrap());
            exp.get_or_insert(Exp::Error(vec!["logNothingSuchDeclared".into()]));
        }
        let ptrs: Vec<fmi3String> = names.iter().map(|s| s.as_ptr()).collect();
        let exp = exp.unwrap_or(Exp::Ok);
        let mark = self.mark();
        let st = unsafe { (self.api.set_debug_logging)(self.c, on, ptrs.len(), ptrs.as_ptr()) };
        self.done(F3::SetDebugLogging, format!("fmi3SetDebugLogging({on}, {names:?})"), &exp, st, mark).map(|_| ())
    }

    fn enter_initialization(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let start = pk.one_of(&[0.0, 0.0, 1.5, -2.0]);
        let stop_defined = pk.pick(2) == 0;
        let stop = start + pk.one_of(&[1.0, 10.0, 100.0]);
        let tol_defined = pk.pick(3) == 0;
        let tol = pk.one_of(&[1e-4, 1e-6, 1e-8]);
        let (mut start_, mut stop_, mut tol_, mut stop_d, mut tol_d) = (start, stop, tol, stop_defined, tol_defined);
        let mut exp = self.state_exp(F3::EnterInitializationMode);
        if !good {
            match pk.pick(3) {
                0 => start_ = pk.one_of(&BAD_REALS),
                1 => {
                    stop_d = true;
                    stop_ = pk.one_of(&[start - 1.0, f64::NAN, f64::INFINITY]);
                }
                _ => {
                    tol_d = true;
                    tol_ = pk.one_of(&[0.0, -1e-6, f64::NAN]);
                }
            }
            exp.get_or_insert(Exp::Error(Vec::new()));
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let mark = self.mark();
        let st =
            unsafe { (self.api.enter_initialization_mode)(self.c, tol_d as u8, tol_, start_, stop_d as u8, stop_) };
        let what = format!("fmi3EnterInitializationMode(tol {tol_d} {tol_}, start {start_}, stop {stop_d} {stop_})");
        if self.done(F3::EnterInitializationMode, what, &exp, st, mark)? {
            self.m.state = S3::InitializationMode;
            self.m.time = start_;
            self.m.stop = stop_d.then_some(stop_);
        }
        Ok(())
    }

    fn do_step(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let t = self.m.time;
        let fits = |h: f64| self.f.max_step.is_none_or(|m| h <= m) && self.m.stop.is_none_or(|s| t + h <= s);
        let steps: Vec<f64> = self.f.good_steps.iter().copied().filter(|h| fits(*h)).collect();
        let mut exp = self.state_exp(F3::DoStep);
        let (mut tc, mut h) = (t, steps.first().copied().unwrap_or(0.01));
        if !steps.is_empty() {
            h = pk.one_of(&steps);
        } else if exp.is_none() {
            // At the stop time: any step passes it.
            exp = Some(Exp::Error(Vec::new()));
        }
        if !good {
            match pk.pick(3) {
                0 => h = pk.one_of(&[0.0, -0.01, f64::NAN, f64::INFINITY]),
                1 => tc = pk.one_of(&[t + 1.0, t - 0.5, f64::NAN]),
                _ => {
                    let over = [self.f.max_step.map(|m| m * 10.0), self.m.stop.map(|s| s - t + 0.5)];
                    h = over.iter().flatten().copied().next().unwrap_or(f64::NAN);
                }
            }
            exp.get_or_insert(Exp::Error(Vec::new()));
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let (mut ev, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let nsp = pk.pick(2) as u8;
        let mark = self.mark();
        let st = unsafe { (self.api.do_step)(self.c, tc, h, nsp, &mut ev, &mut term, &mut early, &mut last) };
        let what = format!("fmi3DoStep({tc}, {h})");
        if self.done(F3::DoStep, what.clone(), &exp, st, mark)? {
            let end = t + h;
            if ev != 0 || early != 0 || (last - end).abs() > 1e-9 * end.abs().max(1.0) {
                return Err(self.fail(&format!(
                    "{what}: eventHandlingNeeded {ev}, earlyReturn {early}, lastSuccessfulTime {last} (expected {end})"
                )));
            }
            self.m.time = last;
            if term == 1 {
                self.m.state = S3::StepDiscarded;
                self.cov.step_discarded += 1;
            } else if term != 0 {
                return Err(self.fail(&format!("{what}: terminateSimulation {term}")));
            }
        }
        Ok(())
    }

    fn set_time(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let mut t = self.m.time + if pk.pick(4) == 0 { 0.0 } else { pk.one_of(&self.f.me_steps) };
        let mut exp = self.state_exp(F3::SetTime);
        if !good {
            t = pk.one_of(&BAD_REALS);
            exp.get_or_insert(Exp::Error(Vec::new()));
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let mark = self.mark();
        let st = unsafe { (self.api.set_time)(self.c, t) };
        if self.done(F3::SetTime, format!("fmi3SetTime({t})"), &exp, st, mark)? {
            self.m.time = t;
        }
        Ok(())
    }

    fn set_continuous_states(&mut self, good: bool, pk: &mut Picker) -> Result<(), String> {
        let nx = self.f.nx();
        let Some(x0) = self.m.x.clone().filter(|_| allowed(self.kind, self.m.state, F3::SetContinuousStates)) else {
            // Not known (or not legal): read them first, or expect the refusal.
            if allowed(self.kind, self.m.state, F3::GetContinuousStates) {
                return self.get_vector(F3::GetContinuousStates, true, pk);
            }
            let exp = self.state_exp(F3::SetContinuousStates).unwrap_or(Exp::Ok);
            let x = vec![1.0; nx];
            let mark = self.mark();
            let st = unsafe { (self.api.set_continuous_states)(self.c, x.as_ptr(), nx) };
            return self
                .done(F3::SetContinuousStates, "fmi3SetContinuousStates(ones)".into(), &exp, st, mark)
                .map(|_| ());
        };
        // A small move of the known states (a step of the master's integrator).
        let mut x: Vec<f64> = x0.iter().map(|xi| xi + 1e-6 * pk.frac() * xi.abs().max(1e-3)).collect();
        let mut n = nx;
        let mut exp = None;
        if !good {
            if pk.pick(2) == 0 && nx > 0 {
                let i = pk.pick(nx);
                x[i] = pk.one_of(&BAD_REALS);
            } else {
                n = Self::wrong_nv(nx, pk);
            }
            exp = Some(Exp::Error(Vec::new()));
        }
        let exp = exp.unwrap_or(Exp::Ok);
        x.resize(nx + 1, 0.0);
        let mark = self.mark();
        let st = unsafe { (self.api.set_continuous_states)(self.c, x.as_ptr(), n) };
        x.truncate(nx);
        if self.done(F3::SetContinuousStates, format!("fmi3SetContinuousStates({x:?}, {n})"), &exp, st, mark)? {
            self.m.x = Some(x);
        }
        Ok(())
    }

    fn get_vector(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let want = if f == F3::GetEventIndicators { self.f.ni } else { self.f.nx() };
        let mut n = want;
        let mut exp = self.state_exp(f);
        if !good {
            n = Self::wrong_nv(want, pk).max(if want == 0 { 1 } else { 0 });
            if n == want {
                n += 1;
            }
            exp.get_or_insert(Exp::Error(Vec::new()));
        }
        let exp = exp.unwrap_or(Exp::Ok);
        let mut out = vec![f64::NAN; n.max(want) + 1];
        let (a, c) = (self.api, self.c);
        let g = match f {
            F3::GetContinuousStateDerivatives => a.get_continuous_state_derivatives,
            F3::GetEventIndicators => a.get_event_indicators,
            F3::GetContinuousStates => a.get_continuous_states,
            _ => a.get_nominals_of_continuous_states,
        };
        let mark = self.mark();
        let st = unsafe { g(c, out.as_mut_ptr(), n) };
        let what = format!("{}(n {n})", f.name());
        if self.done(f, what.clone(), &exp, st, mark)? {
            let out = &out[..want];
            if let Some(i) = out.iter().position(|v| !v.is_finite()) {
                return Err(self.fail(&format!("{what}: element {i} is {}", out[i])));
            }
            if f == F3::GetNominalsOfContinuousStates && out.iter().any(|v| *v <= 0.0) {
                return Err(self.fail(&format!("{what}: nominals {out:?} not positive")));
            }
            if f == F3::GetContinuousStates {
                if let Some(known) = &self.m.x {
                    if known.iter().zip(out).any(|(k, o)| k.to_bits() != o.to_bits()) {
                        return Err(self.fail(&format!("{what}: {out:?}, the reference holds {known:?}")));
                    }
                }
                self.m.x = Some(out.to_vec());
            }
        }
        Ok(())
    }

    fn get_number(&mut self) -> Result<(), String> {
        let f = F3::GetNumberOfContinuousStates;
        let exp = self.state_exp(f).unwrap_or(Exp::Ok);
        let (mut nx, mut ni) = (usize::MAX, usize::MAX);
        let mark = self.mark();
        let st = unsafe { (self.api.get_number_of_continuous_states)(self.c, &mut nx) };
        if self.done(f, "fmi3GetNumberOfContinuousStates".into(), &exp, st, mark)? {
            let st = unsafe { (self.api.get_number_of_event_indicators)(self.c, &mut ni) };
            if nx != self.f.nx() || ni != self.f.ni || st != OK {
                return Err(self.fail(&format!(
                    "fmi3GetNumberOf...: {nx} states, {ni} event indicators ({st}); the description: {}, {}",
                    self.f.nx(),
                    self.f.ni
                )));
            }
        }
        Ok(())
    }

    fn completed_integrator_step(&mut self, pk: &mut Picker) -> Result<(), String> {
        let f = F3::CompletedIntegratorStep;
        let exp = self.state_exp(f).unwrap_or(Exp::Ok);
        let (mut ev, mut term) = (7u8, 7u8);
        let mark = self.mark();
        let st = unsafe { (self.api.completed_integrator_step)(self.c, pk.pick(2) as u8, &mut ev, &mut term) };
        if self.done(f, f.name(), &exp, st, mark)? && (ev != 0 || term != 0) {
            return Err(self.fail(&format!("fmi3CompletedIntegratorStep: enterEventMode {ev}, terminate {term}")));
        }
        Ok(())
    }

    fn update_discrete_states(&mut self) -> Result<(), String> {
        let f = F3::UpdateDiscreteStates;
        let exp = self.state_exp(f).unwrap_or(Exp::Ok);
        let mut b = [7u8; 5];
        let mut next = f64::NAN;
        let mark = self.mark();
        let [b0, b1, b2, b3, b4] = &mut b;
        let st = unsafe { (self.api.update_discrete_states)(self.c, b0, b1, b2, b3, b4, &mut next) };
        // No discrete states, no time events, no termination request (with good values).
        if self.done(f, f.name(), &exp, st, mark)? && (b[0] != 0 || b[1] != 0 || b[2] != 0 || b[4] != 0) {
            return Err(self.fail(&format!("fmi3UpdateDiscreteStates: flags {b:?}")));
        }
        Ok(())
    }

    fn fmu_state(&mut self, f: F3, good: bool, pk: &mut Picker) -> Result<(), String> {
        let (a, c) = (self.api, self.c);
        let mark = self.mark();
        match f {
            F3::GetFMUState => {
                if self.states.len() >= 4 {
                    return self.fmu_state(F3::FreeFMUState, true, pk);
                }
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = unsafe { (a.get_fmu_state)(c, &mut s) };
                if self.done(f, f.name(), &Exp::Ok, st, mark)? {
                    if s.is_null() {
                        return Err(self.fail("fmi3GetFMUState: fmi3OK and NULL"));
                    }
                    self.states.push((s, self.m.clone()));
                }
            }
            F3::SetFMUState => {
                if self.states.is_empty() && good {
                    return self.fmu_state(F3::GetFMUState, true, pk);
                }
                let pick = (!self.states.is_empty() && good).then(|| pk.pick(self.states.len()));
                let s = pick.map_or(ptr::null_mut(), |i| self.states[i].0);
                let exp = if pick.is_some() { Exp::Ok } else { Exp::Error(Vec::new()) };
                let st = unsafe { (a.set_fmu_state)(c, s) };
                if self.done(f, format!("fmi3SetFMUState({pick:?})"), &exp, st, mark)? {
                    self.m = self.states[pick.unwrap()].1.clone();
                }
            }
            F3::FreeFMUState => {
                // Freeing NULL is a no-op (the standard: "If *FMUState is NULL, the call is ignored").
                let pick = (!self.states.is_empty() && pk.pick(4) != 0).then(|| pk.pick(self.states.len()));
                let mut s = pick.map_or(ptr::null_mut(), |i| self.states[i].0);
                let st = unsafe { (a.free_fmu_state)(c, &mut s) };
                if let Some(i) = pick {
                    self.states.remove(i);
                }
                if self.done(f, format!("fmi3FreeFMUState({pick:?})"), &Exp::Ok, st, mark)? && !s.is_null() {
                    return Err(self.fail("fmi3FreeFMUState: the pointer was not set to NULL"));
                }
            }
            F3::SerializeFMUState => {
                if self.states.is_empty() {
                    return self.fmu_state(F3::GetFMUState, true, pk);
                }
                let i = pk.pick(self.states.len());
                let (s, snapshot) = (self.states[i].0, self.states[i].1.clone());
                let mut size = 0usize;
                let st = unsafe { (a.serialized_fmu_state_size)(c, s, &mut size) };
                if !self.done(f, "fmi3SerializedFMUStateSize".into(), &Exp::Ok, st, mark)? {
                    return Ok(());
                }
                let short = !good && size > 0;
                let mut bytes = vec![0u8; size];
                let exp = if short { Exp::Error(Vec::new()) } else { Exp::Ok };
                let mark = self.mark();
                let st = unsafe { (a.serialize_fmu_state)(c, s, bytes.as_mut_ptr(), size - short as usize) };
                if self.done(f, format!("fmi3SerializeFMUState({i}, {size})"), &exp, st, mark)? {
                    if self.blobs.len() >= 3 {
                        self.blobs.remove(0);
                    }
                    self.blobs.push((bytes, snapshot));
                }
            }
            _ => {
                if self.blobs.is_empty() {
                    return self.fmu_state(F3::SerializeFMUState, true, pk);
                }
                if self.states.len() >= 4 {
                    return self.fmu_state(F3::FreeFMUState, true, pk);
                }
                let i = pk.pick(self.blobs.len());
                let mut bytes = self.blobs[i].0.clone();
                let snapshot = self.blobs[i].1.clone();
                let mut exp = Exp::Ok;
                if !good && !bytes.is_empty() {
                    if pk.pick(2) == 0 {
                        bytes.truncate(pk.pick(bytes.len()));
                    } else {
                        let at = pk.pick(bytes.len());
                        bytes[at] ^= 1 << pk.pick(8);
                    }
                    exp = Exp::Error(Vec::new());
                }
                let mut s: fmi3FMUState = ptr::null_mut();
                let st = unsafe { (a.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut s) };
                if self.done(f, format!("fmi3DeserializeFMUState({i}, {} bytes)", bytes.len()), &exp, st, mark)? {
                    if s.is_null() {
                        return Err(self.fail("fmi3DeserializeFMUState: fmi3OK and NULL"));
                    }
                    self.states.push((s, snapshot));
                } else if !s.is_null() {
                    return Err(self.fail("fmi3DeserializeFMUState: fmi3Error and an FMU state"));
                }
            }
        }
        Ok(())
    }

    /// Free every FMU state and the instance.
    pub fn finish(mut self) -> Result<Coverage3, String> {
        for (mut s, _) in std::mem::take(&mut self.states) {
            let st = unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
            if st != OK {
                return Err(self.fail(&format!("fmi3FreeFMUState at the end: {st}")));
            }
        }
        unsafe { (self.api.free_instance)(self.c) };
        self.c = ptr::null_mut();
        self.cov.sequences = 1;
        Ok(self.cov)
    }
}

impl Drop for Driver3<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            for (mut s, _) in std::mem::take(&mut self.states) {
                unsafe { (self.api.free_fmu_state)(self.c, &mut s) };
            }
            unsafe { (self.api.free_instance)(self.c) };
        }
    }
}

/// One sequence: instantiate, the operations, free; then no allocation of
/// this thread may be left (needs [`crate::harness::CountingAlloc`]).
pub fn run_sequence3(
    api: &Fmi3Api,
    f: &Facts3,
    kind: Kind,
    logging: bool,
    ops: &[OpWords],
) -> Result<Coverage3, String> {
    let before = thread_live();
    let cov = {
        let mut d = Driver3::new(api, f, kind, logging)?;
        for op in ops {
            d.op(*op)?;
        }
        d.finish()?
    };
    let after = thread_live();
    if after != before {
        return Err(format!("{} blocks ({} bytes) left after the sequence", after.0 - before.0, after.1 - before.1));
    }
    Ok(cov)
}

/// `cases` random sequences of `len` operations on instances of `kind`.
/// FMI_HARDENING_COUNT_FAILURES: run every case without shrinking and count
/// the failing ones (to measure how quickly a planted bug is caught).
pub fn random_call_sequences3(
    name: &str,
    api: &Fmi3Api,
    f: &Facts3,
    kind: Kind,
    cases: u32,
    len: std::ops::RangeInclusive<usize>,
) {
    assert!(counting_installed(), "{name}: install CountingAlloc as #[global_allocator]");
    let caps = match kind {
        Kind::CoSimulation => f.co_simulation.as_ref(),
        Kind::ModelExchange => f.model_exchange.as_ref(),
    };
    let caps = caps.unwrap_or_else(|| panic!("{name}: the description has no {kind:?} element"));
    assert!(caps.can_get_and_set_fmu_state && caps.can_serialize_fmu_state && !caps.has_event_mode, "{name}: {caps:?}");
    // Warm-up: lazily allocated statics of the FMU and std are not leaks.
    let _ = run_sequence3(api, f, kind, true, &[(0, 0, 0, 0); 8]);
    let strategy = proptest::collection::vec((any::<u16>(), any::<u64>(), any::<u64>(), any::<u64>()), len);
    let total = Mutex::new(Coverage3::default());
    let config =
        proptest::test_runner::contextualize_config(Config { cases, failure_persistence: None, ..Config::default() });
    let mut runner = TestRunner::new(config);
    let logging = |ops: &[OpWords]| ops.first().is_some_and(|o| o.1 % 2 == 0);
    if std::env::var_os("FMI_HARDENING_COUNT_FAILURES").is_some() {
        let (mut failed, mut first) = (0u32, None);
        let cases = runner.config().cases;
        for i in 0..cases {
            let tree = proptest::strategy::Strategy::new_tree(&strategy, &mut runner).unwrap();
            let ops = proptest::strategy::ValueTree::current(&tree);
            if let Err(e) = run_sequence3(api, f, kind, logging(&ops), &ops) {
                failed += 1;
                first.get_or_insert((i, e));
            }
        }
        if let Some((i, e)) = first {
            panic!("{name}: {failed} of {cases} cases failed; the first (case {i}): {e}");
        }
        eprintln!("{name}: 0 of {cases} cases failed");
        return;
    }
    let result = runner.run(&strategy, |ops| {
        let cov = run_sequence3(api, f, kind, logging(&ops), &ops).map_err(TestCaseError::fail)?;
        total.lock().unwrap().merge(&cov);
        Ok(())
    });
    match result {
        Ok(()) => {
            let total = total.lock().unwrap();
            eprintln!("{}", total.report(name));
            total.assert_meaningful(kind, f);
        }
        Err(TestError::Fail(why, ops)) => panic!("{name}: {why}\nminimal failing input ({} ops): {ops:?}", ops.len()),
        Err(e) => panic!("{name}: {e}"),
    }
}

// ===========================================================================
// Memory
// ===========================================================================

/// One FMI 3.0 co-simulation lifecycle: instantiate, initialize, 20 steps
/// with an FMU state taken, serialized, deserialized and restored, terminate,
/// reset, free. Every call must answer fmi3OK.
pub fn lifecycle3(api: &Fmi3Api, f: &Facts3, i: usize) -> Result<(), String> {
    let d = Driver3::new(api, f, Kind::CoSimulation, i.is_multiple_of(2))?;
    let c = d.c;
    let ok = |st: fmi3Status, what: &str| {
        if st == OK {
            Ok(())
        } else {
            Err(format!("{what}: status {st}: {:?}", d.log.entries.lock().unwrap().last()))
        }
    };
    let inputs: Vec<&VarInfo> = f
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real && v.good.0 <= v.good.1)
        .collect();
    let vrs: Vec<u32> = inputs.iter().map(|v| v.vr).collect();
    let outputs: Vec<u32> =
        f.vars.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real).map(|v| v.vr).collect();
    let input_values = |k: usize| -> Vec<f64> {
        let w = ((i * 31 + k * 7) % 101) as f64 / 100.0;
        inputs.iter().map(|v| v.good.0 + w * (v.good.1 - v.good.0)).collect()
    };
    let mut y = vec![0.0; outputs.len()];
    let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    let mut s: fmi3FMUState = ptr::null_mut();
    unsafe {
        ok((api.set_float64)(c, vrs.as_ptr(), vrs.len(), input_values(0).as_ptr(), vrs.len()), "fmi3SetFloat64")?;
        ok((api.enter_initialization_mode)(c, 0, 0.0, 0.0, 0, 0.0), "fmi3EnterInitializationMode")?;
        ok((api.exit_initialization_mode)(c), "fmi3ExitInitializationMode")?;
        for k in 0..20 {
            let u = input_values(k);
            ok((api.set_float64)(c, vrs.as_ptr(), vrs.len(), u.as_ptr(), vrs.len()), "fmi3SetFloat64")?;
            let t = k as f64 * 0.01;
            ok((api.do_step)(c, t, 0.01, 1, &mut ev, &mut term, &mut early, &mut last), "fmi3DoStep")?;
            ok((api.get_float64)(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr(), y.len()), "fmi3GetFloat64")?;
            if k == 5 {
                ok((api.get_fmu_state)(c, &mut s), "fmi3GetFMUState")?;
                let mut size = 0;
                ok((api.serialized_fmu_state_size)(c, s, &mut size), "fmi3SerializedFMUStateSize")?;
                let mut bytes = vec![0u8; size];
                ok((api.serialize_fmu_state)(c, s, bytes.as_mut_ptr(), size), "fmi3SerializeFMUState")?;
                let mut s2: fmi3FMUState = ptr::null_mut();
                ok((api.deserialize_fmu_state)(c, bytes.as_ptr(), size, &mut s2), "fmi3DeserializeFMUState")?;
                ok((api.free_fmu_state)(c, &mut s2), "fmi3FreeFMUState")?;
            }
        }
        ok((api.set_fmu_state)(c, s), "fmi3SetFMUState")?;
        ok((api.free_fmu_state)(c, &mut s), "fmi3FreeFMUState")?;
        ok((api.terminate)(c), "fmi3Terminate")?;
        ok((api.reset)(c), "fmi3Reset")?;
    }
    d.finish().map(|_| ())
}

/// `cycles` lifecycles (10,000 unless FMU_HARDENING_CYCLES says otherwise):
/// after a warm-up of a tenth of them, this thread's live allocations must be
/// back at their value after every batch of that size, and the resident set
/// may grow by less than `max_rss_growth` bytes (skipped with FMU_HARDENING_SKIP_RSS).
pub fn memory_test3(api: &Fmi3Api, f: &Facts3, max_rss_growth: usize) {
    assert!(counting_installed(), "install CountingAlloc as the global allocator of this test binary");
    let cycles = crate::harness::cycles_from_env(10_000).max(20);
    let batch = cycles / 10;
    let mut i = 0;
    let run = |i: &mut usize| {
        lifecycle3(api, f, *i).unwrap_or_else(|e| panic!("{}: cycle {i}: {e}", f.model));
        *i += 1;
    };
    for _ in 0..batch {
        run(&mut i);
    }
    let base = thread_live();
    let rss0 = rss_bytes();
    while i < cycles {
        for _ in 0..batch.min(cycles - i) {
            run(&mut i);
        }
        let now = thread_live();
        assert_eq!(
            now,
            base,
            "{}: after {i} cycles {} blocks more are live than after the warm-up",
            f.model,
            now.0 - base.0
        );
    }
    let rss1 = rss_bytes();
    let growth = rss1.saturating_sub(rss0);
    eprintln!(
        "{}: {cycles} FMI 3.0 cycles; RSS {rss0} -> {rss1} bytes (+{growth}); live blocks constant at {base:?}",
        f.model
    );
    if std::env::var_os("FMU_HARDENING_SKIP_RSS").is_none() {
        assert!(growth < max_rss_growth, "{}: RSS grew by {growth} bytes", f.model);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_the_standard_on_key_cells() {
        use S3::*;
        let (me, cs) = (Kind::ModelExchange, Kind::CoSimulation);
        assert!(allowed(cs, StepMode, F3::DoStep) && !allowed(cs, InitializationMode, F3::DoStep));
        assert!(!allowed(me, StepMode, F3::DoStep));
        assert!(allowed(me, ContinuousTimeMode, F3::EnterEventMode) && !allowed(me, EventMode, F3::EnterEventMode));
        assert!(!allowed(cs, StepMode, F3::EnterEventMode) && !allowed(cs, StepMode, F3::EnterStepMode));
        assert!(!allowed(cs, InitializationMode, F3::Terminate) && allowed(cs, StepDiscarded, F3::Terminate));
        assert!(
            allowed(me, Error, F3::Reset) && allowed(me, Error, F3::SetFMUState) && !allowed(me, Error, F3::SetFloat64)
        );
        assert!(ALL_S3.iter().all(|s| !allowed(me, *s, F3::EnterConfigurationMode)));
        assert_eq!(next_state(cs, F3::ExitInitializationMode), Some(StepMode));
        assert_eq!(next_state(me, F3::ExitInitializationMode), Some(EventMode));
        assert_eq!(F3::DeserializeFMUState.name(), "fmi3DeserializeFMUState");
    }
}
