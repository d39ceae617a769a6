//! What a driver knows about one FMU ([`Profile`], read from the shipped
//! modelDescription.xml of either version, plus the test's good ranges),
//! and the value generation every driver shares: the quality of a value
//! (good, wild, bad), good, wild and bad values of a variable, and the bits
//! a value reads back as ([`value_bits`]).

use crate::description::{
    Causality, CoSimulationCaps, Description, FmiVersion, Initial, ModelExchangeCaps, VarType, Variability,
};
use crate::expect::Quality;
use crate::reference::VarFacts;
use crate::runner::Picker;
use fmi_export::{describe, FmuModel};
use std::ffi::CString;
use std::sync::Mutex;

/// One variable of the modelDescription.xml, with the range of "good"
/// values: values for which every later call must succeed. (Values in the
/// declared range but outside the good one are *wild*: the set must
/// succeed, a model's own failure afterwards is accepted.)
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// An Enumeration's item values.
    pub items: Option<Vec<i32>>,
    /// The start value (NaN where the description gives none).
    pub start: f64,
    pub good: (f64, f64),
}

impl VarInfo {
    /// Whether a driver knows the value of this variable: parameters and
    /// inputs read back as set (or as their start value); a state, an
    /// output or a local changes with the model.
    pub fn keeps_its_value(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input) && self.ty != VarType::String
    }
}

impl VarFacts for VarInfo {
    fn causality(&self) -> Causality {
        self.causality
    }
    fn variability(&self) -> Variability {
        self.variability
    }
    fn initial(&self) -> Option<Initial> {
        self.initial
    }
}

/// What a driver knows about one FMU: its modelDescription.xml (FMI 2.0 or
/// FMI 3.0), and what the test adds (good ranges, good steps, the longest
/// step it accepts).
#[derive(Debug, Clone)]
pub struct Profile {
    /// The version of the description (and so of the C API the driver calls).
    pub version: FmiVersion,
    /// The modelIdentifier of `<CoSimulation>` (else of `<ModelExchange>`, else the modelName).
    pub model: String,
    /// The GUID (FMI 3.0: the instantiationToken).
    pub guid: CString,
    pub vars: Vec<VarInfo>,
    /// Value references that are not in the description.
    pub unknown_vrs: Vec<u32>,
    /// Step sizes (s) for which a step from a good state must succeed.
    pub good_steps: Vec<f64>,
    /// Steps longer than this (s) must be refused with fmi2Error; None:
    /// steps of [`HUGE_STEP`] and more may go either way.
    pub max_step: Option<f64>,
    /// The declared log categories.
    pub categories: Vec<String>,
    /// The `<CoSimulation>` capabilities (None: no co-simulation interface).
    pub caps: Option<CoSimulationCaps>,
    /// Whether the description has a `<ModelExchange>` element.
    pub has_model_exchange: bool,
    /// The Model Exchange facts (None without `<ModelExchange>`).
    pub me: Option<MeFacts>,
}

/// What a Model Exchange driver knows from the description.
#[derive(Debug, Clone)]
pub struct MeFacts {
    pub caps: ModelExchangeCaps,
    /// numberOfEventIndicators.
    pub ni: usize,
    /// The continuous states: value references of the states and of their
    /// derivatives, in the order of `<Derivatives>`.
    pub state_vrs: Vec<u32>,
    pub derivative_vrs: Vec<u32>,
    /// The state names, in that order.
    pub state_names: Vec<String>,
    /// States (indices into `state_vrs`) at or below 0 of which the model's
    /// equations are undefined: fmi2GetDerivatives must return fmi2Error
    /// naming the state there, and only there (set by the test from the
    /// model's documentation, [`Profile::derivatives_need_positive`]).
    pub positive: Vec<usize>,
    /// The step sizes (s) of the driver's Euler integrator.
    pub steps: Vec<f64>,
    /// The start times of fmi2SetupExperiment the driver uses.
    pub start_times: Vec<f64>,
}

impl MeFacts {
    pub fn nx(&self) -> usize {
        self.state_vrs.len()
    }
}

