//! The FMI 2.0 `modelDescription.xml` writer.

use crate::lower_camel;
use fmi_layer::table::{Causality, Initial, Kind, ModelInfo, fmt_real};
use fmi_layer::units::display_unit;
use fmi_layer::{Model, guid};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

type W = Writer<Vec<u8>>;

fn start(w: &mut W, name: &str, attrs: &[(&str, String)], empty: bool) -> std::io::Result<()> {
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

fn end(w: &mut W, name: &str) -> std::io::Result<()> {
    w.write_event(Event::End(BytesEnd::new(name)))
}

fn s(x: impl ToString) -> String {
    x.to_string()
}

/// The capability flags of the `<CoSimulation>` element. They describe what
/// the layer implements, so they are fixed here, next to the layer.
const CO_SIMULATION_FLAGS: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("canInterpolateInputs", "false"),
    ("maxOutputDerivativeOrder", "0"),
    ("canRunAsynchronuously", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("canGetAndSetFMUstate", "true"),
    ("canSerializeFMUstate", "true"),
];

/// The capability flags of the `<ModelExchange>` element, for models that
/// offer it (`Model::MODEL_EXCHANGE`).
const MODEL_EXCHANGE_FLAGS: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("completedIntegratorStepNotNeeded", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("canGetAndSetFMUstate", "true"),
    ("canSerializeFMUstate", "true"),
];

/// The `license` attribute: the expression and where the texts are.
fn license() -> String {
    format!(
        "{}; texts in documentation/licenses/",
        crate::licenses::LICENSE
    )
}

/// The complete modelDescription.xml of a model, byte-identical for the same
/// table, tool and `generationDateAndTime` (see [`crate::date`]).
pub fn model_description<M: Model>(
    info: &ModelInfo<M>,
    generation_tool: &str,
    date: &str,
) -> Result<String, String> {
    info.check()?;
    write(info, generation_tool, date).map_err(|e| e.to_string())
}

fn write<M: Model>(info: &ModelInfo<M>, tool: &str, date: &str) -> std::io::Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    start(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", s("2.0")),
            ("modelName", s(info.model_name)),
            ("guid", guid(info)),
            ("description", s(info.description)),
            ("version", s(info.version)),
            ("copyright", s(crate::licenses::COPYRIGHT)),
            ("license", license()),
            ("generationTool", s(tool)),
            ("generationDateAndTime", s(date)),
            ("variableNamingConvention", s("structured")),
            ("numberOfEventIndicators", s(M::N_EVENT_INDICATORS)),
        ],
        false,
    )?;

    let directional = (
        "providesDirectionalDerivative",
        s(M::PROVIDES_DIRECTIONAL_DERIVATIVE),
    );
    if M::MODEL_EXCHANGE {
        let mut me = vec![("modelIdentifier", s(info.model_identifier))];
        me.extend(MODEL_EXCHANGE_FLAGS.iter().map(|(k, v)| (*k, s(v))));
        me.push(directional.clone());
        start(&mut w, "ModelExchange", &me, true)?;
    }
    let mut cs = vec![("modelIdentifier", s(info.model_identifier))];
    cs.extend(CO_SIMULATION_FLAGS.iter().map(|(k, v)| (*k, s(v))));
    cs.push(directional);
    start(&mut w, "CoSimulation", &cs, true)?;

    start(&mut w, "UnitDefinitions", &[], false)?;
    for u in info.units {
        match u.base {
            Some(b) => {
                start(&mut w, "Unit", &[("name", s(u.name))], false)?;
                let names = ["kg", "m", "s", "A"];
                let attrs: Vec<(&str, String)> = names
                    .iter()
                    .zip(b)
                    .filter(|(_, e)| *e != 0)
                    .map(|(n, e)| (*n, s(e)))
                    .collect();
                start(&mut w, "BaseUnit", &attrs, true)?;
                if let Some(d) = display_unit(u.name) {
                    let a = [
                        ("name", s(d.name)),
                        ("factor", fmt_real(d.factor)),
                        ("offset", fmt_real(d.offset)),
                    ];
                    start(&mut w, "DisplayUnit", &a, true)?;
                }
                end(&mut w, "Unit")?;
            }
            None => start(&mut w, "Unit", &[("name", s(u.name))], true)?,
        }
    }
    end(&mut w, "UnitDefinitions")?;

    if !info.enums.is_empty() {
        start(&mut w, "TypeDefinitions", &[], false)?;
        for e in info.enums {
            start(
                &mut w,
                "SimpleType",
                &[("name", s(e.name)), ("description", s(e.description))],
                false,
            )?;
            start(&mut w, "Enumeration", &[], false)?;
            for (i, (name, desc)) in e.items.iter().enumerate() {
                start(
                    &mut w,
                    "Item",
                    &[
                        ("name", s(name)),
                        ("value", s(i + 1)),
                        ("description", s(desc)),
                    ],
                    true,
                )?;
            }
            end(&mut w, "Enumeration")?;
            end(&mut w, "SimpleType")?;
        }
        end(&mut w, "TypeDefinitions")?;
    }

    start(&mut w, "LogCategories", &[], false)?;
    for (name, desc) in info.all_log_categories() {
        start(
            &mut w,
            "Category",
            &[("name", s(name)), ("description", s(desc))],
            true,
        )?;
    }
    end(&mut w, "LogCategories")?;

    let d = info.default_experiment;
    start(
        &mut w,
        "DefaultExperiment",
        &[
            ("startTime", fmt_real(d.start_time)),
            ("stopTime", fmt_real(d.stop_time)),
            ("tolerance", fmt_real(d.tolerance)),
            ("stepSize", fmt_real(d.step_size)),
        ],
        true,
    )?;

    // ModelVariables' `derivative` and ModelStructure: indices are 1-based positions, and vr == position - 1.
    let index = |name: &str| {
        info.vr(name)
            .map(|vr| (vr + 1).to_string())
            .unwrap_or_default()
    };
    start(&mut w, "ModelVariables", &[], false)?;
    for (vr, v) in info.indexed() {
        let mut attrs = vec![
            ("name", s(v.name)),
            ("valueReference", s(vr)),
            ("description", s(v.description)),
            ("causality", lower_camel(v.causality)),
            ("variability", lower_camel(v.variability)),
        ];
        if let Some(i) = v.initial {
            attrs.push(("initial", lower_camel(i)));
        }
        start(&mut w, "ScalarVariable", &attrs, false)?;
        // The type element: its own attributes, then start, then (for a
        // state derivative) derivative.
        let mut a = Vec::new();
        if let Some(r) = v.kind.real_attrs() {
            a.push(("unit", s(r.unit)));
            a.extend(display_unit(r.unit).map(|d| ("displayUnit", s(d.name))));
            a.extend(r.min.map(|x| ("min", fmt_real(x))));
            a.extend(r.max.map(|x| ("max", fmt_real(x))));
            a.extend(r.nominal.map(|x| ("nominal", fmt_real(x))));
        }
        let element = match &v.kind {
            Kind::Real { .. } => "Real",
            Kind::Integer { min, max, .. } => {
                a.extend(min.map(|x| ("min", s(x))));
                a.extend(max.map(|x| ("max", s(x))));
                "Integer"
            }
            Kind::Boolean { .. } => "Boolean",
            Kind::Enumeration { ty, .. } => {
                a.push(("declaredType", s(ty.name)));
                "Enumeration"
            }
        };
        a.extend(v.start_text().map(|t| ("start", t)));
        a.extend(v.derivative_of.map(|x| ("derivative", index(x))));
        start(&mut w, element, &a, true)?;
        end(&mut w, "ScalarVariable")?;
    }
    end(&mut w, "ModelVariables")?;

    // ModelStructure: indices are 1-based positions, and vr == position - 1.
    // dependencies: ascending indices, each "dependent".
    let dependency_attrs = |names: &[&str]| {
        let mut idx: Vec<u32> = names
            .iter()
            .filter_map(|d| info.vr(d))
            .map(|vr| vr + 1)
            .collect();
        idx.sort_unstable();
        let deps: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
        let mut a = vec![("dependencies", deps.join(" "))];
        if !idx.is_empty() {
            a.push(("dependenciesKind", vec!["dependent"; idx.len()].join(" ")));
        }
        a
    };
    start(&mut w, "ModelStructure", &[], false)?;
    let outputs: Vec<_> = info
        .indexed()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        start(&mut w, "Outputs", &[], false)?;
        for (vr, v) in &outputs {
            let mut a = vec![("index", s(vr + 1))];
            a.extend(dependency_attrs(v.depends_on));
            start(&mut w, "Unknown", &a, true)?;
        }
        end(&mut w, "Outputs")?;
    }
    let derivatives: Vec<_> = info.derivatives().collect();
    if !derivatives.is_empty() {
        start(&mut w, "Derivatives", &[], false)?;
        for (vr, v) in &derivatives {
            let mut a = vec![("index", s(vr + 1))];
            a.extend(dependency_attrs(v.depends_on));
            start(&mut w, "Unknown", &a, true)?;
        }
        end(&mut w, "Derivatives")?;
    }
    let initial_unknowns: Vec<_> = info
        .indexed()
        .filter(|(vr, v)| {
            v.is_initial_unknown()
                || (info.is_state(*vr)
                    && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .collect();
    if !initial_unknowns.is_empty() {
        start(&mut w, "InitialUnknowns", &[], false)?;
        for (vr, v) in initial_unknowns {
            let mut a = vec![("index", s(vr + 1))];
            // Undeclared (refused by ModelInfo::check): no attribute, i.e.
            // "depends on everything".
            if let Some(d) = v.initial_depends_on {
                a.extend(dependency_attrs(d));
            }
            start(&mut w, "Unknown", &a, true)?;
        }
        end(&mut w, "InitialUnknowns")?;
    }
    end(&mut w, "ModelStructure")?;
    end(&mut w, "fmiModelDescription")?;

    let mut out = String::from_utf8(w.into_inner()).map_err(std::io::Error::other)?;
    out.push('\n');
    Ok(out)
}
