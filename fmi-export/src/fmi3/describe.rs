//! The FMI 3.0 modelDescription.xml (fmi3ModelDescription.xsd), written from
//! the same variable table as the FMI 2.0 one by a small string writer with
//! XML escaping. What differs from FMI 2.0: typed variable elements
//! (`<Float64>`, `<Int32>`, `<Boolean>`, `<Enumeration>`) instead of
//! `<ScalarVariable>`; `instantiationToken` for the GUID; ModelStructure
//! entries (`<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`)
//! refer to value references, not indices; `derivative` names the state's
//! value reference; the one independent variable `time` is declared
//! (added where the table has none, with the event indicators' variables:
//! [`Extras`]); `<EnumerationType>` in TypeDefinitions.

use crate::core::logging::CATEGORIES;
use crate::core::model::{CoSimulation, FmuModel};
use crate::core::table::enumeration_types;
use crate::core::units;
use crate::core::variables::{Access, Causality, Initial, Variability, Variable};
use model_description::float;
use std::collections::BTreeSet;
use std::fmt::Write;

/// The variables an FMI 3.0 description needs beyond the table: the one
/// independent variable `time` (FMI 3.0 requires exactly one) where the
/// table declares none, and one Float64 per event indicator (FMI 3.0
/// ModelStructure/EventIndicator refers to a variable). fmi3GetFloat64
/// reads them from the instance (its time, `event_indicators`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Extras {
    /// The value reference of the added `time`: 0 where the table leaves it
    /// free (as in the Reference FMUs), else one above the table's largest.
    /// `None` when the table has its own independent variable.
    pub time: Option<u32>,
    /// The value references of the event indicators' variables, after the table's (and `time`'s).
    pub indicators: Vec<u32>,
}

pub fn extras<M: FmuModel>(vars: &[Variable<M>]) -> Extras {
    let mut next = vars.iter().map(|v| v.value_reference + 1).max().unwrap_or(0);
    let time = if vars.iter().any(|v| v.causality == Causality::Independent) {
        None
    } else if vars.iter().all(|v| v.value_reference != 0) {
        Some(0)
    } else {
        next += 1;
        Some(next - 1)
    };
    let indicators = (next..).take(M::EVENT_INDICATORS).collect();
    Extras { time, indicators }
}

/// The name of the added independent variable.
pub const TIME_NAME: &str = "time";

/// The name of the added variable of event indicator `k` (0-based).
pub fn indicator_name(k: usize) -> String {
    format!("event_indicator_{}", k + 1)
}

/// An attribute value with XML's special characters escaped (also
/// whitespace characters that attribute normalisation would fold).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out += "&amp;",
            '<' => out += "&lt;",
            '>' => out += "&gt;",
            '"' => out += "&quot;",
            '\'' => out += "&apos;",
            '\n' => out += "&#10;",
            '\r' => out += "&#13;",
            '\t' => out += "&#9;",
            c => out.push(c),
        }
    }
    out
}

/// Attributes written in order, skipping `None`.
struct Attrs(String);

