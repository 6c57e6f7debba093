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

/// One scalar variable. Its value reference is its index in the table.
pub struct Variable<M> {
    pub name: &'static str,
    pub vr: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind<M>,
    /// For outputs: the inputs it depends on directly (direct feedthrough).
    pub depends_on: &'static [&'static str],
}

/// The knowns one InitialUnknown depends on during initialization:
/// `(unknown, knowns)`, the knowns being inputs and parameters with
/// `initial="exact"` (FMI 2.0 section 2.2.8).
pub type InitialDependency = (&'static str, &'static [&'static str]);

/// Constructors for the common kinds of variable, usable in `static` tables.
impl<M> Variable<M> {
    /// A fixed Real parameter (`initial="exact"`).
    #[allow(clippy::too_many_arguments)]
    pub const fn real_parameter(
        vr: u32,
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        start: f64,
        (min, max): (Option<f64>, Option<f64>),
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Variable {
            name,
            vr,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Real {
                unit,
                start: Some(start),
                min,
                max,
                get,
                set: Some(set),
            },
            depends_on: &[],
        }
    }

    /// A continuous Real input with a start value.
    pub const fn real_input(
        vr: u32,
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        start: f64,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Variable {
            name,
            vr,
            description,
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            kind: Kind::Real {
                unit,
                start: Some(start),
                min: None,
                max: None,
                get,
                set: Some(set),
            },
            depends_on: &[],
        }
    }

    /// A Real output (`initial="calculated"`), depending directly on the
    /// inputs named in `depends_on`.
    pub const fn real_output(
        vr: u32,
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        variability: Variability,
        depends_on: &'static [&'static str],
        get: fn(&M) -> f64,
    ) -> Self {
        Variable {
            name,
            vr,
            description,
            causality: Causality::Output,
            variability,
            initial: Some(Initial::Calculated),
            kind: Kind::Real {
                unit,
                start: None,
                min: None,
                max: None,
                get,
                set: None,
            },
            depends_on,
        }
    }

    /// A fixed Real calculated parameter (`initial="calculated"`).
    pub const fn real_calculated(
        vr: u32,
        name: &'static str,
        description: &'static str,
        unit: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        Variable {
            name,
            vr,
            description,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Calculated),
            kind: Kind::Real {
                unit,
                start: None,
                min: None,
                max: None,
                get,
                set: None,
            },
            depends_on: &[],
        }
    }

    /// The same variable with `variability="tunable"`: a parameter the master
    /// may change between steps (checked by `Model::retune`), or a calculated
    /// parameter that follows tunable ones.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// A fixed Enumeration parameter; `start` is an item number (from 1).
    pub const fn enum_parameter(
        vr: u32,
        name: &'static str,
        description: &'static str,
        ty: &'static EnumType,
        start: i32,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        Variable {
            name,
            vr,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Enumeration {
                ty,
                start: Some(start),
                get,
                set: Some(set),
            },
            depends_on: &[],
        }
    }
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
    /// ModelStructure `<InitialUnknowns>`: every InitialUnknown, with the
    /// knowns it depends on. All must be listed: a master reads a missing
    /// `dependencies` attribute as "depends on every known".
    pub initial_dependencies: &'static [InitialDependency],
}

/// Log categories every FMU of this layer declares.
pub const STANDARD_LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Events: initialization, solver statistics, state save/restore.",
    ),
    (
        "logStatusWarning",
        "Warnings: conditions that do not stop the computation (the call returns fmi2OK) \
         and degraded results (the call returns fmi2Warning).",
    ),
    ("logStatusDiscard", "Calls that returned fmi2Discard."),
    ("logStatusError", "Calls that returned fmi2Error."),
    ("logStatusFatal", "Calls that returned fmi2Fatal."),
    ("logAll", "Everything, including every FMI call."),
];

impl<M> ModelInfo<M> {
    /// The variable with value reference `vr`, if it exists.
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        self.variables.get(vr as usize).filter(|v| v.vr == vr)
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable<M>> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The InitialUnknowns of ModelStructure: outputs and calculated
    /// parameters whose `initial` is `calculated` or `approx`, in table order.
    pub fn initial_unknowns(&self) -> impl Iterator<Item = &Variable<M>> + '_ {
        self.variables.iter().filter(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            ) && matches!(v.initial, Some(Initial::Approx | Initial::Calculated))
        })
    }

    /// The knowns the InitialUnknown `name` depends on, if declared.
    pub fn initial_dependencies_of(&self, name: &str) -> Option<&'static [&'static str]> {
        self.initial_dependencies
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, d)| *d)
    }

    /// All log categories: the standard ones, then the model's.
    pub fn all_log_categories(&self) -> impl Iterator<Item = (&'static str, &'static str)> + '_ {
        STANDARD_LOG_CATEGORIES
            .iter()
            .chain(self.log_categories.iter())
            .copied()
    }

    /// Checks the table's own consistency: value references equal indices,
    /// names are unique, units and enumeration types are declared, and every
    /// causality/variability/initial combination is one FMI 2.0 allows.
    pub fn check(&self) -> Result<(), String> {
        for (i, v) in self.variables.iter().enumerate() {
            if v.vr as usize != i {
                return Err(format!("{}: value reference {} at index {i}", v.name, v.vr));
            }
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
                    if let Some(s) = start
                        && !s.is_finite()
                    {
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
                    if let Some(s) = start
                        && (*s < 1 || *s as usize > ty.items.len())
                    {
                        return Err(format!("{}: start {s} out of the enumeration", v.name));
                    }
                }
                _ => {}
            }
            check_combination(v)?;
            for d in v.depends_on {
                match self.by_name(d) {
                    Some(w) if w.causality == Causality::Input => {}
                    _ => return Err(format!("{}: depends on '{d}', not an input", v.name)),
                }
            }
        }
        for v in self.initial_unknowns() {
            let n = self
                .initial_dependencies
                .iter()
                .filter(|(n, _)| *n == v.name)
                .count();
            if n != 1 {
                return Err(format!(
                    "{}: InitialUnknown with {n} dependency declarations (needs 1)",
                    v.name
                ));
            }
        }
        for (name, knowns) in self.initial_dependencies {
            if !self.initial_unknowns().any(|v| v.name == *name) {
                return Err(format!(
                    "{name}: initial dependencies given, not an InitialUnknown"
                ));
            }
            for k in *knowns {
                match self.by_name(k) {
                    Some(w)
                        if w.causality == Causality::Input || w.initial == Some(Initial::Exact) => {
                    }
                    _ => {
                        return Err(format!(
                            "{name}: depends at initialization on '{k}', not an input or an \
                             exact parameter"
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
