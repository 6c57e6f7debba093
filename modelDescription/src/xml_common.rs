//! What the FMI 2.0 (`xml.rs`) and FMI 3.0 (`xml3.rs`) writers share: the
//! quick-xml helpers, the root's common attributes, the interface elements,
//! the sections both versions spell alike (units, log categories, default
//! experiment), a variable's attributes, and ModelStructure's unknowns with
//! their dependencies as value references (FMI 2.0 writes them as indices).

use crate::lower_camel;
use fmi_layer::Model;
use fmi_layer::table::{Causality, EnumType, Initial, Kind, ModelInfo, Variable, fmt_real};
use fmi_layer::units::display_unit;
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

pub(crate) type W = Writer<Vec<u8>>;
pub(crate) type Attrs = Vec<(&'static str, String)>;

/// A writer indenting by two spaces, with the XML declaration written.
pub(crate) fn writer() -> std::io::Result<W> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    Ok(w)
}

/// The document's text, ending with a newline.
pub(crate) fn finish(w: W) -> std::io::Result<String> {
    let mut out = String::from_utf8(w.into_inner()).map_err(std::io::Error::other)?;
    out.push('\n');
    Ok(out)
}

pub(crate) fn start(
    w: &mut W,
    name: &str,
    attrs: &[(&str, String)],
    empty: bool,
) -> std::io::Result<()> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    let ev = if empty {
        Event::Empty(e)
    } else {
        Event::Start(e)
    };
    w.write_event(ev)
}

pub(crate) fn end(w: &mut W, name: &str) -> std::io::Result<()> {
    w.write_event(Event::End(BytesEnd::new(name)))
}

pub(crate) fn s(x: impl ToString) -> String {
    x.to_string()
}

/// The `license` attribute: the expression and where the texts are.
fn license() -> String {
    format!(
        "{}; texts in documentation/licenses/",
        crate::licenses::LICENSE
    )
}

/// The root element's attributes, in order, with the version's identity
/// attribute (`guid` in FMI 2.0, `instantiationToken` in FMI 3.0, both the
/// table's GUID) third.
pub(crate) fn root<M: Model>(
    info: &ModelInfo<M>,
    fmi_version: &str,
    identity: &'static str,
    tool: &str,
    date: &str,
) -> Attrs {
    vec![
        ("fmiVersion", s(fmi_version)),
        ("modelName", s(info.model_name)),
        (identity, fmi_layer::guid(info)),
        ("description", s(info.description)),
        ("version", s(info.version)),
        ("copyright", s(crate::licenses::COPYRIGHT)),
        ("license", license()),
        ("generationTool", s(tool)),
        ("generationDateAndTime", s(date)),
        ("variableNamingConvention", s("structured")),
    ]
}

