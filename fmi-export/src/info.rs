//! What is derived once per model from its variable table: the value-reference
//! index, the modelDescription.xml and the GUID.

use crate::describe;
use crate::model::FmuModel;
use crate::variables::Variable;

/// The getter of a Real variable.
type RealGetter<M> = fn(&M) -> f64;

pub struct ModelInfo<M: FmuModel> {
    variables: Vec<Variable<M>>,
    /// `by_vr[vr]` = index into `variables` + 1, 0 where no variable has `vr`.
    by_vr: Vec<u32>,
    /// `real_getters[vr]`: the getter of the Real variable `vr` (the fast
    /// path of fmi2GetReal); `None` for other types and unused references.
    real_getters: Vec<Option<RealGetter<M>>>,
    pub guid: String,
    pub xml: String,
}

impl<M: FmuModel> ModelInfo<M> {
    /// Build from the table. An inconsistent table is a programming error of
    /// the model, caught by `validate_table` in the model's own tests.
    pub fn build(variables: Vec<Variable<M>>) -> Self {
        if let Err(e) = describe::validate_table(&variables) {
            panic!("{}: invalid variable table: {e}", M::MODEL_IDENTIFIER);
        }
        let max_vr = variables.iter().map(|v| v.value_reference).max().unwrap_or(0) as usize;
        let mut by_vr = vec![0u32; max_vr + 1];
        for (i, v) in variables.iter().enumerate() {
            by_vr[v.value_reference as usize] = i as u32 + 1;
        }
        let mut real_getters = vec![None; max_vr + 1];
        for v in &variables {
            if let crate::variables::Access::Real { get, .. } = v.access {
                real_getters[v.value_reference as usize] = Some(get);
            }
        }
        let (guid, xml) = describe::guid_and_xml::<M>(&variables);
        ModelInfo { variables, by_vr, real_getters, guid, xml }
    }

    pub fn variables(&self) -> &[Variable<M>] {
        &self.variables
    }

    #[inline]
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        match self.by_vr.get(vr as usize) {
            Some(&i) if i > 0 => Some(&self.variables[i as usize - 1]),
            _ => None,
        }
    }

    #[inline]
    pub fn real_getter(&self, vr: u32) -> Option<fn(&M) -> f64> {
        self.real_getters.get(vr as usize).copied().flatten()
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable<M>> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// Implements `FmuModel::info` for a concrete model type, caching its
/// [`ModelInfo`] in a per-type static (immutable once built).
#[macro_export]
macro_rules! model_info {
    ($ty:ty) => {
        fn info() -> &'static $crate::ModelInfo<$ty> {
            static INFO: ::std::sync::OnceLock<$crate::ModelInfo<$ty>> = ::std::sync::OnceLock::new();
            INFO.get_or_init(|| $crate::ModelInfo::build(<$ty as $crate::FmuModel>::variable_table()))
        }
    };
}