impl Profile {
    /// From the text of a modelDescription.xml (FMI 2.0 or 3.0). Good values
    /// default to the start value +-1 % (+-1e-3 for a start value of 0),
    /// within the declared range; integers (and enumerations) +-2; both
    /// Booleans.
    pub fn from_description(xml: &str) -> Result<Profile, String> {
        let d = Description::parse(xml)?;
        let vars: Vec<VarInfo> = d
            .variables
            .iter()
            .map(|v| {
                let start = v.start.unwrap_or(f64::NAN);
                let good = match v.ty {
                    VarType::Boolean => (0.0, 1.0),
                    _ if !start.is_finite() => (f64::NAN, f64::NAN),
                    ty => {
                        let d = match ty {
                            VarType::Integer => 2.0,
                            _ if start == 0.0 => 1e-3,
                            _ => start.abs() * 1e-2,
                        };
                        (
                            (start - d).max(v.min.unwrap_or(f64::NEG_INFINITY)),
                            (start + d).min(v.max.unwrap_or(f64::INFINITY)),
                        )
                    }
                };
                VarInfo {
                    name: v.name.clone(),
                    vr: v.value_reference,
                    ty: v.ty,
                    causality: v.causality,
                    variability: v.variability,
                    initial: v.initial,
                    min: v.min,
                    max: v.max,
                    items: v.items.clone(),
                    start,
                    good,
                }
            })
            .collect();
        let me = d.model_exchange.clone().map(|caps| {
            let cs = d.continuous_states();
            MeFacts {
                caps,
                ni: d.number_of_event_indicators,
                state_vrs: cs.iter().map(|&(s, _)| d.variables[s].value_reference).collect(),
                derivative_vrs: cs.iter().map(|&(_, k)| d.variables[k].value_reference).collect(),
                state_names: cs.iter().map(|&(s, _)| d.variables[s].name.clone()).collect(),
                positive: Vec::new(),
                steps: match d.version {
                    FmiVersion::V2 => vec![1e-3, 2e-3, 5e-3, 0.01, 0.02],
                    FmiVersion::V3 => vec![1e-3, 2e-3, 5e-3, 0.01],
                },
                start_times: vec![0.0, 0.0, 1.5, -2.0],
            }
        });
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let mut unknown_vrs: Vec<u32> = (0..=max + 2).filter(|vr| !vars.iter().any(|v| v.vr == *vr)).collect();
        unknown_vrs.extend([max + 1000, u32::MAX / 2, u32::MAX - 1, u32::MAX]);
        Ok(Profile {
            version: d.version,
            model: d
                .co_simulation
                .as_ref()
                .map(|c| c.model_identifier.clone())
                .or(d.model_exchange.as_ref().map(|m| m.model_identifier.clone()))
                .unwrap_or(d.model_name.clone()),
            guid: CString::new(d.guid.clone()).map_err(|_| "a GUID with NUL".to_string())?,
            vars,
            unknown_vrs,
            good_steps: vec![1e-3, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0],
            max_step: None,
            categories: d.log_categories.clone(),
            caps: d.co_simulation.clone(),
            has_model_exchange: d.model_exchange.is_some(),
            me,
        })
    }

    /// The FMI 2.0 description the FMU ships: the modelDescription.xml of
    /// `fmi_export::describe::describe::<M>` (what the FMU binary's
    /// `fmu_export_describe` writes and `cargo fmu` packs), read back as
    /// text. Built once per process, model and version.
    pub fn shipped<M: FmuModel>() -> Profile {
        Self::shipped_as::<M>(FmiVersion::V2)
    }

    /// The FMI 3.0 description the FMU ships.
    pub fn shipped_fmi3<M: FmuModel>() -> Profile {
        Self::shipped_as::<M>(FmiVersion::V3)
    }