/// An empty `<ModelExchange>` or `<CoSimulation>`: the model identifier,
/// the flag lists in order, then each of `directional` set to
/// `Model::PROVIDES_DIRECTIONAL_DERIVATIVE`.
pub(crate) fn interface<M: Model>(
    w: &mut W,
    element: &str,
    info: &ModelInfo<M>,
    flags: &[&[(&'static str, &str)]],
    directional: &[&'static str],
) -> std::io::Result<()> {
    let mut a = vec![("modelIdentifier", s(info.model_identifier))];
    a.extend(flags.iter().flat_map(|f| f.iter()).map(|(k, v)| (*k, s(v))));
    a.extend(
        directional
            .iter()
            .map(|k| (*k, s(M::PROVIDES_DIRECTIONAL_DERIVATIVE))),
    );
    start(w, element, &a, true)
}

/// `<UnitDefinitions>`: each unit with its `<BaseUnit>` exponents (where
/// they are integers) and its `<DisplayUnit>`, the same in both versions.
pub(crate) fn unit_definitions<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "UnitDefinitions", &[], false)?;
    for u in info.units {
        let Some(b) = u.base else {
            start(w, "Unit", &[("name", s(u.name))], true)?;
            continue;
        };
        start(w, "Unit", &[("name", s(u.name))], false)?;
        let names = ["kg", "m", "s", "A"];
        let attrs: Vec<(&str, String)> = names
            .iter()
            .zip(b)
            .filter(|(_, e)| *e != 0)
            .map(|(n, e)| (*n, s(e)))
            .collect();
        start(w, "BaseUnit", &attrs, true)?;
        if let Some(d) = display_unit(u.name) {
            let a = [
                ("name", s(d.name)),
                ("factor", fmt_real(d.factor)),
                ("offset", fmt_real(d.offset)),
            ];
            start(w, "DisplayUnit", &a, true)?;
        }
        end(w, "Unit")?;
    }
    end(w, "UnitDefinitions")
}

/// `<TypeDefinitions>`, if the model has enumerations: each type as
/// `<outer name description>`, its items numbered 1, 2, … inside `inner`
/// if given (FMI 2.0: `SimpleType` / `Enumeration`; FMI 3.0:
/// `EnumerationType`, no inner element).
pub(crate) fn type_definitions<M>(
    w: &mut W,
    info: &ModelInfo<M>,
    outer: &str,
    inner: Option<&str>,
) -> std::io::Result<()> {
    if info.enums.is_empty() {
        return Ok(());
    }
    start(w, "TypeDefinitions", &[], false)?;
    for e in info.enums {
        let a = [("name", s(e.name)), ("description", s(e.description))];
        start(w, outer, &a, false)?;
        if let Some(inner) = inner {
            start(w, inner, &[], false)?;
        }
        items(w, e)?;
        if let Some(inner) = inner {
            end(w, inner)?;
        }
        end(w, outer)?;
    }
    end(w, "TypeDefinitions")
}

fn items(w: &mut W, e: &EnumType) -> std::io::Result<()> {
    for (i, (name, desc)) in e.items.iter().enumerate() {
        let a = [
            ("name", s(name)),
            ("value", s(i + 1)),
            ("description", s(desc)),
        ];
        start(w, "Item", &a, true)?;
    }
    Ok(())
}

/// `<LogCategories>`, the standard ones then the model's; `fmi2` in a
/// description (a status name) is written as `status_prefix`.
pub(crate) fn log_categories<M>(
    w: &mut W,
    info: &ModelInfo<M>,
    status_prefix: &str,
) -> std::io::Result<()> {
    start(w, "LogCategories", &[], false)?;
    for (name, desc) in info.all_log_categories() {
        let a = [
            ("name", s(name)),
            ("description", desc.replace("fmi2", status_prefix)),
        ];
        start(w, "Category", &a, true)?;
    }
    end(w, "LogCategories")
}

pub(crate) fn default_experiment<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    let d = info.default_experiment;
    let a = [
        ("startTime", fmt_real(d.start_time)),
        ("stopTime", fmt_real(d.stop_time)),
        ("tolerance", fmt_real(d.tolerance)),
        ("stepSize", fmt_real(d.step_size)),
    ];
    start(w, "DefaultExperiment", &a, true)
}

/// A variable's own attributes: name, valueReference, description,
/// causality, variability, initial.
pub(crate) fn variable_attrs<M>(vr: u32, v: &Variable<M>) -> Attrs {
    let mut a = vec![
        ("name", s(v.name)),
        ("valueReference", s(vr)),
        ("description", s(v.description)),
        ("causality", lower_camel(v.causality)),
        ("variability", lower_camel(v.variability)),
    ];
    a.extend(v.initial.map(|i| ("initial", lower_camel(i))));
    a
}

/// The element names of the types whose names differ between the versions
/// (`Boolean` and `Enumeration` do not).
pub(crate) struct TypeNames {
    pub real: &'static str,
    pub integer: &'static str,
}

/// The type's element name and attributes: unit, displayUnit, min, max,
/// nominal (or declaredType), then start, then for a state derivative
/// `derivative` = `reference(vr of the state)`.
pub(crate) fn type_attrs<M>(
    info: &ModelInfo<M>,
    v: &Variable<M>,
    names: &TypeNames,
    reference: fn(u32) -> u32,
) -> (&'static str, Attrs) {
    let mut a = Vec::new();
    if let Some(r) = v.kind.real_attrs() {
        a.push(("unit", s(r.unit)));
        a.extend(display_unit(r.unit).map(|d| ("displayUnit", s(d.name))));
        a.extend(r.min.map(|x| ("min", fmt_real(x))));
        a.extend(r.max.map(|x| ("max", fmt_real(x))));
        a.extend(r.nominal.map(|x| ("nominal", fmt_real(x))));
    }
    let element = match &v.kind {
        Kind::Real { .. } => names.real,
        Kind::Integer { min, max, .. } => {
            a.extend(min.map(|x| ("min", s(x))));
            a.extend(max.map(|x| ("max", s(x))));
            names.integer
        }
        Kind::Boolean { .. } => "Boolean",
        Kind::Enumeration { ty, .. } => {
            a.push(("declaredType", s(ty.name)));
            "Enumeration"
        }
    };
    a.extend(v.start_text().map(|t| ("start", t)));
    let state = v.derivative_of.map(|x| info.vr(x).map(reference));
    a.extend(state.map(|r| ("derivative", r.map(s).unwrap_or_default())));
    (element, a)
}

/// One unknown of ModelStructure: its value reference and those of the
/// knowns it depends on, ascending (`None`: not declared).
pub(crate) struct Unknown {
    pub vr: u32,
    pub deps: Option<Vec<u32>>,
}

fn unknown<M>(info: &ModelInfo<M>, vr: u32, names: Option<&[&str]>) -> Unknown {
    let deps = names.map(|names| {
        let mut d: Vec<u32> = names.iter().filter_map(|n| info.vr(n)).collect();
        d.sort_unstable();
        d
    });
    Unknown { vr, deps }
}

/// The outputs, in table order, with their dependencies (`depends_on`).
pub(crate) fn outputs<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.indexed()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(vr, v)| unknown(info, vr, Some(v.depends_on)))
        .collect()
}

