//! A model's variable table: the one source of truth from which the
//! modelDescription.xml, the value-reference dispatch and the docs are made.

/// What a variable is to the outside (the standards' `causality`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

/// When a variable's value may change (the standards' `variability`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

/// How a variable's start value is meant (the standards' `initial`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The `min` of a variable that must be positive ([`Variable::positive`]):
/// the smallest positive (subnormal) double, so `x >= min` is `x > 0`.
pub const SMALLEST_POSITIVE: f64 = 5e-324;

/// How a variable's value is read from and written to the model.
pub enum Access<M> {
    Real { get: fn(&M) -> f64, set: Option<fn(&mut M, f64)> },
    Integer { get: fn(&M) -> i32, set: Option<fn(&mut M, i32)> },
    Boolean { get: fn(&M) -> bool, set: Option<fn(&mut M, bool)> },
}

/// A field of the model, read and written: what a settable row accesses,
/// written once with [`crate::field!`] (`field!(cascade.k_p)` is the getter
/// `|m| m.cascade.k_p` and the setter `|m, v| m.cascade.k_p = v`).
pub struct Field<M, T> {
    pub get: fn(&M) -> T,
    pub set: fn(&mut M, T),
}

impl<M, T> Clone for Field<M, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M, T> Copy for Field<M, T> {}

/// The FMI base type of a variable, for messages and for the XML element name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
            BaseType::Enumeration => "Enumeration",
        }
    }
}

/// An FMI 2.0 enumeration type (`<TypeDefinitions><SimpleType><Enumeration>`):
/// a variable of it is read and written with fmi2Get/SetInteger and only
/// takes the items' values.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumerationType {
    /// The SimpleType's name, the variables' `declaredType`.
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [EnumerationItem],
}

/// One `<Item>` of an enumeration type.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumerationItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

impl EnumerationType {
    pub fn item(&self, value: i32) -> Option<&'static EnumerationItem> {
        self.items.iter().find(|i| i.value == value)
    }

    /// The items as "1 (name), 2 (name)" for messages.
    pub fn listing(&self) -> String {
        let items: Vec<String> = self.items.iter().map(|i| format!("{} ({})", i.value, i.name)).collect();
        items.join(", ")
    }
}