impl Attrs {
    fn new() -> Self {
        Attrs(String::new())
    }
    fn add(&mut self, name: &str, value: impl AsRef<str>) -> &mut Self {
        let _ = write!(self.0, " {name}=\"{}\"", escape(value.as_ref()));
        self
    }
    fn opt(&mut self, name: &str, value: Option<impl AsRef<str>>) -> &mut Self {
        if let Some(v) = value {
            self.add(name, v);
        }
        self
    }
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

fn bool_name(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// The capability attributes common to ModelExchange and CoSimulation.
fn common_capabilities<M: FmuModel>(a: &mut Attrs) {
    a.add("modelIdentifier", M::MODEL_IDENTIFIER)
        .add("needsExecutionTool", "false")
        .add("canBeInstantiatedOnlyOncePerProcess", "false")
        .add("canGetAndSetFMUState", "true")
        .add("canSerializeFMUState", "true")
        .add("providesDirectionalDerivatives", "false")
        .add("providesAdjointDerivatives", "false")
        .add("providesPerElementDependencies", "false");
}

/// A ModelStructure entry: the unknown's value reference and its
/// dependencies' (ascending, each `dependent`).
fn unknown<M>(out: &mut String, element: &str, vars: &[Variable<M>], v: &Variable<M>, deps: &[&str]) {
    let mut refs: Vec<u32> =
        deps.iter().filter_map(|n| vars.iter().find(|x| x.name == *n)).map(|x| x.value_reference).collect();
    refs.sort_unstable();
    refs.dedup();
    let list: Vec<String> = refs.iter().map(u32::to_string).collect();
    let kinds = vec!["dependent"; refs.len()];
    let mut a = Attrs::new();
    a.add("valueReference", v.value_reference.to_string())
        .add("dependencies", list.join(" "))
        .add("dependenciesKind", kinds.join(" "));
    let _ = writeln!(out, "    <{element}{}/>", a.0);
}

/// The FMI 3.0 modelDescription.xml of the model with this table and token.
pub fn model_description_xml<M: FmuModel>(vars: &[Variable<M>], token: &str) -> String {
    let defaults = M::default();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut root = Attrs::new();
    root.add("fmiVersion", "3.0")
        .add("modelName", M::MODEL_NAME)
        .add("instantiationToken", token)
        .add("description", M::DESCRIPTION)
        .add("generationTool", format!("fmi-export {}", env!("CARGO_PKG_VERSION")))
        .add("variableNamingConvention", "flat");
    let _ = writeln!(x, "<fmiModelDescription{}>", root.0);

    if M::MODEL_EXCHANGE {
        let mut a = Attrs::new();
        common_capabilities::<M>(&mut a);
        a.add("needsCompletedIntegratorStep", "false").add("providesEvaluateDiscreteStates", "false");
        let _ = writeln!(x, "  <ModelExchange{}/>", a.0);
    }
    let mut a = Attrs::new();
    common_capabilities::<M>(&mut a);
    a.add("canHandleVariableCommunicationStepSize", "true");
    if let CoSimulation::Euler { step } = M::CO_SIMULATION {
        a.add("fixedInternalStepSize", float::format(step));
    }
    a.add("maxOutputDerivativeOrder", "0")
        .add("providesIntermediateUpdate", "false")
        .add("mightReturnEarlyFromDoStep", "false")
        .add("canReturnEarlyAfterIntermediateUpdate", "false")
        .add("hasEventMode", "false")
        .add("providesEvaluateDiscreteStates", "false");
    let _ = writeln!(x, "  <CoSimulation{}/>", a.0);

    // Units: those the variables name, and "s" for time.
    let mut used: BTreeSet<&str> = vars.iter().filter_map(|v| v.unit).collect();
    used.insert("s");
    x += "  <UnitDefinitions>\n";
    for u in units::CATALOGUE.iter().filter(|u| used.contains(u.name)) {
        let _ = writeln!(x, "    <Unit name=\"{}\">", escape(u.name));
        let mut b = Attrs::new();
        for (name, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if e != 0 {
                b.add(name, e.to_string());
            }
        }
        if [u.kg, u.m, u.s, u.rad].iter().all(|&e| e == 0) {
            b.add("factor", "1");
        }
        let _ = writeln!(x, "      <BaseUnit{}/>", b.0);
        for &(name, factor) in u.display {
            let _ = writeln!(x, "      <DisplayUnit name=\"{}\" factor=\"{}\"/>", escape(name), float::format(factor));
        }
        x += "    </Unit>\n";
    }
    x += "  </UnitDefinitions>\n";

    let enums = enumeration_types(vars);
    if !enums.is_empty() {
        x += "  <TypeDefinitions>\n";
        for e in enums {
            let _ = writeln!(
                x,
                "    <EnumerationType name=\"{}\" description=\"{}\">",
                escape(e.name),
                escape(e.description)
            );
            for i in e.items {
                let _ = writeln!(
                    x,
                    "      <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                    escape(i.name),
                    i.value,
                    escape(i.description)
                );
            }
            x += "    </EnumerationType>\n";
        }
        x += "  </TypeDefinitions>\n";
    }

    x += "  <LogCategories>\n";
    for &(name, d) in CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{}\" description=\"{}\"/>", escape(name), escape(d));
    }
    x += "  </LogCategories>\n";

