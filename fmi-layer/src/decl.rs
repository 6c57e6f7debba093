//! The one way a model declares a variable: a causality constructor, then
//! optional attributes, then, last, the type with its unit, start value and
//! accessor (last, so that the closures' model type is inferred from the
//! table's type).
//!
//! ```
//! use fmi_layer::decl::{input, local, output, parameter};
//! use fmi_layer::{Access, Variable, field};
//! struct M { k: f64, u: f64, x: f64, n: i32 }
//! static VARIABLES: &[Variable<M>] = &[
//!     parameter("k", "Gain (>= 0)").min(0.0).tunable().real("1/s", 2.0, field!(k)),
//!     input("u", "Input").real("1", 0.0, field!(u)),
//!     output("x", "State").depends_on(&["u"]).real_out("1", |m| m.x),
//!     output("n", "Steps taken").discrete().integer_out(|m| m.n),
//!     local("ku", "Rate k*u, for plotting").real_out("1/s", |m| m.k * m.u),
//! ];
//! ```
//!
//! The value reference of a variable is its position in the table, so it
//! is never written down and cannot disagree with the table. The layer
//! derives everything else from these declarations: dispatch, the XML, the
//! docs, the GUID, start values ([`crate::fresh`]) and the variables'
//! part of a serialized FMU state ([`crate::save`], [`crate::load`]).

use crate::table::{Causality, DisplayAs, EnumType, Initial, Kind, Variability, Variable};
use crate::units::DisplayUnit;

/// A variable's getter and setter.
pub struct Access<M, T> {
    /// Reads the variable's value from the model.
    pub get: fn(&M) -> T,
    /// Writes the variable's value into the model.
    pub set: fn(&mut M, T),
}

/// An [`Access`] to a plain field (or place) of the model:
/// `field!(params.B)`, `field!(x_start[0])`.
#[macro_export]
macro_rules! field {
    ($($place:tt)+) => {
        $crate::Access {
            get: |m| m.$($place)+,
            set: |m, v| m.$($place)+ = v,
        }
    };
}

/// Name, description, causality and attributes of a variable, before its type.
#[derive(Clone, Copy)]
pub struct Decl {
    name: &'static str,
    description: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    min: Option<f64>,
    max: Option<f64>,
    nominal: Option<f64>,
    display: DisplayAs,
    depends_on: &'static [&'static str],
    initial_depends_on: Option<&'static [&'static str]>,
    derivative_of: Option<&'static str>,
}

const fn decl(
    name: &'static str,
    description: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
) -> Decl {
    Decl {
        name,
        description,
        causality,
        variability,
        initial,
        min: None,
        max: None,
        nominal: None,
        display: DisplayAs::UnitDefault,
        depends_on: &[],
        initial_depends_on: None,
        derivative_of: None,
    }
}

/// A parameter (`fixed`, `initial="exact"`); `.tunable()` makes it tunable.
pub const fn parameter(name: &'static str, description: &'static str) -> Decl {
    decl(
        name,
        description,
        Causality::Parameter,
        Variability::Fixed,
        Some(Initial::Exact),
    )
}

/// A continuous input (`.discrete()` for a discrete one).
pub const fn input(name: &'static str, description: &'static str) -> Decl {
    decl(
        name,
        description,
        Causality::Input,
        Variability::Continuous,
        None,
    )
}

/// A continuous output, `initial="calculated"` (`.discrete()` for a
/// discrete one, `.depends_on(..)` for direct feedthrough).
pub const fn output(name: &'static str, description: &'static str) -> Decl {
    decl(
        name,
        description,
        Causality::Output,
        Variability::Continuous,
        Some(Initial::Calculated),
    )
}

/// A continuous local (`initial="calculated"`, `.discrete()` for a
/// discrete one): an internal quantity the model computes, such as a force
/// exposed for plotting, that the master reads through the getters but
/// cannot set, and that ModelStructure does not list. Its type is a
/// read-only one (`real_out`, `integer_out`, `boolean_out`).
pub const fn local(name: &'static str, description: &'static str) -> Decl {
    decl(
        name,
        description,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
    )
}

