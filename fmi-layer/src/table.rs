//! The static variable table: one per model, the single source of truth for
//! value-reference dispatch, `modelDescription.xml` and the documentation.
//! The same table serves FMI 2.0 and FMI 3.0: its attributes are the ones
//! both standards share, and its types FMI 2.0's, which the FMI 3.0 front
//! maps (Real is Float64, Integer Int32, Enumeration Int64).

use crate::units::{DisplayUnit, display_unit};

/// `causality` of a scalar variable (the values FMI 2.0 and FMI 3.0 share).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`: set by the master, fixed or tunable.
    Parameter,
    /// `calculatedParameter`: computed from parameters at initialization.
    CalculatedParameter,
    /// `input`: set by the master, between steps too.
    Input,
    /// `output`: computed by the model, read by the master.
    Output,
    /// `local`: computed by the model, for inspection only (states,
    /// derivatives, internals).
    Local,
}

/// `variability` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// `constant`: never changes.
    Constant,
    /// `fixed`: set before initialization, fixed after it.
    Fixed,
    /// `tunable`: may change between steps (or events), which calls
    /// [`crate::Model::retune`].
    Tunable,
    /// `discrete`: changes only at events (in Co-Simulation, at steps).
    Discrete,
    /// `continuous`: may change at any time (Reals only).
    Continuous,
}

/// `initial` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: the start value is the value at initialization.
    Exact,
    /// `approx`: the start value is an iteration's guess.
    Approx,
    /// `calculated`: the model computes it at initialization (no start value).
    Calculated,
}

/// A unit with its SI base-unit exponents `[kg, m, s, A]`. `base` is `None`
/// where the exponents are not integers (the `<BaseUnit>` of FMI 2.0 and
/// FMI 3.0 cannot say Pa^-1/2), in which case the XML declares the unit by
/// name only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    /// The unit's symbol, as variables name it (`"Pa"`, `"m3/s"`).
    pub name: &'static str,
    /// The exponents of kg, m, s and A, or `None` if they are not integers.
    pub base: Option<[i32; 4]>,
}

/// An `<EnumerationType>`: items are numbered 1, 2, … in order.
#[derive(Debug, Clone, Copy)]
pub struct EnumType {
    /// The type's name, which an Enumeration variable declares.
    pub name: &'static str,
    /// What the type stands for.
    pub description: &'static str,
    /// `(name, description)` of each item, the first numbered 1.
    pub items: &'static [(&'static str, &'static str)],
}

/// The `displayUnit` of a Real.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DisplayAs {
    /// Its unit's default ([`crate::units::display_unit`]), if it has one.
    UnitDefault,
    /// None: the value is shown in its unit.
    Unit,
    /// This display unit.
    Declared(DisplayUnit),
}

/// Type, accessors and attributes of one variable. A `set` of `None`
/// makes the variable read-only (outputs, locals, calculated parameters).
pub enum Kind<M> {
    /// A Real: fmi2Real in FMI 2.0, Float64 in FMI 3.0.
    Real {
        /// Its unit's symbol (one of [`ModelInfo::units`]).
        unit: &'static str,
        /// Which display unit it is shown in.
        display: DisplayAs,
        /// `start`, applied by [`crate::fresh`].
        start: Option<f64>,
        /// `min`, checked when initialization ends and when the
        /// master sets it after.
        min: Option<f64>,
        /// `max`, checked like `min`.
        max: Option<f64>,
        /// `nominal`: the magnitude a master scales this variable by.
        nominal: Option<f64>,
        /// Reads the value from the model.
        get: fn(&M) -> f64,
        /// Writes the value into the model.
        set: Option<fn(&mut M, f64)>,
    },
    /// An Integer: fmi2Integer in FMI 2.0, Int32 in FMI 3.0.
    Integer {
        /// `start`, applied by [`crate::fresh`].
        start: Option<i32>,
        /// `min`, checked when initialization ends and when the
        /// master sets it after.
        min: Option<i32>,
        /// `max`, checked like `min`.
        max: Option<i32>,
        /// Reads the value from the model.
        get: fn(&M) -> i32,
        /// Writes the value into the model.
        set: Option<fn(&mut M, i32)>,
    },
    /// A Boolean: fmi2Boolean in FMI 2.0, fmi3Boolean in FMI 3.0.
    Boolean {
        /// `start`, applied by [`crate::fresh`].
        start: Option<bool>,
        /// Reads the value from the model.
        get: fn(&M) -> bool,
        /// Writes the value into the model.
        set: Option<fn(&mut M, bool)>,
    },
    /// An Enumeration, read and written through fmi2Get/SetInteger in
    /// FMI 2.0 and fmi3Get/SetInt64 in FMI 3.0.
    Enumeration {
        /// Its type, one of [`ModelInfo::enums`].
        ty: &'static EnumType,
        /// `start`: an item's number, applied by [`crate::fresh`].
        start: Option<i32>,
        /// Reads the item's number from the model.
        get: fn(&M) -> i32,
        /// Writes an item's number (checked to be one) into the model.
        set: Option<fn(&mut M, i32)>,
    },
}

