//! The FMI 3.0 `modelDescription.xml` writer, from the same table as the
//! FMI 2.0 one ([`crate::xml`]): the same value references (the table
//! position), the GUID as `instantiationToken`, Real as `Float64`, Integer
//! as `Int32`, and ModelStructure's dependencies as value references.

use crate::capabilities::{FMI3_CO_SIMULATION, FMI3_COMMON, FMI3_DIRECTIONAL, FMI3_MODEL_EXCHANGE};
use crate::xml_common::{self as c, TypeNames, W, end, s, start};
use fmi_layer::Model;
use fmi_layer::table::ModelInfo;

/// The value reference of `time`, the `causality="independent"` variable
/// FMI 3.0 requires (i32::MAX, above every table position). It exists in
/// FMI 3.0 only: the layer answers `fmi3GetFloat64` on it with the current
/// time and refuses every Set on it.
pub const TIME_VR: u32 = i32::MAX as u32;

/// FMI 3.0's type elements.
const TYPES: TypeNames = TypeNames {
    real: "Float64",
    integer: "Int32",
};

/// FMI 3.0 refers to variables by value reference.
fn same(vr: u32) -> u32 {
    vr
}

/// The complete FMI 3.0 modelDescription.xml of a model, byte-identical for
/// the same table, tool and `generationDateAndTime` (see [`crate::date`]).
pub fn model_description<M: Model>(
    info: &ModelInfo<M>,
    generation_tool: &str,
    date: &str,
) -> Result<String, String> {
    info.check()?;
    if info.variables.len() as u64 >= u64::from(TIME_VR) {
        return Err(format!("{}: too many variables", info.model_identifier));
    }
    write(info, generation_tool, date).map_err(|e| e.to_string())
}

fn write<M: Model>(info: &ModelInfo<M>, tool: &str, date: &str) -> std::io::Result<String> {
    let mut w = c::writer()?;
    let root = c::root(info, "3.0", "instantiationToken", tool, date);
    start(&mut w, "fmiModelDescription", &root, false)?;
    if M::MODEL_EXCHANGE {
        let flags = [FMI3_COMMON, FMI3_MODEL_EXCHANGE];
        c::interface(&mut w, "ModelExchange", info, &flags, FMI3_DIRECTIONAL)?;
    }
    let flags = [FMI3_COMMON, FMI3_CO_SIMULATION];
    c::interface(&mut w, "CoSimulation", info, &flags, FMI3_DIRECTIONAL)?;
    c::unit_definitions(&mut w, info)?;
    c::type_definitions(&mut w, info, "EnumerationType", None)?;
    c::log_categories(&mut w, info, "fmi3")?;
    c::default_experiment(&mut w, info)?;
    model_variables(&mut w, info)?;
    model_structure(&mut w, info)?;
    end(&mut w, "fmiModelDescription")?;
    c::finish(w)
}

/// `time` first, then one typed element per table variable.
fn model_variables<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelVariables", &[], false)?;
    let time = [
        ("name", s("time")),
        ("valueReference", s(TIME_VR)),
        ("causality", s("independent")),
        ("variability", s("continuous")),
        ("description", s("Simulation time")),
    ];
    start(w, "Float64", &time, true)?;
    for (vr, v) in info.indexed() {
        let (element, ty) = c::type_attrs(info, v, &TYPES, same);
        let mut a = c::variable_attrs(vr, v);
        a.extend(ty);
        start(w, element, &a, true)?;
    }
    end(w, "ModelVariables")
}

/// `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`, in this
/// order (the schema's); no event indicators.
fn model_structure<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelStructure", &[], false)?;
    let lists = [
        ("Output", c::outputs(info)),
        ("ContinuousStateDerivative", c::derivatives(info)),
        ("InitialUnknown", c::initial_unknowns(info)),
    ];
    for (element, unknowns) in &lists {
        for u in unknowns {
            c::write_unknown(w, element, "valueReference", u, same)?;
        }
    }
    end(w, "ModelStructure")
}