    let e = M::default_experiment();
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        float::format(e.start_time),
        float::format(e.stop_time),
        float::format(e.step_size)
    );

    x += "  <ModelVariables>\n";
    let extra = extras::<M>(vars);
    if let Some(vr) = extra.time {
        let _ = writeln!(
            x,
            "    <Float64 name=\"{TIME_NAME}\" valueReference=\"{vr}\" causality=\"independent\" variability=\"continuous\" unit=\"s\" description=\"Simulation time\"/>"
        );
    }
    for v in vars {
        let mut a = Attrs::new();
        a.add("name", v.name)
            .add("valueReference", v.value_reference.to_string())
            .add("description", v.description)
            .add("causality", causality_name(v.causality))
            .add("variability", variability_name(v.variability))
            .opt("initial", v.initial.map(initial_name));
        let start = v.has_start();
        let element = match (&v.access, v.enumeration) {
            (Access::Integer { get, .. }, Some(e)) => {
                a.add("declaredType", e.name).opt("start", start.then(|| get(&defaults).to_string()));
                "Enumeration"
            }
            (Access::Real { get, .. }, _) => {
                let state_vr =
                    v.derivative_of.and_then(|of| vars.iter().find(|s| s.name == of)).map(|s| s.value_reference);
                a.opt("unit", v.unit)
                    .opt("displayUnit", v.display_unit)
                    .opt("min", v.min.map(float::format))
                    .opt("max", v.max.map(float::format))
                    .opt("start", start.then(|| float::format(get(&defaults))))
                    .opt("derivative", state_vr.map(|r| r.to_string()));
                "Float64"
            }
            (Access::Integer { get, .. }, None) => {
                a.opt("min", v.min.map(|m| (m as i32).to_string()))
                    .opt("max", v.max.map(|m| (m as i32).to_string()))
                    .opt("start", start.then(|| get(&defaults).to_string()));
                "Int32"
            }
            (Access::Boolean { get, .. }, _) => {
                a.opt("start", start.then(|| bool_name(get(&defaults))));
                "Boolean"
            }
        };
        let _ = writeln!(x, "    <{element}{}/>", a.0);
    }
    for (k, vr) in extra.indicators.iter().enumerate() {
        let _ = writeln!(
            x,
            "    <Float64 name=\"{}\" valueReference=\"{vr}\" causality=\"local\" variability=\"continuous\" initial=\"calculated\" description=\"Event indicator {} (fmi3GetEventIndicators)\"/>",
            indicator_name(k),
            k + 1
        );
    }
    x += "  </ModelVariables>\n";

    // ModelStructure, in the XSD's order: outputs, state derivatives (their
    // order is the state vector's), initial unknowns.
    x += "  <ModelStructure>\n";
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        unknown(&mut x, "Output", vars, v, v.depends_on.unwrap_or_default());
    }
    for v in vars.iter().filter(|v| v.derivative_of.is_some()) {
        unknown(&mut x, "ContinuousStateDerivative", vars, v, v.depends_on.unwrap_or_default());
    }
    for v in vars.iter().filter(|v| v.is_initial_unknown()) {
        unknown(&mut x, "InitialUnknown", vars, v, v.initial_depends_on.unwrap_or_default());
    }
    for vr in &extra.indicators {
        let _ = writeln!(x, "    <EventIndicator valueReference=\"{vr}\"/>");
    }
    x += "  </ModelStructure>\n";
    x += "</fmiModelDescription>\n";
    x
}

/// The FMI 3.0 description of `M`, with the GUID of the FMI 2.0 one as
/// instantiationToken (the binary checks one token for both APIs).
pub fn xml<M: FmuModel>() -> String {
    let info = M::info();
    model_description_xml::<M>(info.variables(), &info.guid)
}

/// documentation/index.html of the FMI 3.0 FMU.
pub fn documentation_html<M: FmuModel>() -> String {
    let interfaces = if M::MODEL_EXCHANGE { "Co-Simulation and Model Exchange" } else { "Co-Simulation" };
    let id = M::MODEL_IDENTIFIER;
    let interface = format!(
        "<p>FMI 3.0 {interfaces}, instantiationToken <code>{guid}</code>. Binaries: \
         <code>binaries/x86_64-linux/{id}.so</code> (the same library also exports the FMI 2.0 API). \
         Enumerations are read and written with fmi3GetInt64/fmi3SetInt64, Integers with \
         fmi3GetInt32/fmi3SetInt32, Reals with fmi3GetFloat64/fmi3SetFloat64.</p>",
        guid = M::info().guid
    );
    crate::files::documentation_html::<M>(&interface, "Set and read with fmi3SetInt64/fmi3GetInt64.")
}

/// Write the FMI 3.0 modelDescription.xml, documentation and parameter sets into `dir`.
pub fn write_files<M: FmuModel>(dir: &std::path::Path) -> std::io::Result<()> {
    crate::files::write_files::<M>(dir, &xml::<M>(), &documentation_html::<M>())
}
