//! The model description writer both FMI versions share: the document,
//! with each version's own names picked by [`Fmi`]. `<ModelVariables>` is
//! each version's ([`crate::xml`] for FMI 2.0, [`crate::xml3`] for FMI 3.0),
//! `<ModelStructure>` is [`crate::structure`].

use crate::capabilities as cap;
use crate::identity::Identity;
use crate::lower_camel;
use fmi_layer::Model;
use fmi_layer::table::{EnumType, Kind, ModelInfo, Variable, fmt_real};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

pub(crate) type W = Writer<Vec<u8>>;
pub(crate) type Attrs = Vec<(&'static str, String)>;

/// The FMI version a model description is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// FMI 2.0's value or FMI 3.0's.
    pub(crate) fn pick<T>(self, v2: T, v3: T) -> T {
        match self {
            Fmi::V2 => v2,
            Fmi::V3 => v3,
        }
    }

    /// How the version refers to the variable `vr` in `derivative` and
    /// ModelStructure: FMI 2.0 by index (its 1-based position, vr + 1), FMI
    /// 3.0 by value reference.
    pub(crate) fn reference(self, vr: u32) -> u32 {
        self.pick(vr + 1, vr)
    }
}

/// The complete modelDescription.xml of a model for `fmi`, byte-identical
/// for the same table, tool and `generationDateAndTime` (see [`crate::date`]).
/// `id` is whose model it is (its crate's authors, licence, copyright).
pub fn model_description<M: Model>(
    fmi: Fmi,
    info: &ModelInfo<M>,
    id: &Identity,
    generation_tool: &str,
    date: &str,
) -> Result<String, String> {
    info.check()?;
    write(fmi, info, id, generation_tool, date).map_err(|e| e.to_string())
}

fn write<M: Model>(
    fmi: Fmi,
    info: &ModelInfo<M>,
    id: &Identity,
    tool: &str,
    date: &str,
) -> std::io::Result<String> {
    let mut w = writer()?;
    let token = fmi.pick("guid", "instantiationToken");
    let mut root = root(info, fmi.pick("2.0", "3.0"), token, id, tool, date);
    if fmi == Fmi::V2 {
        root.push(("numberOfEventIndicators", s(M::N_EVENT_INDICATORS)));
    }
    start(&mut w, "fmiModelDescription", &root, false)?;
    // The capability flags, in this order, then the directional ones.
    let (me, cs, directional): (&[_], &[_], _) = match fmi {
        Fmi::V2 => (
            &[cap::FMI2_MODEL_EXCHANGE],
            &[cap::FMI2_CO_SIMULATION],
            cap::FMI2_DIRECTIONAL,
        ),
        Fmi::V3 => (
            &[cap::FMI3_COMMON, cap::FMI3_MODEL_EXCHANGE],
            &[cap::FMI3_COMMON, cap::FMI3_CO_SIMULATION],
            cap::FMI3_DIRECTIONAL,
        ),
    };
    if M::MODEL_EXCHANGE {
        interface(&mut w, "ModelExchange", info, me, directional)?;
    }
    interface(&mut w, "CoSimulation", info, cs, directional)?;
    unit_definitions(&mut w, info)?;
    let (outer, inner) = fmi.pick(
        ("SimpleType", Some("Enumeration")),
        ("EnumerationType", None),
    );
    type_definitions(&mut w, info, outer, inner)?;
    log_categories(&mut w, info, fmi.pick("fmi2", "fmi3"))?;
    default_experiment(&mut w, info)?;
    match fmi {
        Fmi::V2 => crate::xml::model_variables(&mut w, info)?,
        Fmi::V3 => crate::xml3::model_variables(&mut w, info)?,
    }
    crate::structure::model_structure(&mut w, fmi, info)?;
    end(&mut w, "fmiModelDescription")?;
    finish(w)
}

/// A writer indenting by two spaces, with the XML declaration written.
fn writer() -> std::io::Result<W> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    Ok(w)
}

