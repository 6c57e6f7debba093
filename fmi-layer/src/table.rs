//! The static variable table: one per model, the single source of truth for
//! value-reference dispatch, `modelDescription.xml` and the documentation.

/// `causality` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// `variability` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// A unit with its SI base-unit exponents `[kg, m, s, A]`. `base` is `None`
/// where the exponents are not integers (FMI 2.0 `<BaseUnit>` cannot say
/// Pa^-1/2), in which case the XML declares the unit by name only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    pub name: &'static str,
    pub base: Option<[i32; 4]>,
}

/// An `<EnumerationType>`: items are numbered 1, 2, … in order.
#[derive(Debug, Clone, Copy)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [(&'static str, &'static str)],
}

/// Type, accessors and attributes of one variable.
pub enum Kind<M> {
    Real {
        unit: &'static str,
        start: Option<f64>,
        min: Option<f64>,
        max: Option<f64>,
        /// `nominal`: the magnitude a master scales this variable by.
        nominal: Option<f64>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        start: Option<bool>,
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
    /// An Enumeration, read and written through fmi2Get/SetInteger.
    Enumeration {
        ty: &'static EnumType,
        start: Option<i32>,
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
}

/// A Real's declared attributes besides its start and accessors: what the
/// XML writes and the GUID hashes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealAttrs {
    pub unit: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
}

impl<M> Kind<M> {
    /// The declared attributes of a Real; `None` for the other types.
    pub fn real_attrs(&self) -> Option<RealAttrs> {
        match *self {
            Kind::Real {
                unit,
                min,
                max,
                nominal,
                ..
            } => Some(RealAttrs {
                unit,
                min,
                max,
                nominal,
            }),
            _ => None,
        }
    }
}

/// The FMI base type of a variable, as the C API sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// One scalar variable, declared once (see [`crate::decl`]). Its value
/// reference is its position in the table.
pub struct Variable<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind<M>,
    /// For outputs: the inputs it depends on directly (direct feedthrough),
    /// and in Model Exchange the states; for state derivatives: the states
    /// and inputs it depends on (`<Derivatives>`).
    pub depends_on: &'static [&'static str],
    /// For a state derivative (Model Exchange): the name of its state.
    pub derivative_of: Option<&'static str>,
    /// For initial unknowns: the knowns (inputs and exact parameters) it
    /// depends on at initialization; `None` for every other variable (both
    /// checked by [`ModelInfo::check`]).
    pub initial_depends_on: Option<&'static [&'static str]>,
}

impl<M> Variable<M> {
    pub fn base_type(&self) -> BaseType {
        match self.kind {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
        }
    }

    /// Whether the master may set it before `fmi2ExitInitializationMode`.
    pub fn settable_during_init(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
            && self.variability != Variability::Constant
    }

    /// Whether the master may set it between steps.
    pub fn settable_after_init(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }

    /// Whether it is an InitialUnknown of ModelStructure: an output, a
    /// calculated parameter or a state derivative whose `initial` is
    /// `calculated` or `approx`.
    pub fn is_initial_unknown(&self) -> bool {
        (matches!(
            self.causality,
            Causality::Output | Causality::CalculatedParameter
        ) || self.derivative_of.is_some())
            && matches!(self.initial, Some(Initial::Approx | Initial::Calculated))
    }

    /// The start value as XML text, if any.
    pub fn start_text(&self) -> Option<String> {
        match &self.kind {
            Kind::Real { start, .. } => start.map(fmt_real),
            Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                start.map(|s| s.to_string())
            }
            Kind::Boolean { start, .. } => start.map(|b| b.to_string()),
        }
    }
}

/// Shortest round-tripping text of an f64 (Rust's `Display` for f64 is).
pub fn fmt_real(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e7 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
}

/// Everything the layer, the XML generator and the docs know about a model.
pub struct ModelInfo<M: 'static> {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub variables: &'static [Variable<M>],
    pub units: &'static [Unit],
    pub enums: &'static [&'static EnumType],
    /// Model-specific log categories, in addition to the layer's standard ones.
    pub log_categories: &'static [(&'static str, &'static str)],
    pub default_experiment: DefaultExperiment,
}

/// Log categories every FMU of this layer declares.
pub const STANDARD_LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Events: initialization, solver statistics, state save/restore.",
    ),
    (
        "logStatusWarning",
        "Warnings: conditions that do not stop the computation (the call returns OK) \
         and degraded results (the call returns Warning).",
    ),
    ("logStatusDiscard", "Calls that returned Discard."),
    ("logStatusError", "Calls that returned Error."),
    ("logStatusFatal", "Calls that returned Fatal."),
    ("logAll", "Everything, including every FMI call."),
];