/// The state derivatives (Model Exchange), in state order.
pub(crate) fn derivatives<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.derivatives()
        .map(|(vr, v)| unknown(info, vr, Some(v.depends_on)))
        .collect()
}

/// The InitialUnknowns, in table order: outputs, calculated parameters and
/// state derivatives with `initial` approx or calculated, and states with
/// such an `initial` (the rule is the same in FMI 2.0 and FMI 3.0).
pub(crate) fn initial_unknowns<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.indexed()
        .filter(|(vr, v)| {
            v.is_initial_unknown()
                || (info.is_state(*vr)
                    && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .map(|(vr, v)| unknown(info, vr, v.initial_depends_on))
        .collect()
}

/// An empty `<element key=reference(vr) dependencies dependenciesKind>`:
/// `dependencies=""` where none (a master reads a missing attribute as
/// "depends on every known"), no attribute where undeclared (refused by
/// `ModelInfo::check`), each kind "dependent".
pub(crate) fn write_unknown(
    w: &mut W,
    element: &str,
    key: &'static str,
    u: &Unknown,
    reference: fn(u32) -> u32,
) -> std::io::Result<()> {
    let mut a = vec![(key, s(reference(u.vr)))];
    if let Some(deps) = &u.deps {
        let refs: Vec<String> = deps.iter().map(|d| s(reference(*d))).collect();
        a.push(("dependencies", refs.join(" ")));
        if !deps.is_empty() {
            a.push(("dependenciesKind", vec!["dependent"; deps.len()].join(" ")));
        }
    }
    start(w, element, &a, true)
}