/// The document's text, ending with a newline.
fn finish(w: W) -> std::io::Result<String> {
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
fn license(id: &Identity) -> String {
    format!("{}; texts in documentation/licenses/", id.license_text())
}

/// The root element's attributes, in order, with the version's identity
/// attribute (`guid` in FMI 2.0, `instantiationToken` in FMI 3.0, both the
/// table's GUID) third.
fn root<M: Model>(
    info: &ModelInfo<M>,
    fmi_version: &str,
    token: &'static str,
    id: &Identity,
    tool: &str,
    date: &str,
) -> Attrs {
    let mut a = vec![
        ("fmiVersion", s(fmi_version)),
        ("modelName", s(info.model_name)),
        (token, fmi_layer::guid(info)),
        ("description", s(info.description)),
    ];
    if !id.authors.is_empty() {
        a.push(("author", id.authors.join(", ")));
    }
    a.push(("version", s(info.version)));
    if !id.copyright.is_empty() {
        a.push(("copyright", id.copyright.clone()));
    }
    a.extend([
        ("license", license(id)),
        ("generationTool", s(tool)),
        ("generationDateAndTime", s(date)),
        ("variableNamingConvention", s("structured")),
    ]);
    a
}

/// An empty `<ModelExchange>` or `<CoSimulation>`: the model identifier,
/// the flag lists in order, then each of `directional` set to
/// `Model::PROVIDES_DIRECTIONAL_DERIVATIVE`.
fn interface<M: Model>(
    w: &mut W,
    element: &str,
    info: &ModelInfo<M>,
    flags: &[&[(&'static str, &'static str)]],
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
/// they are integers) and its `<DisplayUnit>`s (its default, then those its
/// variables are shown in: [`ModelInfo::display_units`]), the same in both
/// versions.
fn unit_definitions<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "UnitDefinitions", &[], false)?;
    for u in info.units {
        let displays: Vec<_> = info.display_units(u.name).collect();
        if u.base.is_none() && displays.is_empty() {
            start(w, "Unit", &[("name", s(u.name))], true)?;
            continue;
        }
        start(w, "Unit", &[("name", s(u.name))], false)?;
        if let Some(b) = u.base {
            let names = ["kg", "m", "s", "A"];
            let attrs: Vec<(&str, String)> = names
                .iter()
                .zip(b)
                .filter(|(_, e)| *e != 0)
                .map(|(n, e)| (*n, s(e)))
                .collect();
            start(w, "BaseUnit", &attrs, true)?;
        }
        for d in displays {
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
fn type_definitions<M>(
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
fn log_categories<M>(w: &mut W, info: &ModelInfo<M>, status_prefix: &str) -> std::io::Result<()> {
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

fn default_experiment<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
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

/// The type's element name and attributes: unit, displayUnit, min, max,
/// nominal (or declaredType), then start, then for a state derivative
/// `derivative` (the state's index or value reference).
pub(crate) fn type_attrs<M>(
    fmi: Fmi,
    info: &ModelInfo<M>,
    v: &Variable<M>,
) -> (&'static str, Attrs) {
    let mut a = Vec::new();
    if let Some(r) = v.kind.real_attrs() {
        a.push(("unit", s(r.unit)));
        a.extend(r.display_unit.map(|d| ("displayUnit", s(d.name))));
        a.extend(r.min.map(|x| ("min", fmt_real(x))));
        a.extend(r.max.map(|x| ("max", fmt_real(x))));
        a.extend(r.nominal.map(|x| ("nominal", fmt_real(x))));
    }
    let element = match &v.kind {
        Kind::Real { .. } => fmi.pick("Real", "Float64"),
        Kind::Integer { min, max, .. } => {
            a.extend(min.map(|x| ("min", s(x))));
            a.extend(max.map(|x| ("max", s(x))));
            fmi.pick("Integer", "Int32")
        }
        Kind::Boolean { .. } => "Boolean",
        Kind::Enumeration { ty, .. } => {
            a.push(("declaredType", s(ty.name)));
            "Enumeration"
        }
    };
    a.extend(v.start_text().map(|t| ("start", t)));
    let state = v
        .derivative_of
        .map(|x| info.vr(x).map(|vr| fmi.reference(vr)));
    a.extend(state.map(|r| ("derivative", r.map(s).unwrap_or_default())));
    (element, a)
}