/// A Real's declared attributes besides its start and accessors: what the
/// XML writes and the GUID hashes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RealAttrs {
    /// The unit's symbol.
    pub unit: &'static str,
    /// The display unit it is shown in, if any (the choice resolved).
    pub display_unit: Option<DisplayUnit>,
    /// `min`.
    pub min: Option<f64>,
    /// `max`.
    pub max: Option<f64>,
    /// `nominal`.
    pub nominal: Option<f64>,
}

impl<M> Kind<M> {
    /// The declared attributes of a Real; `None` for the other types.
    pub fn real_attrs(&self) -> Option<RealAttrs> {
        match *self {
            Kind::Real {
                unit,
                display,
                min,
                max,
                nominal,
                ..
            } => Some(RealAttrs {
                unit,
                display_unit: match display {
                    DisplayAs::UnitDefault => display_unit(unit),
                    DisplayAs::Unit => None,
                    DisplayAs::Declared(d) => Some(d),
                },
                min,
                max,
                nominal,
            }),
            _ => None,
        }
    }
}

/// The FMI 2.0 base type of a variable, as its C API sees it (an
/// Enumeration is an Integer there); FMI 3.0's types are the front's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    /// fmi2Get/SetReal.
    Real,
    /// fmi2Get/SetInteger: Integers and Enumerations.
    Integer,
    /// fmi2Get/SetBoolean.
    Boolean,
    /// fmi2Get/SetString (no variable of a table has it).
    String,
}

impl BaseType {
    /// The name as in the function names (`"Real"` of fmi2GetReal), for
    /// log messages.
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
    /// `name`, unique in the table.
    pub name: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `causality`.
    pub causality: Causality,
    /// `variability`.
    pub variability: Variability,
    /// `initial`, if declared (`None`: the standard's default for the
    /// causality and variability).
    pub initial: Option<Initial>,
    /// Its type, accessors and type-specific attributes.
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
    /// Its FMI 2.0 base type (see [`BaseType`]).
    pub fn base_type(&self) -> BaseType {
        match self.kind {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
        }
    }