/// The derivative of the continuous state `state` (Model Exchange): a
/// continuous local, `initial="calculated"`, with `derivative=` the state's
/// index in FMI 2.0's XML and its value reference in FMI 3.0's.
/// `.depends_on(..)` names the states and inputs it depends on (FMI 2.0's
/// `<Derivatives>`, FMI 3.0's `<ContinuousStateDerivative>`). One per
/// state; their order is the order of the state vector.
pub const fn derivative(
    name: &'static str,
    description: &'static str,
    state: &'static str,
) -> Decl {
    let mut d = decl(
        name,
        description,
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Calculated),
    );
    d.derivative_of = Some(state);
    d
}

/// A fixed calculated parameter (`initial="calculated"`).
pub const fn calculated_parameter(name: &'static str, description: &'static str) -> Decl {
    decl(
        name,
        description,
        Causality::CalculatedParameter,
        Variability::Fixed,
        Some(Initial::Calculated),
    )
}

impl Decl {
    const fn with<M>(self, kind: Kind<M>) -> Variable<M> {
        Variable {
            name: self.name,
            description: self.description,
            causality: self.causality,
            variability: self.variability,
            initial: self.initial,
            kind,
            depends_on: self.depends_on,
            initial_depends_on: self.initial_depends_on,
            derivative_of: self.derivative_of,
        }
    }

    const fn real_kind<M>(
        &self,
        unit: &'static str,
        start: Option<f64>,
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    ) -> Kind<M> {
        Kind::Real {
            unit,
            display: self.display,
            start,
            min: self.min,
            max: self.max,
            nominal: self.nominal,
            get,
            set,
        }
    }

    const fn int_bound(x: Option<f64>) -> Option<i32> {
        match x {
            Some(x) => Some(x as i32),
            None => None,
        }
    }

    const fn unbounded(&self) {
        assert!(
            self.min.is_none() && self.max.is_none(),
            "min/max on a Boolean or Enumeration"
        );
        self.not_displayed();
    }

    const fn not_displayed(&self) {
        assert!(
            matches!(self.display, DisplayAs::UnitDefault),
            "a display unit on a variable that is not a Real"
        );
    }

    /// A settable Real with its start value.
    pub const fn real<M>(self, unit: &'static str, start: f64, a: Access<M, f64>) -> Variable<M> {
        self.with(self.real_kind(unit, Some(start), a.get, Some(a.set)))
    }

    /// A read-only Real (an output, a local or a calculated parameter).
    pub const fn real_out<M>(self, unit: &'static str, get: fn(&M) -> f64) -> Variable<M> {
        self.with(self.real_kind(unit, None, get, None))
    }

    /// A settable Integer with its start value.
    pub const fn integer<M>(self, start: i32, a: Access<M, i32>) -> Variable<M> {
        self.not_displayed();
        self.with(Kind::Integer {
            start: Some(start),
            min: Self::int_bound(self.min),
            max: Self::int_bound(self.max),
            get: a.get,
            set: Some(a.set),
        })
    }

    /// A read-only Integer.
    pub const fn integer_out<M>(self, get: fn(&M) -> i32) -> Variable<M> {
        self.not_displayed();
        self.with(Kind::Integer {
            start: None,
            min: Self::int_bound(self.min),
            max: Self::int_bound(self.max),
            get,
            set: None,
        })
    }

    /// A settable Boolean with its start value.
    pub const fn boolean<M>(self, start: bool, a: Access<M, bool>) -> Variable<M> {
        self.unbounded();
        self.with(Kind::Boolean {
            start: Some(start),
            get: a.get,
            set: Some(a.set),
        })
    }

    /// A read-only Boolean.
    pub const fn boolean_out<M>(self, get: fn(&M) -> bool) -> Variable<M> {
        self.unbounded();
        self.with(Kind::Boolean {
            start: None,
            get,
            set: None,
        })
    }