impl<M> ModelInfo<M> {
    /// The state derivatives (Model Exchange), as `(vr, variable)`, in table
    /// order: the i-th is the derivative of continuous state i.
    pub fn derivatives(&self) -> impl Iterator<Item = (u32, &Variable<M>)> + '_ {
        self.indexed().filter(|(_, v)| v.derivative_of.is_some())
    }

    /// The number of continuous states: one per declared derivative.
    pub fn n_states(&self) -> usize {
        self.derivatives().count()
    }

    /// The value references of the continuous states, in state order.
    pub fn state_vrs(&self) -> impl Iterator<Item = u32> + '_ {
        self.derivatives()
            .filter_map(|(_, d)| d.derivative_of.and_then(|x| self.vr(x)))
    }

    /// Whether the variable with value reference `vr` is a continuous state.
    pub fn is_state(&self, vr: u32) -> bool {
        self.state_vrs().any(|s| s == vr)
    }

    /// The continuous states' value references, kept by value for
    /// [`StateVrs::contains`] (this searches the table by name).
    pub fn state_set(&self) -> StateVrs {
        let mut set = StateVrs {
            vrs: [0; STATE_VRS_MAX],
            kept: 0,
            n: self.n_states(),
        };
        for (slot, vr) in set.vrs.iter_mut().zip(self.state_vrs()) {
            *slot = vr;
            set.kept += 1;
        }
        set
    }

    /// The variable with value reference `vr`, if it exists.
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        self.variables.get(vr as usize)
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable<M>> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The value reference (table position) of the variable named `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// `(value reference, variable)` in table order.
    pub fn indexed(&self) -> impl Iterator<Item = (u32, &Variable<M>)> + '_ {
        (0u32..).zip(self.variables.iter())
    }

    /// The first Real parameter whose current value in `m` is not finite,
    /// as `(name, value)`, in table order.
    pub fn non_finite_parameter(&self, m: &M) -> Option<(&'static str, f64)> {
        self.first_non_finite(m, |v| v.causality == Causality::Parameter)
    }

    /// The first settable Real (input or parameter) whose current value in
    /// `m` is not finite, as `(name, value)`, in table order.
    pub fn non_finite_settable(&self, m: &M) -> Option<(&'static str, f64)> {
        self.first_non_finite(m, |v| matches!(v.kind, Kind::Real { set: Some(_), .. }))
    }

    fn first_non_finite(
        &self,
        m: &M,
        which: impl Fn(&Variable<M>) -> bool,
    ) -> Option<(&'static str, f64)> {
        self.variables.iter().find_map(|v| match &v.kind {
            Kind::Real { get, .. } if which(v) && !get(m).is_finite() => Some((v.name, get(m))),
            _ => None,
        })
    }

    /// The InitialUnknowns of ModelStructure, in table order.
    pub fn initial_unknowns(&self) -> impl Iterator<Item = &Variable<M>> + '_ {
        self.variables.iter().filter(|v| v.is_initial_unknown())
    }

    /// The knowns the InitialUnknown `name` depends on, if declared.
    pub fn initial_dependencies_of(&self, name: &str) -> Option<&'static [&'static str]> {
        self.by_name(name).and_then(|v| v.initial_depends_on)
    }

    /// All log categories: the standard ones, then the model's.
    pub fn all_log_categories(&self) -> impl Iterator<Item = (&'static str, &'static str)> + '_ {
        STANDARD_LOG_CATEGORIES
            .iter()
            .chain(self.log_categories.iter())
            .copied()
    }

    /// Checks the table's own consistency: names are unique, units and enumeration types are declared, and every
    /// causality/variability/initial combination is one FMI 2.0 allows.
    pub fn check(&self) -> Result<(), String> {
        for (i, v) in self.variables.iter().enumerate() {
            if self.variables[..i].iter().any(|w| w.name == v.name) {
                return Err(format!("{}: duplicate name", v.name));
            }
            if v.description.is_empty() {
                return Err(format!("{}: no description", v.name));
            }
            match &v.kind {
                Kind::Real { unit, start, .. } => {
                    if !self.units.iter().any(|u| u.name == *unit) {
                        return Err(format!("{}: unit '{unit}' not declared", v.name));
                    }
                    if start.is_some_and(|s| !s.is_finite()) {
                        return Err(format!("{}: non-finite start", v.name));
                    }
                }
                Kind::Enumeration { ty, start, .. } => {
                    if !self.enums.iter().any(|e| e.name == ty.name) {
                        return Err(format!(
                            "{}: enumeration '{}' not declared",
                            v.name, ty.name
                        ));
                    }
                    if let Some(s) = start.filter(|&s| s < 1 || s as usize > ty.items.len()) {
                        return Err(format!("{}: start {s} out of the enumeration", v.name));
                    }
                }
                _ => {}
            }
            check_combination(v)?;
            if let Some(x) = v.derivative_of {
                match self.by_name(x) {
                    Some(w)
                        if w.variability == Variability::Continuous
                            && w.base_type() == BaseType::Real
                            && w.derivative_of.is_none() => {}
                    _ => {
                        return Err(format!(
                            "{}: derivative of '{x}', not a continuous Real state",
                            v.name
                        ));
                    }
                }
                if v.causality != Causality::Local || v.variability != Variability::Continuous {
                    return Err(format!(
                        "{}: a derivative must be a continuous local",
                        v.name
                    ));
                }
                if self.variables[..i]
                    .iter()
                    .any(|w| w.derivative_of == Some(x))
                {
                    return Err(format!("{}: '{x}' has two derivatives", v.name));
                }
            }
            for d in v.depends_on {
                let is_state = self.variables.iter().any(|w| w.derivative_of == Some(*d));
                match self.by_name(d) {
                    Some(w) if w.causality == Causality::Input => {}
                    Some(_) if is_state => {}
                    _ => {
                        return Err(format!(
                            "{}: depends on '{d}', neither an input nor a state",
                            v.name
                        ));
                    }
                }
            }
        }
        // ModelStructure <InitialUnknowns>: every InitialUnknown declares
        // the knowns it depends on, since a master reads a missing
        // `dependencies` attribute as "depends on every known".
        for v in self.variables {
            let Some(knowns) = v.initial_depends_on else {
                if v.is_initial_unknown() {
                    return Err(format!(
                        "{}: InitialUnknown without initial_depends_on",
                        v.name
                    ));
                }
                continue;
            };
            if !v.is_initial_unknown() {
                return Err(format!(
                    "{}: initial dependencies given, not an InitialUnknown",
                    v.name
                ));
            }
            for k in knowns {
                match self.by_name(k) {
                    Some(w)
                        if w.causality == Causality::Input || w.initial == Some(Initial::Exact) => {
                    }
                    _ => {
                        return Err(format!(
                            "{}: depends at initialization on '{k}', not an input or an \
                             exact parameter",
                            v.name
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The combinations of FMI 2.0, section 2.2.7 (table of valid combinations,
/// with the rules for `initial`).
fn check_combination<M>(v: &Variable<M>) -> Result<(), String> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let ok_var = match v.causality {
        C::Parameter => matches!(v.variability, V::Fixed | V::Tunable),
        C::CalculatedParameter => matches!(v.variability, V::Fixed | V::Tunable),
        C::Input => matches!(v.variability, V::Discrete | V::Continuous),
        C::Output => matches!(v.variability, V::Constant | V::Discrete | V::Continuous),
        C::Local => true,
    };
    let ok_init = match (v.causality, v.initial) {
        (C::Parameter, Some(I::Exact)) => true,
        (C::CalculatedParameter, Some(I::Approx | I::Calculated)) => true,
        (C::Input, None) => true,
        (C::Output, Some(I::Calculated | I::Exact | I::Approx)) => {
            v.variability != V::Constant || v.initial == Some(I::Exact)
        }
        (C::Local, _) => true,
        _ => false,
    };
    let needs_start = matches!(v.initial, Some(I::Exact | I::Approx)) || v.causality == C::Input;
    let has_start = v.start_text().is_some();
    if !ok_var || !ok_init {
        return Err(format!(
            "{}: invalid causality/variability/initial combination",
            v.name
        ));
    }
    if needs_start != has_start {
        return Err(format!(
            "{}: start value {} but initial/causality says {}",
            v.name,
            if has_start { "given" } else { "missing" },
            if needs_start { "required" } else { "forbidden" }
        ));
    }
    Ok(())
}

/// How many state value references [`StateVrs`] holds by value.
const STATE_VRS_MAX: usize = 16;

/// A model's continuous states as a short list of value references and
/// their number ([`ModelInfo::state_set`]), so that asking whether a value
/// reference is a state, or how many states there are, costs a few
/// instructions, not a search of the table. A model with more states than it
/// holds falls back to [`ModelInfo::is_state`].
#[derive(Clone, Copy, Debug)]
pub struct StateVrs {
    vrs: [u32; STATE_VRS_MAX],
    kept: usize,
    n: usize,
}

impl StateVrs {
    /// How many continuous states the model has ([`ModelInfo::n_states`]).
    pub fn count(&self) -> usize {
        self.n
    }

    /// Whether `vr` is a continuous state of `info`'s model.
    pub fn contains<M>(&self, info: &ModelInfo<M>, vr: u32) -> bool {
        if self.kept == self.n {
            self.vrs[..self.kept].contains(&vr)
        } else {
            info.is_state(vr)
        }
    }
}