    /// Whether the master may set it before initialization ends
    /// (`fmi2ExitInitializationMode`, `fmi3ExitInitializationMode`).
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

/// A variable's value reference (its table position) as a typed handle,
/// found by name once, at compile time, so that a model's code never
/// writes a position down:
///
/// ```
/// # use fmi_layer::decl::output;
/// # use fmi_layer::{Variable, Vr};
/// # struct M { x: f64 }
/// static VARIABLES: &[Variable<M>] = &[
///     output("x", "State").initial_depends_on(&[]).real_out("1", |m| m.x),
/// ];
/// const X: Vr = Vr::named(VARIABLES, "x");
/// assert_eq!(X, Vr(0));
/// ```
///
/// A name no variable has does not compile:
///
/// ```compile_fail
/// # use fmi_layer::decl::output;
/// # use fmi_layer::{Variable, Vr};
/// # struct M { x: f64 }
/// # static VARIABLES: &[Variable<M>] = &[
/// #     output("x", "State").initial_depends_on(&[]).real_out("1", |m| m.x),
/// # ];
/// const Y: Vr = Vr::named(VARIABLES, "y");
/// # fn main() { let _ = Y; }
/// ```
///
/// It is a pattern (`match Vr(u) { X => … }`); `Vr(u)` makes one of the
/// value reference `u` the C API passed, `.0` is the number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Vr(pub u32);

impl Vr {
    /// The value reference of the variable named `name` in `table`;
    /// panics (in a `const`: fails to compile) if there is none.
    pub const fn named<M>(table: &[Variable<M>], name: &str) -> Vr {
        let mut i = 0;
        while i < table.len() {
            if str_eq(table[i].name, name) {
                return Vr(i as u32);
            }
            i += 1;
        }
        panic!("Vr::named: no variable of this name in the table");
    }
}

impl From<Vr> for u32 {
    fn from(vr: Vr) -> u32 {
        vr.0
    }
}

/// `a == b`, in a `const fn`.
const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The body of most [`crate::Model::jacobian`]s: `partial(unknown, known)`
/// for every pair, row-major into `jac` (`unknowns.len()` rows of
/// `knowns.len()`), the value references as [`Vr`]s; the first error is
/// returned.
pub fn fill_jacobian(
    unknowns: &[u32],
    knowns: &[u32],
    jac: &mut [f64],
    mut partial: impl FnMut(Vr, Vr) -> Result<f64, String>,
) -> Result<(), String> {
    for (row, &u) in jac.chunks_mut(knowns.len().max(1)).zip(unknowns) {
        for (j, &k) in row.iter_mut().zip(knowns) {
            *j = partial(Vr(u), Vr(k))?;
        }
    }
    Ok(())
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
    /// `startTime`, in seconds.
    pub start_time: f64,
    /// `stopTime`, in seconds.
    pub stop_time: f64,
    /// `tolerance`: the relative tolerance a master's solver may use.
    pub tolerance: f64,
    /// `stepSize`: the communication step, in seconds.
    pub step_size: f64,
}

/// Everything the layer, the XML generator and the docs know about a model.
pub struct ModelInfo<M: 'static> {
    /// `modelName`: the model's name for people.
    pub model_name: &'static str,
    /// `modelIdentifier`: the name of the FMU's shared library, a C
    /// identifier.
    pub model_identifier: &'static str,
    /// `description` of the model.
    pub description: &'static str,
    /// `version` of the model.
    pub version: &'static str,
    /// The variables; a variable's value reference is its position.
    pub variables: &'static [Variable<M>],
    /// The units the variables name (`<UnitDefinitions>`).
    pub units: &'static [Unit],
    /// The enumeration types the variables name (`<TypeDefinitions>`).
    pub enums: &'static [&'static EnumType],
    /// Model-specific log categories, in addition to the layer's standard ones.
    pub log_categories: &'static [(&'static str, &'static str)],
    /// `<DefaultExperiment>`.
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

    /// The [`Vr`] of the variable named `name`; panics (in a `const`: fails
    /// to compile) if there is none: `const X: Vr = INFO.handle("x");`.
    pub const fn handle(&self, name: &str) -> Vr {
        Vr::named(self.variables, name)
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

    /// Checks the table's own consistency ([`ModelInfo::faults`]): `Err`
    /// holds every fault, joined by "; ".
    pub fn check(&self) -> Result<(), String> {
        let faults = self.faults();
        if faults.is_empty() {
            Ok(())
        } else {
            Err(faults.join("; "))
        }
    }

    /// Every fault of the table, each as `name: problem`, in table order
    /// after the model-wide ones: names are unique and not FMI 3.0's `time`;
    /// units, display units and enumeration types are declared and
    /// consistent; every causality/variability/initial combination is one
    /// FMI 2.0 and FMI 3.0 allow, with a start value where they need one
    /// and only there; bounds, nominals and start values agree; states,
    /// derivatives and the ModelStructure dependencies name variables that
    /// exist and may be named there. A table without faults is one the XML
    /// generator writes without an error.
    pub fn faults(&self) -> Vec<String> {
        let mut f = Vec::new();
        self.model_faults(&mut f);
        for (i, v) in self.variables.iter().enumerate() {
            let mut fault = |problem: String| f.push(format!("{}: {problem}", v.name));
            if v.name.is_empty() {
                fault("empty name".into());
            }
            if self.variables[..i].iter().any(|w| w.name == v.name) {
                fault("duplicate name".into());
            }
            if v.name == "time" {
                fault("the name of FMI 3.0's independent variable `time`".into());
            }
            if v.description.is_empty() {
                fault("no description".into());
            }
            self.kind_faults(v, &mut fault);
            combination_faults(v, &mut fault);
            self.state_faults(i, v, &mut fault);
            self.dependency_faults(v, &mut fault);
        }
        f
    }

    /// The faults of the model as a whole: its identifier, units,
    /// enumeration types, log categories, default experiment and size.
    fn model_faults(&self, f: &mut Vec<String>) {
        let id = self.model_identifier;
        let c_name = id
            .chars()
            .enumerate()
            .all(|(i, c)| c == '_' || c.is_ascii_alphabetic() || (i > 0 && c.is_ascii_digit()));
        if id.is_empty() || !c_name {
            f.push(format!(
                "model identifier '{id}': not a C identifier (it names the binary and the functions)"
            ));
        }
        for (i, u) in self.units.iter().enumerate() {
            if self.units[..i].iter().any(|w| w.name == u.name) {
                f.push(format!("unit '{}': declared twice", u.name));
            }
        }
        for (i, e) in self.enums.iter().enumerate() {
            if self.enums[..i].iter().any(|w| w.name == e.name) {
                f.push(format!("enumeration '{}': declared twice", e.name));
            }
            if e.items.is_empty() {
                f.push(format!("enumeration '{}': no items", e.name));
            }
            for (j, (item, _)) in e.items.iter().enumerate() {
                if e.items[..j].iter().any(|(w, _)| w == item) {
                    f.push(format!("enumeration '{}': item '{item}' twice", e.name));
                }
            }
        }
        let categories: Vec<&str> = self.all_log_categories().map(|(n, _)| n).collect();
        for (i, c) in categories.iter().enumerate() {
            if categories[..i].contains(c) {
                f.push(format!("log category '{c}': declared twice"));
            }
        }
        let d = self.default_experiment;
        let finite = [d.start_time, d.stop_time, d.tolerance, d.step_size]
            .iter()
            .all(|x| x.is_finite());
        if !finite || d.stop_time <= d.start_time || d.tolerance <= 0.0 || d.step_size <= 0.0 {
            f.push(format!(
                "default experiment: startTime {} < stopTime {}, tolerance {} > 0 and \
                 stepSize {} > 0 must hold (all finite)",
                d.start_time, d.stop_time, d.tolerance, d.step_size
            ));
        }
        // FMI 3.0's `time` has the value reference just above every position.
        if self.variables.len() as u64 > u64::from(crate::fmi3::TIME_VR) {
            f.push(format!(
                "{} variables: a table position reaches the value reference of `time`",
                self.variables.len()
            ));
        }
    }

    /// The faults of a variable's type: its unit, display unit, bounds,
    /// nominal, start and enumeration type.
    fn kind_faults(&self, v: &Variable<M>, fault: &mut impl FnMut(String)) {
        match &v.kind {
            Kind::Real {
                unit,
                start,
                min,
                max,
                nominal,
                ..
            } => {
                if !self.units.iter().any(|u| u.name == *unit) {
                    fault(format!("unit '{unit}' not declared"));
                }
                if start.is_some_and(|s| !s.is_finite()) {
                    fault("non-finite start".into());
                }
                if min.is_some_and(f64::is_nan) || max.is_some_and(f64::is_nan) {
                    fault("min or max is NaN".into());
                }
                bound_faults(*start, *min, *max, fault);
                if let Some(n) = nominal.filter(|n| !(n.is_finite() && *n > 0.0)) {
                    fault(format!("nominal {n} is not finite and > 0"));
                }
                self.display_unit_faults(v, unit, fault);
            }
            Kind::Integer {
                start, min, max, ..
            } => bound_faults(*start, *min, *max, fault),
            Kind::Enumeration { ty, start, .. } => {
                if !self.enums.iter().any(|e| e.name == ty.name) {
                    fault(format!("enumeration '{}' not declared", ty.name));
                }
                if let Some(s) = start.filter(|&s| s < 1 || s as usize > ty.items.len()) {
                    fault(format!("start {s} out of the enumeration"));
                }
            }
            Kind::Boolean { .. } => {}
        }
    }

    /// The faults of a Real's display unit: a name, a finite non-zero factor
    /// and a finite offset, and the same factor and offset as every other
    /// display unit of that name for the same unit (the XML defines each
    /// once, under its `<Unit>`).
    fn display_unit_faults(&self, v: &Variable<M>, unit: &str, fault: &mut impl FnMut(String)) {
        let Some(d) = v.kind.real_attrs().and_then(|r| r.display_unit) else {
            return;
        };
        if d.name.is_empty() {
            fault("display unit with an empty name".into());
        }
        if !(d.factor.is_finite() && d.factor != 0.0 && d.offset.is_finite()) {
            fault(format!(
                "display unit '{}': factor {} and offset {} must be finite, the factor non-zero",
                d.name, d.factor, d.offset
            ));
        }
        let clash = self
            .display_units(unit)
            .find(|e| e.name == d.name && (e.factor, e.offset) != (d.factor, d.offset));
        if let Some(e) = clash {
            fault(format!(
                "display unit '{}' of '{unit}': factor {} offset {}, but elsewhere factor {} offset {}",
                d.name, d.factor, d.offset, e.factor, e.offset
            ));
        }
    }

    /// The display units of `unit`, each name once (its first definition):
    /// the unit's default ([`crate::units::display_unit`]), then those the
    /// Reals of that unit are shown in, in table order. The XML's
    /// `<DisplayUnit>` elements.
    pub fn display_units<'a>(&'a self, unit: &'a str) -> impl Iterator<Item = DisplayUnit> + 'a {
        let used = self
            .variables
            .iter()
            .filter_map(move |v| match v.kind.real_attrs() {
                Some(r) if r.unit == unit => r.display_unit,
                _ => None,
            });
        let all = display_unit(unit).into_iter().chain(used);
        let mut seen: Vec<&'static str> = Vec::new();
        all.filter(move |d| {
            let new = !seen.contains(&d.name);
            seen.push(d.name);
            new
        })
    }

    /// The faults of a state derivative and of a state: what each may be,
    /// and one derivative per state.
    fn state_faults(&self, i: usize, v: &Variable<M>, fault: &mut impl FnMut(String)) {
        if let Some(x) = v.derivative_of {
            match self.by_name(x) {
                Some(w)
                    if w.variability == Variability::Continuous
                        && w.base_type() == BaseType::Real
                        && w.derivative_of.is_none()
                        && matches!(w.causality, Causality::Output | Causality::Local) => {}
                Some(_) => fault(format!(
                    "derivative of '{x}', not a continuous Real output or local"
                )),
                None => fault(format!("derivative of '{x}', no such variable")),
            }
            if v.causality != Causality::Local || v.variability != Variability::Continuous {
                fault("a derivative must be a continuous local".into());
            }
            if self.variables[..i]
                .iter()
                .any(|w| w.derivative_of == Some(x))
            {
                fault(format!("'{x}' has two derivatives"));
            }
        }
    }

    /// Whether the variable named `name` is a continuous state.
    fn is_state_named(&self, name: &str) -> bool {
        self.variables.iter().any(|w| w.derivative_of == Some(name))
    }

    /// Whether `v` is an InitialUnknown of ModelStructure: as
    /// [`Variable::is_initial_unknown`] says, or a state with `initial`
    /// approx or calculated.
    fn is_initial_unknown_in_table(&self, v: &Variable<M>) -> bool {
        v.is_initial_unknown()
            || (self.is_state_named(v.name)
                && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
    }

    /// The faults of the ModelStructure dependencies: `depends_on` only on
    /// outputs and derivatives, naming inputs and states once each;
    /// `initial_depends_on` exactly on the InitialUnknowns, naming inputs
    /// and exact variables once each.
    fn dependency_faults(&self, v: &Variable<M>, fault: &mut impl FnMut(String)) {
        let structured = v.causality == Causality::Output || v.derivative_of.is_some();
        if !structured && !v.depends_on.is_empty() {
            fault("depends_on given, but neither an output nor a derivative".into());
        }
        for (j, d) in v.depends_on.iter().enumerate() {
            if v.depends_on[..j].contains(d) {
                fault(format!("depends on '{d}' twice"));
            }
            match self.by_name(d) {
                Some(w) if w.causality == Causality::Input => {}
                Some(_) if self.is_state_named(d) => {}
                Some(_) => fault(format!("depends on '{d}', neither an input nor a state")),
                None => fault(format!("depends on '{d}', no such variable")),
            }
        }
        // ModelStructure <InitialUnknowns>: every InitialUnknown declares
        // the knowns it depends on, since a master reads a missing
        // `dependencies` attribute as "depends on every known".
        let unknown = self.is_initial_unknown_in_table(v);
        let Some(knowns) = v.initial_depends_on else {
            if unknown {
                fault("InitialUnknown without initial_depends_on".into());
            }
            return;
        };
        if !unknown {
            fault("initial dependencies given, not an InitialUnknown".into());
        }
        for (j, k) in knowns.iter().enumerate() {
            if knowns[..j].contains(k) {
                fault(format!("depends at initialization on '{k}' twice"));
            }
            match self.by_name(k) {
                Some(w) if w.causality == Causality::Input || w.initial == Some(Initial::Exact) => {
                }
                Some(_) => fault(format!(
                    "depends at initialization on '{k}', not an input or an exact parameter"
                )),
                None => fault(format!(
                    "depends at initialization on '{k}', no such variable"
                )),
            }
        }
    }
}

/// A start value outside `[min, max]`, or `min > max`.
fn bound_faults<T: PartialOrd + std::fmt::Display + Copy>(
    start: Option<T>,
    min: Option<T>,
    max: Option<T>,
    fault: &mut impl FnMut(String),
) {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            fault(format!("min {lo} > max {hi}"));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            fault(format!("start {s} outside [min, max]"));
        }
    }
}