    fn shipped_as<M: FmuModel>(version: FmiVersion) -> Profile {
        static CACHE: Mutex<Vec<(&'static str, FmiVersion, Profile)>> = Mutex::new(Vec::new());
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        let id = M::MODEL_IDENTIFIER;
        if let Some((_, _, p)) = cache.iter().find(|(m, v, _)| *m == id && *v == version) {
            return p.clone();
        }
        let which = match version {
            FmiVersion::V2 => describe::FmiVersion::V2,
            FmiVersion::V3 => describe::FmiVersion::V3,
        };
        let files = describe::describe::<M>(which).unwrap_or_else(|e| panic!("{id}: {e}"));
        let xml = files.file("modelDescription.xml").unwrap_or_else(|| panic!("{id}: no modelDescription.xml"));
        let p = Profile::from_description(xml).unwrap_or_else(|e| panic!("{id} ({version:?}): {e}"));
        assert_eq!(p.version, version, "{id}: the description of the wrong version");
        cache.push((id, version, p.clone()));
        p
    }

    /// From the FMI 2.0 modelDescription.xml text of `M` (`M::info().xml`;
    /// only the text, none of the tables it was generated from). The hardening tests use [`Profile::shipped`],
    /// the file the FMU archive holds.
    pub fn of<M: FmuModel>() -> Profile {
        Profile::from_description(&M::info().xml).unwrap_or_else(|e| panic!("{}: {e}", M::MODEL_IDENTIFIER))
    }

    /// Override the good range of the variable `name` (inputs, mostly).
    pub fn good(mut self, name: &str, lo: f64, hi: f64) -> Profile {
        let v = self
            .vars
            .iter_mut()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.model));
        v.good = (lo, hi);
        self
    }

    /// The model's equations are undefined where the continuous state `name`
    /// is at or below 0 (its documentation says so): fmi2GetDerivatives must
    /// fail there, naming it, and succeed everywhere else.
    pub fn derivatives_need_positive(mut self, name: &str) -> Profile {
        let model = self.model.clone();
        let me = self.me.as_mut().unwrap_or_else(|| panic!("{model}: no <ModelExchange>"));
        let i = me.state_names.iter().position(|n| n == name).unwrap_or_else(|| panic!("{model}: no state {name}"));
        me.positive.push(i);
        self
    }

    /// The step sizes of the Model Exchange driver's Euler integrator.
    pub fn me_steps(mut self, steps: &[f64]) -> Profile {
        self.me.as_mut().expect("a <ModelExchange>").steps = steps.to_vec();
        self
    }

    /// The start times of the Model Exchange driver's experiments.
    pub fn me_start_times(mut self, starts: &[f64]) -> Profile {
        self.me.as_mut().expect("a <ModelExchange>").start_times = starts.to_vec();
        self
    }

    /// Steps longer than `h` must be refused with fmi2Error (the model's
    /// documented bound).
    pub fn max_step(mut self, h: f64) -> Profile {
        self.max_step = Some(h);
        self
    }

    pub fn var(&self, vr: u32) -> Option<&VarInfo> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    pub fn index_of(&self, vr: u32) -> Option<usize> {
        self.vars.iter().position(|v| v.vr == vr)
    }

    pub fn by_name(&self, name: &str) -> &VarInfo {
        self.vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{}: no variable {name}", self.model))
    }

    pub fn vrs_of(&self, ty: VarType) -> Vec<u32> {
        self.vars.iter().filter(|v| v.ty == ty).map(|v| v.vr).collect()
    }

    /// The start times of the drivers' experiments (those of
    /// [`Profile::me_start_times`], or 0, 0, 1.5 and -2 s).
    pub fn start_times(&self) -> &[f64] {
        self.me.as_ref().map_or(&[0.0, 0.0, 1.5, -2.0], |m| &m.start_times)
    }

    /// Step sizes (s) for which a communication step from a good state must succeed.
    pub fn good_steps(mut self, steps: &[f64]) -> Profile {
        self.good_steps = steps.to_vec();
        self
    }

    /// The bits each variable reads back as before anything is set, by
    /// index into `vars` ([`value_bits`] of the start value of those that
    /// keep their value; None for the others and where no start is given).
    pub fn start_bits(&self) -> Vec<Option<u64>> {
        self.vars
            .iter()
            .map(|v| (v.keeps_its_value() && v.start.is_finite()).then(|| value_bits(v.ty, v.start)))
            .collect()
    }

    /// The number of continuous states (0 without `<ModelExchange>`).
    pub fn nx(&self) -> usize {
        self.me.as_ref().map_or(0, MeFacts::nx)
    }

    /// The number of event indicators (0 without `<ModelExchange>`).
    pub fn ni(&self) -> usize {
        self.me.as_ref().map_or(0, |m| m.ni)
    }

    pub fn outputs(&self) -> Vec<u32> {
        self.vars.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real).map(|v| v.vr).collect()
    }
}

pub fn real_quality(v: &VarInfo, x: f64) -> Quality {
    if !x.is_finite() || v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        Quality::Bad
    } else if x >= v.good.0 && x <= v.good.1 {
        Quality::Good
    } else {
        Quality::Wild
    }
}

