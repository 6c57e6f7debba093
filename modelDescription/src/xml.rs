//! The FMI 2.0 `modelDescription.xml` writer.

use crate::capabilities::{FMI2_CO_SIMULATION, FMI2_DIRECTIONAL, FMI2_MODEL_EXCHANGE};
use crate::xml_common::{self as c, TypeNames, W, end, s, start};
use fmi_layer::Model;
use fmi_layer::table::ModelInfo;

/// FMI 2.0's type elements.
const TYPES: TypeNames = TypeNames {
    real: "Real",
    integer: "Integer",
};

/// FMI 2.0 refers to variables by index, their 1-based position: vr + 1.
fn index(vr: u32) -> u32 {
    vr + 1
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
    let mut w = c::writer()?;
    let mut root = c::root(info, "2.0", "guid", tool, date);
    root.push(("numberOfEventIndicators", s(M::N_EVENT_INDICATORS)));
    start(&mut w, "fmiModelDescription", &root, false)?;
    if M::MODEL_EXCHANGE {
        let flags = [FMI2_MODEL_EXCHANGE];
        c::interface(&mut w, "ModelExchange", info, &flags, FMI2_DIRECTIONAL)?;
    }
    let flags = [FMI2_CO_SIMULATION];
    c::interface(&mut w, "CoSimulation", info, &flags, FMI2_DIRECTIONAL)?;
    c::unit_definitions(&mut w, info)?;
    c::type_definitions(&mut w, info, "SimpleType", Some("Enumeration"))?;
    c::log_categories(&mut w, info, "fmi2")?;
    c::default_experiment(&mut w, info)?;
    model_variables(&mut w, info)?;
    model_structure(&mut w, info)?;
    end(&mut w, "fmiModelDescription")?;
    c::finish(w)
}

/// `<ScalarVariable>` elements, each holding its type element.
fn model_variables<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelVariables", &[], false)?;
    for (vr, v) in info.indexed() {
        start(w, "ScalarVariable", &c::variable_attrs(vr, v), false)?;
        let (element, a) = c::type_attrs(info, v, &TYPES, index);
        start(w, element, &a, true)?;
        end(w, "ScalarVariable")?;
    }
    end(w, "ModelVariables")
}

/// `<Outputs>`, `<Derivatives>`, `<InitialUnknowns>` of `<Unknown index>`,
/// each list only if not empty.
fn model_structure<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelStructure", &[], false)?;
    let lists = [
        ("Outputs", c::outputs(info)),
        ("Derivatives", c::derivatives(info)),
        ("InitialUnknowns", c::initial_unknowns(info)),
    ];
    for (list, unknowns) in lists.iter().filter(|(_, u)| !u.is_empty()) {
        start(w, list, &[], false)?;
        for u in unknowns {
            c::write_unknown(w, "Unknown", "index", u, index)?;
        }
        end(w, list)?;
    }
    end(w, "ModelStructure")
}