/// The combinations of FMI 2.0, section 2.2.7 (table of valid combinations,
/// with the rules for `initial`; FMI 3.0's table is the same for these
/// causalities), and whether a start value is given exactly where one is
/// needed.
fn combination_faults<M>(v: &Variable<M>, fault: &mut impl FnMut(String)) {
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
        (C::Output | C::Local, Some(I::Exact)) => true,
        (C::Output | C::Local, Some(I::Calculated | I::Approx)) => {
            // Constants are exact; a fixed or tunable local is not exact.
            v.variability != V::Constant
        }
        _ => false,
    };
    let local_exact_fixed = v.causality == C::Local
        && matches!(v.variability, V::Fixed | V::Tunable)
        && v.initial == Some(I::Exact);
    if !ok_var || !ok_init || local_exact_fixed {
        fault(format!(
            "invalid causality/variability/initial combination ({:?}, {:?}, {:?})",
            v.causality, v.variability, v.initial
        ));
    }
    let needs_start = matches!(v.initial, Some(I::Exact | I::Approx)) || v.causality == C::Input;
    let has_start = v.start_text().is_some();
    if needs_start != has_start {
        fault(format!(
            "start value {} but initial/causality says {}",
            if has_start { "given" } else { "missing" },
            if needs_start { "required" } else { "forbidden" }
        ));
    }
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