    /// A settable Enumeration; `start` is an item number (from 1).
    pub const fn enumeration<M>(
        self,
        ty: &'static EnumType,
        start: i32,
        a: Access<M, i32>,
    ) -> Variable<M> {
        self.unbounded();
        self.with(Kind::Enumeration {
            ty,
            start: Some(start),
            get: a.get,
            set: Some(a.set),
        })
    }
}

/// Optional attributes, in any order before the type.
impl Decl {
    /// The lower bound of a Real or Integer (checked by the layer).
    pub const fn min(mut self, x: f64) -> Self {
        self.min = Some(x);
        self
    }

    /// The upper bound of a Real or Integer (checked by the layer).
    pub const fn max(mut self, x: f64) -> Self {
        self.max = Some(x);
        self
    }

    /// `nominal` of a Real (states and inputs: the magnitude a master's
    /// error control and scaling use).
    pub const fn nominal(mut self, x: f64) -> Self {
        self.nominal = Some(x);
        self
    }

    /// The display unit of a Real, instead of its unit's default
    /// ([`crate::units::display_unit`]): `.display_unit(units::KN)`. The
    /// XML defines it under the unit's `<Unit>`.
    pub const fn display_unit(mut self, d: DisplayUnit) -> Self {
        self.display = DisplayAs::Declared(d);
        self
    }

    /// No display unit for a Real, even where its unit has a default: the
    /// value is shown in its unit.
    pub const fn no_display_unit(mut self) -> Self {
        self.display = DisplayAs::Unit;
        self
    }

    /// `variability="tunable"`: a parameter the master may change between
    /// steps (checked by `Model::retune`), or a calculated parameter that
    /// follows tunable ones.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// `variability="discrete"` (inputs, outputs and locals).
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// The inputs an output depends on directly (its dependencies in
    /// ModelStructure's outputs, FMI 2.0's `<Outputs>` and FMI 3.0's
    /// `<Output>`; in Model Exchange also states), or the states and inputs a
    /// derivative depends on (FMI 2.0's `<Derivatives>`, FMI 3.0's
    /// `<ContinuousStateDerivative>`).
    pub const fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = inputs;
        self
    }

    /// The variables an initial unknown depends on (FMI 2.0's
    /// `<InitialUnknowns>` and FMI 3.0's `<InitialUnknown>` dependencies, for
    /// example an output on its `*_start` parameter).
    pub const fn initial_depends_on(mut self, vars: &'static [&'static str]) -> Self {
        self.initial_depends_on = Some(vars);
        self
    }
}

/// Name lists joined at compile time, for dependency lists that share
/// groups of names: `names!(INPUTS, &["lambda"], DESIGN)` is a
/// `&'static [&'static str]` with the names of each part in order.
///
/// ```
/// const INPUTS: &[&str] = &["u", "d"];
/// const KNOWNS: &[&str] = fmi_layer::names!(INPUTS, &["k", "x_start"]);
/// assert_eq!(KNOWNS, ["u", "d", "k", "x_start"]);
/// ```
#[macro_export]
macro_rules! names {
    ($($part:expr),+ $(,)?) => {{
        const PARTS: &[&[&str]] = &[$($part),+];
        &$crate::decl::join::<{ $crate::decl::joined_len(PARTS) }>(PARTS)
    }};
}

/// The number of names in `parts` (for [`names!`]).
#[doc(hidden)]
pub const fn joined_len(parts: &[&[&str]]) -> usize {
    let (mut n, mut i) = (0, 0);
    while i < parts.len() {
        n += parts[i].len();
        i += 1;
    }
    n
}

/// The names of `parts` in order, as one array of `N` (for [`names!`]).
#[doc(hidden)]
pub const fn join<const N: usize>(parts: &[&[&'static str]]) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut k, mut i) = (0, 0);
    while i < parts.len() {
        let mut j = 0;
        while j < parts[i].len() {
            out[k] = parts[i][j];
            k += 1;
            j += 1;
        }
        i += 1;
    }
    assert!(k == N, "join: N is not the number of names");
    out
}