/// An Integer (or Enumeration: only its items are admissible).
pub fn integer_quality(v: &VarInfo, x: i32) -> Quality {
    if v.items.as_ref().is_some_and(|items| !items.contains(&x)) {
        return Quality::Bad;
    }
    real_quality(v, x as f64)
}

/// Every fmi2Boolean is admissible (`Policy::NONZERO_IS_TRUE`).
pub fn boolean_quality(_: i32) -> Quality {
    Quality::Good
}

/// Steps at least this long may be refused (or computed) by an FMU whose
/// profile sets no [`Profile::max_step`].
pub const HUGE_STEP: f64 = 1e8;

/// A value in the good range of `v` that varies with (a, b) deterministically.
pub fn good_value(v: &VarInfo, a: usize, b: usize) -> f64 {
    let frac = ((a as u64).wrapping_mul(7919).wrapping_add((b as u64).wrapping_mul(104_729)) % 1000) as f64 / 999.0;
    v.good.0 + frac * (v.good.1 - v.good.0)
}

/// The bits a value of type `ty` reads back as, in every version: a Real's
/// f64 bits, an Integer (Int32, Enumeration) as its two's complement i64, a
/// Boolean as 0 or 1 (any non-zero value is true).
pub fn value_bits(ty: VarType, x: f64) -> u64 {
    match ty {
        VarType::Real => x.to_bits(),
        VarType::Integer => x as i64 as u64,
        VarType::Boolean => (x != 0.0) as u64,
        VarType::String => 0,
    }
}

/// Admissible but extreme Reals (wild unless a range excludes them).
pub const WILD_REALS: [f64; 12] =
    [0.0, -0.0, 1.0, -1.0, 1e6, -1e6, 1e300, -1e300, 5e-324, f64::MAX, f64::MIN, f64::MIN_POSITIVE];

/// Reals no set may accept: NaNs (quiet, negative, signalling), infinities,
/// and just outside the range of `v`.
pub fn bad_reals(v: Option<&VarInfo>) -> Vec<f64> {
    let mut xs = vec![f64::NAN, -f64::NAN, f64::from_bits(0x7ff0_0000_0000_0001), f64::INFINITY, f64::NEG_INFINITY];
    if let Some(v) = v {
        xs.extend(v.min.map(|m| m - 1.0 - m.abs() * 1e-3));
        xs.extend(v.max.map(|m| m + 1.0 + m.abs() * 1e-3));
    }
    xs
}

/// A good Real of `v` (now and then its start value).
pub fn good_real(p: &mut Picker, v: &VarInfo) -> f64 {
    let (lo, hi) = v.good;
    if !(lo <= hi) {
        // No good range (an output): any value; the set is refused anyway.
        return 0.0;
    }
    if p.rare(1, 8) {
        return v.start.clamp(lo, hi);
    }
    (lo + p.frac() * (hi - lo)).clamp(lo, hi)
}

/// A good Integer of `v` (an Enumeration: one of its items in the good range).
pub fn good_integer(p: &mut Picker, v: &VarInfo) -> i32 {
    let goods: Vec<i32> = match &v.items {
        Some(items) => items.iter().copied().filter(|x| (v.good.0..=v.good.1).contains(&(*x as f64))).collect(),
        None if v.good.0 <= v.good.1 => (v.good.0.ceil() as i32..=v.good.1.floor() as i32).collect(),
        None => Vec::new(),
    };
    if goods.is_empty() {
        if v.start.is_finite() {
            v.start as i32
        } else {
            0
        }
    } else {
        p.one_of(&goods)
    }
}

/// Integers outside the range or items of `v` (empty: it has none).
pub fn bad_integers(v: &VarInfo) -> Vec<i32> {
    let mut xs: Vec<i64> = Vec::new();
    xs.extend(v.min.map(|m| m as i64 - 1));
    xs.extend(v.max.map(|m| m as i64 + 1));
    if let Some(items) = &v.items {
        xs.extend(
            (v.min.unwrap_or(0.0) as i64..=v.max.unwrap_or(0.0) as i64).filter(|x| !items.contains(&(*x as i32))),
        );
    }
    xs.into_iter().filter(|x| i32::try_from(*x).is_ok()).map(|x| x as i32).collect()
}

/// Values for a typed set call.
pub enum Values {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<i32>),
    String(Vec<CString>),
}

pub fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}