impl DefaultExperiment {
    /// A run from t = 0 to `stop_time` at `tolerance`, in communication
    /// steps of `step_size`.
    pub const fn from_zero(stop_time: f64, tolerance: f64, step_size: f64) -> Self {
        DefaultExperiment {
            start_time: 0.0,
            stop_time,
            tolerance,
            step_size,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decl::{derivative, input, output, parameter};
    use crate::field;

    #[derive(Clone)]
    struct M {
        k: f64,
        u: f64,
        x: f64,
    }

    const UNITS: &[Unit] = &[Unit {
        name: "1",
        base: Some([0, 0, 0, 0]),
    }];

    const fn info(variables: &'static [Variable<M>]) -> ModelInfo<M> {
        ModelInfo {
            model_name: "M",
            model_identifier: "M",
            description: "test table",
            version: "1",
            variables,
            units: UNITS,
            enums: &[],
            log_categories: &[],
            default_experiment: DefaultExperiment::from_zero(1.0, 1e-6, 0.1),
        }
    }

    static GOOD: &[Variable<M>] = &[
        parameter("k", "gain").real("1", 1.0, field!(k)),
        input("u", "input").real("1", 0.0, field!(u)),
        output("x", "state")
            .depends_on(&["u"])
            .initial_depends_on(&["k"])
            .real_out("1", |m| m.x),
        derivative("der(x)", "its derivative", "x")
            .depends_on(&["x", "u"])
            .initial_depends_on(&["k", "u"])
            .real_out("1", |m| m.k * m.u),
    ];

    #[test]
    fn a_consistent_table_has_no_faults() {
        assert_eq!(info(GOOD).faults(), Vec::<String>::new());
        assert_eq!(info(GOOD).check(), Ok(()));
    }

    static TWO_FAULTS: &[Variable<M>] = &[
        parameter("k", "gain").real("N", 1.0, field!(k)),
        output("x", "state")
            .depends_on(&["v"])
            .initial_depends_on(&[])
            .real_out("1", |m| m.x),
    ];

    #[test]
    fn every_fault_is_reported_by_name() {
        let faults = info(TWO_FAULTS).faults();
        assert_eq!(
            faults,
            [
                "k: unit 'N' not declared",
                "x: depends on 'v', no such variable"
            ]
        );
        assert_eq!(
            info(TWO_FAULTS).check(),
            Err("k: unit 'N' not declared; x: depends on 'v', no such variable".to_string())
        );
    }

    static MANY_FAULTS: &[Variable<M>] = &[
        parameter("k", "")
            .min(2.0)
            .max(1.0)
            .real("1", 0.5, field!(k)),
        parameter("k", "again").real("1", 1.0, field!(k)),
        output("time", "a clash with FMI 3.0's time")
            .depends_on(&["k", "u", "u"])
            .real_out("1", |m| m.x),
        input("u", "input")
            .initial_depends_on(&["nope"])
            .real("1", 0.0, field!(u)),
        derivative("der(u)", "of an input", "u").real_out("1", |m| m.u),
    ];

    #[test]
    fn faults_of_structure_and_attributes_are_all_found() {
        let faults = info(MANY_FAULTS).faults();
        let expected = [
            "k: no description",
            "k: min 2 > max 1",
            "k: start 0.5 outside [min, max]",
            "k: duplicate name",
            "time: the name of FMI 3.0's independent variable `time`",
            "time: depends on 'u' twice",
            "time: depends on 'k', neither an input nor a state",
            "time: InitialUnknown without initial_depends_on",
            "u: initial dependencies given, not an InitialUnknown",
            "u: depends at initialization on 'nope', no such variable",
            "der(u): derivative of 'u', not a continuous Real output or local",
            "der(u): InitialUnknown without initial_depends_on",
        ];
        for e in expected {
            assert!(faults.iter().any(|f| f == e), "{e:?} not in {faults:#?}");
        }
        assert_eq!(faults.len(), expected.len(), "{faults:#?}");
    }

    const UNITS_M: &[Unit] = &[
        Unit {
            name: "1",
            base: Some([0, 0, 0, 0]),
        },
        Unit {
            name: "m",
            base: Some([0, 1, 0, 0]),
        },
    ];

    /// A display unit "mm" that is not the default's, one that is not a
    /// number, and one that is defined twice.
    static DISPLAY_FAULTS: &[Variable<M>] = &[
        parameter("k", "gain")
            .display_unit(crate::units::DisplayUnit {
                name: "mm",
                factor: 1e2,
                offset: 0.0,
            })
            .real("m", 1.0, field!(k)),
        input("u", "input")
            .display_unit(crate::units::DisplayUnit {
                name: "cm",
                factor: f64::INFINITY,
                offset: 0.0,
            })
            .real("m", 0.0, field!(u)),
        output("x", "state")
            .initial_depends_on(&[])
            .display_unit(crate::units::DisplayUnit {
                name: "cm",
                factor: 1e2,
                offset: 0.0,
            })
            .real_out("m", |m| m.x),
    ];

    #[test]
    fn display_units_must_be_numbers_and_agree() {
        let mut i = info(DISPLAY_FAULTS);
        i.units = UNITS_M;
        let faults = i.faults();
        assert_eq!(faults.len(), 3, "{faults:#?}");
        assert!(faults[0].starts_with("k: display unit 'mm' of 'm': factor 100"));
        assert!(faults[1].starts_with("u: display unit 'cm': factor inf"));
        assert!(faults[2].starts_with("x: display unit 'cm' of 'm': factor 100"));
        // Defined once each, the default first.
        let names: Vec<_> = i.display_units("m").map(|d| d.name).collect();
        assert_eq!(names, ["mm", "cm"]);
        assert_eq!(i.display_units("1").count(), 0);
    }

    #[test]
    fn handles_are_found_by_name_and_fill_the_jacobian_row_major() {
        const DER_X: Vr = Vr::named(GOOD, "der(x)");
        assert_eq!(DER_X, Vr(3));
        assert_eq!(info(GOOD).handle("u"), Vr(1));
        assert_eq!(u32::from(DER_X), 3);
        let named = std::panic::catch_unwind(|| Vr::named(GOOD, "y"));
        assert!(named.is_err(), "no variable y");
        let mut jac = [0.0; 6];
        let partial = |u: Vr, k: Vr| Ok(f64::from(10 * u.0 + k.0));
        fill_jacobian(&[2, 3], &[0, 1, 2], &mut jac, partial).unwrap();
        assert_eq!(jac, [20.0, 21.0, 22.0, 30.0, 31.0, 32.0]);
        let refuse = |u: Vr, k: Vr| match (u, k) {
            (DER_X, Vr(1)) => Err("no partial of der(x) by u".to_string()),
            _ => Ok(1.0),
        };
        let e = fill_jacobian(&[2, 3], &[0, 1], &mut jac[..4], refuse).unwrap_err();
        assert_eq!(e, "no partial of der(x) by u");
    }

    #[test]
    fn model_wide_faults_are_found() {
        let mut i = info(GOOD);
        i.model_identifier = "2M";
        i.default_experiment.step_size = 0.0;
        let faults = i.faults();
        assert_eq!(faults.len(), 2, "{faults:#?}");
        assert!(faults[0].starts_with("model identifier '2M'"), "{faults:?}");
        assert!(faults[1].starts_with("default experiment"), "{faults:?}");
    }

    static FAULTY: ModelInfo<M> = info(TWO_FAULTS);

    impl crate::Model for M {
        fn info() -> &'static ModelInfo<Self> {
            &FAULTY
        }
        fn blank() -> Self {
            M {
                k: 0.0,
                u: 0.0,
                x: 0.0,
            }
        }
        fn initialize(&mut self, _: &mut dyn crate::Log) -> Result<(), String> {
            Ok(())
        }
        fn do_step(
            &mut self,
            _: f64,
            _: f64,
            _: &mut dyn crate::Log,
        ) -> Result<(), crate::StepError> {
            Ok(())
        }
        fn save_state(&self, _: &mut crate::Writer) {}
        fn load_state(&mut self, _: &mut crate::Reader) -> Result<(), String> {
            Ok(())
        }
    }

    #[test]
    fn assert_table_ok_lists_every_fault_one_per_line() {
        let panic = std::panic::catch_unwind(crate::assert_table_ok::<M>).unwrap_err();
        let text = panic.downcast_ref::<String>().unwrap();
        assert_eq!(
            text,
            "the variable table of M has 2 fault(s):\n\
             k: unit 'N' not declared\n\
             x: depends on 'v', no such variable"
        );
    }
}