/// One ScalarVariable. The start value written to the XML is read from
/// `M::default()` through `access`, so it cannot drift from the code.
pub struct Variable<M> {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` writes no `initial` attribute (the standard's default applies).
    pub initial: Option<Initial>,
    /// A unit name from [`crate::core::units::CATALOGUE`] (Real only).
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// For outputs: the inputs (by name) this output depends on directly at
    /// communication points (ModelStructure/Outputs). `Some(&[])` declares no
    /// direct feedthrough.
    pub depends_on: Option<&'static [&'static str]>,
    /// For initial unknowns (outputs that are not `initial = exact`): the
    /// knowns (inputs and parameters, by name) the value depends on in
    /// Initialization Mode (ModelStructure/InitialUnknowns, FMI 2.0 section
    /// 2.2.8). Required for every initial unknown: an absent list would mean
    /// "depends on every known", inputs included, which shows a master a false
    /// algebraic loop at initialization.
    pub initial_depends_on: Option<&'static [&'static str]>,
    /// For an Enumeration (Integer access): its type.
    pub enumeration: Option<&'static EnumerationType>,
    /// For a state derivative: the continuous state (by name) it is the
    /// derivative of (`<Real derivative=...>`, ModelStructure/Derivatives).
    /// The table's derivatives are in the order of the model's
    /// `continuous_states`.
    pub derivative_of: Option<&'static str>,
    /// For a continuous state: how the layer writes it (fmi2SetContinuousStates,
    /// the integrators, a restored FMU state), also where the master may not
    /// (`access` has no setter: an output or local computed from parameters).
    pub state_set: Option<fn(&mut M, f64)>,
    /// A group of rows ([`Variable::group`]), e.g. a parameter set's members.
    pub group: Option<&'static str>,
    pub access: Access<M>,
}

impl<M> Variable<M> {
    pub fn base_type(&self) -> BaseType {
        if self.enumeration.is_some() {
            return BaseType::Enumeration;
        }
        match self.access {
            Access::Real { .. } => BaseType::Real,
            Access::Integer { .. } => BaseType::Integer,
            Access::Boolean { .. } => BaseType::Boolean,
        }
    }

    /// Whether the XML carries a start value (FMI 2.0 section 2.2.7, table of
    /// causality/variability/initial).
    pub fn has_start(&self) -> bool {
        match self.causality {
            Causality::Parameter | Causality::Input => true,
            _ => matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx)),
        }
    }

    /// Whether `value` (an Integer or Enumeration as f64) is admissible: within
    /// [min, max], and one of the items of an enumeration. The error says
    /// why, to follow the value in a message ("2.5 is outside its range ...").
    pub fn check_value(&self, value: f64) -> Result<(), String> {
        if let Some(e) = self.enumeration {
            if !(value.fract() == 0.0 && e.item(value as i32).is_some()) {
                return Err(format!("is not one of the items of {}: {}", e.name, e.listing()));
            }
        }
        if self.min == Some(SMALLEST_POSITIVE) && !(value > 0.0) {
            return Err("is not positive (the variable's min is the smallest positive double)".to_string());
        }
        if self.min.is_some_and(|min| value < min) || self.max.is_some_and(|max| value > max) {
            Err(format!(
                "is outside its range [{}, {}]",
                self.min.unwrap_or(f64::NEG_INFINITY),
                self.max.unwrap_or(f64::INFINITY)
            ))
        } else {
            Ok(())
        }
    }

    /// May fmi2SetXXX write this variable in the given phase?
    pub fn settable(&self, phase: SetPhase) -> bool {
        if self.variability == Variability::Constant {
            return false;
        }
        let start_settable = matches!(self.causality, Causality::Parameter | Causality::Input)
            || matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx));
        match phase {
            // An output is set before initialization ends only for its start
            // value (initial = exact: a continuous state that is an output).
            SetPhase::BeforeInitialization | SetPhase::Initialization => {
                start_settable && (self.causality != Causality::Output || self.initial == Some(Initial::Exact))
            }
            SetPhase::Stepping => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
            }
            // Model Exchange, Continuous-Time Mode: only continuous inputs
            // (tunable parameters change in Event Mode, states through
            // fmi2SetContinuousStates).
            SetPhase::ContinuousTime => {
                self.causality == Causality::Input && self.variability == Variability::Continuous
            }
        }
    }
}

/// The phases that decide which variables fmi2SetXXX may write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetPhase {
    BeforeInitialization,
    Initialization,
    /// Co-simulation between steps; Model Exchange in Event Mode.
    Stepping,
    /// Model Exchange in Continuous-Time Mode.
    ContinuousTime,
}

impl SetPhase {
    pub const ALL: [SetPhase; 4] =
        [SetPhase::BeforeInitialization, SetPhase::Initialization, SetPhase::Stepping, SetPhase::ContinuousTime];

    /// The phase's bit in [`crate::core::info::RealSetter::phases`].
    #[inline]
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// Builds a variable table one line per variable; the receiver fixes the
/// model type, so the accessor closures need no annotations.
pub struct Table<M> {
    vars: Vec<Variable<M>>,
}

impl<M> Default for Table<M> {
    fn default() -> Self {
        Table { vars: Vec::new() }
    }
}

impl<M> Table<M> {
    pub fn into_vec(self) -> Vec<Variable<M>> {
        self.vars
    }

    pub fn push(&mut self, v: Variable<M>) -> &mut Variable<M> {
        self.vars.push(v);
        self.vars.last_mut().unwrap()
    }

    #[allow(clippy::too_many_arguments)]
    fn real(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    ) -> &mut Variable<M> {
        self.push(Variable {
            name,
            value_reference: vr,
            description,
            causality,
            variability,
            initial,
            unit: Some(unit),
            display_unit: crate::core::units::default_display_unit(unit),
            min: None,
            max: None,
            depends_on: None,
            initial_depends_on: None,
            enumeration: None,
            derivative_of: None,
            state_set: None,
            group: None,
            access: Access::Real { get, set },
        })
    }

    /// A fixed Real parameter (set before initialization ends).
    pub fn parameter(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.real(name, vr, unit, description, Causality::Parameter, Variability::Fixed, None, get, Some(set))
    }

    /// A tunable Real parameter (may also change between steps).
    pub fn tunable(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.real(name, vr, unit, description, Causality::Parameter, Variability::Tunable, None, get, Some(set))
    }

    /// A continuous Real input.
    pub fn input(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.real(name, vr, unit, description, Causality::Input, Variability::Continuous, None, get, Some(set))
    }

    /// A continuous Real output computed by the model (initial = calculated),
    /// depending directly on the named inputs at communication points; its
    /// dependencies in Initialization Mode follow with [`Variable::initially`].
    pub fn output(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        depends_on: &'static [&'static str],
        get: fn(&M) -> f64,
    ) -> &mut Variable<M> {
        let v = self.real(
            name,
            vr,
            unit,
            description,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            get,
            None,
        );
        v.depends_on = Some(depends_on);
        v
    }

    /// A continuous state that is also an output, with a start value the
    /// master may set before initialization ends (initial = exact, as the
    /// Reference FMUs' `h` and `v`); no direct feedthrough.
    pub fn state_output(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        let v = self.real(
            name,
            vr,
            unit,
            description,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Exact),
            get,
            Some(set),
        );
        v.depends_on = Some(&[]);
        v.state_set = Some(set);
        v
    }

    /// A continuous state that is an output computed in Initialization Mode
    /// (initial = calculated, e.g. from a parameter v_0; its dependencies
    /// follow with [`Variable::initially`]): the master reads it, the layer
    /// alone writes it; no direct feedthrough.
    pub fn calculated_state(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let v = self.output(name, vr, unit, description, &[], field.get);
        v.state_set = Some(field.set);
        v
    }

    /// The independent variable (`time`, causality independent): no start
    /// value, read-only. The layer keeps time and answers its reads (the
    /// model sees time as its hooks' argument, or through
    /// [`crate::FmuModel::set_time`]); the getter here is never called.
    pub fn independent(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
    ) -> &mut Variable<M> {
        self.real(
            name,
            vr,
            unit,
            description,
            Causality::Independent,
            Variability::Continuous,
            None,
            |_| f64::NAN,
            None,
        )
    }

    /// A Real constant (a local variable with variability constant).
    pub fn constant(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        get: fn(&M) -> f64,
    ) -> &mut Variable<M> {
        self.real(name, vr, unit, description, Causality::Local, Variability::Constant, Some(Initial::Exact), get, None)
    }

    /// The derivative `name` of the continuous state `of` (a local,
    /// calculated variable), depending on the named states and inputs; the
    /// derivatives' order in the table is the order of the states. Its
    /// dependencies in Initialization Mode follow with [`Variable::initially`].
    #[allow(clippy::too_many_arguments)]
    pub fn derivative(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        of: &'static str,
        depends_on: &'static [&'static str],
        get: fn(&M) -> f64,
    ) -> &mut Variable<M> {
        let v = self.real(
            name,
            vr,
            unit,
            description,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            get,
            None,
        );
        v.derivative_of = Some(of);
        v.depends_on = Some(depends_on);
        v
    }

    /// A continuous state that is not an output (a local, calculated
    /// variable, e.g. an actuator's position): the layer alone writes it.
    pub fn local_state(
        &mut self,
        name: &'static str,
        vr: u32,
        unit: &'static str,
        description: &'static str,
        field: Field<M, f64>,
    ) -> &mut Variable<M> {
        let v = self.real(
            name,
            vr,
            unit,
            description,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            field.get,
            None,
        );
        v.state_set = Some(field.set);
        v
    }

    /// A fixed parameter of a non-Real type (no unit).
    fn fixed_parameter(
        &mut self,
        name: &'static str,
        vr: u32,
        description: &'static str,
        access: Access<M>,
    ) -> &mut Variable<M> {
        self.push(Variable {
            name,
            value_reference: vr,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            depends_on: None,
            initial_depends_on: None,
            enumeration: None,
            derivative_of: None,
            state_set: None,
            group: None,
            access,
        })
    }

    /// A fixed Integer parameter.
    pub fn integer_parameter(
        &mut self,
        name: &'static str,
        vr: u32,
        description: &'static str,
        field: Field<M, i32>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.fixed_parameter(name, vr, description, Access::Integer { get, set: Some(set) })
    }

    /// A fixed Enumeration parameter of type `ty` (fmi2Get/SetInteger; only
    /// the items' values are accepted). Its min and max are those of the items.
    pub fn enumeration_parameter(
        &mut self,
        name: &'static str,
        vr: u32,
        ty: &'static EnumerationType,
        description: &'static str,
        field: Field<M, i32>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        let v = self.fixed_parameter(name, vr, description, Access::Integer { get, set: Some(set) });
        v.enumeration = Some(ty);
        v.min = ty.items.iter().map(|i| i.value).min().map(f64::from);
        v.max = ty.items.iter().map(|i| i.value).max().map(f64::from);
        v
    }

    /// A discrete Integer output that changes at events, with a start value
    /// the master may set before initialization ends (initial = exact, as the
    /// Reference FMUs' Stair `counter`); no direct feedthrough.
    pub fn integer_output(
        &mut self,
        name: &'static str,
        vr: u32,
        description: &'static str,
        field: Field<M, i32>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.push(Variable {
            name,
            value_reference: vr,
            description,
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: Some(Initial::Exact),
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            depends_on: Some(&[]),
            initial_depends_on: None,
            enumeration: None,
            derivative_of: None,
            state_set: None,
            group: None,
            access: Access::Integer { get, set: Some(set) },
        })
    }

    /// A fixed Boolean parameter.
    pub fn boolean_parameter(
        &mut self,
        name: &'static str,
        vr: u32,
        description: &'static str,
        field: Field<M, bool>,
    ) -> &mut Variable<M> {
        let Field { get, set } = field;
        self.fixed_parameter(name, vr, description, Access::Boolean { get, set: Some(set) })
    }
}

impl<M> Variable<M> {
    /// The knowns (inputs and parameters, by name) an initial unknown depends
    /// on in Initialization Mode.
    pub fn initially(&mut self, knowns: &'static [&'static str]) -> &mut Self {
        self.initial_depends_on = Some(knowns);
        self
    }

    /// Is this an initial unknown (FMI 2.0 section 2.2.8: an output that is
    /// not `initial = exact`, or a calculated parameter)?
    pub fn is_initial_unknown(&self) -> bool {
        (self.causality == Causality::Output && self.initial != Some(Initial::Exact))
            || self.causality == Causality::CalculatedParameter
            || (self.causality == Causality::Local
                && self.variability == Variability::Continuous
                && matches!(self.initial, Some(Initial::Calculated) | Some(Initial::Approx)))
    }

    /// Is this a known in Initialization Mode (an input, or a variable with
    /// `initial = exact`: parameters)?
    pub fn is_initial_known(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && matches!(self.initial, None | Some(Initial::Exact)))
            || self.initial == Some(Initial::Exact)
    }

    /// Admit positive values only: `min` is the smallest positive double,
    /// so the inclusive FMI `min` says exactly "> 0" (checked on every set,
    /// written to the XML).
    pub fn positive(&mut self) -> &mut Self {
        self.min = Some(SMALLEST_POSITIVE);
        self
    }

    /// Put the row into a group (e.g. the members of a parameter set), so
    /// code that treats the group reads it from the table.
    pub fn group(&mut self, group: &'static str) -> &mut Self {
        self.group = Some(group);
        self
    }

    /// Restrict the admissible range (checked on every set, written to the XML).
    pub fn range(&mut self, min: Option<f64>, max: Option<f64>) -> &mut Self {
        self.min = min;
        self.max = max;
        self
    }
}
