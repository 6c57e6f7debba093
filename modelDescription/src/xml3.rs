//! The FMI 3.0 `<ModelVariables>`, with `time`; the rest of the FMI 3.0
//! model description is written by [`crate::xml_common`] from the same
//! table as FMI 2.0's: the same value references (the table position), the
//! GUID as `instantiationToken`, Real as `Float64`, Integer as `Int32`, and
//! `derivative` and ModelStructure's dependencies as value references.

use crate::xml_common::{Fmi, W, end, s, start, type_attrs, variable_attrs};
use fmi_layer::table::ModelInfo;

/// The value reference of `time`, the `causality="independent"` variable
/// FMI 3.0 requires exactly one of: the layer's (i32::MAX, above every table
/// position), which answers `fmi3GetFloat64` on it with the current time and
/// refuses every Set on it. It exists in FMI 3.0 only.
pub use fmi_layer::fmi3::TIME_VR;

/// `time` first, then one typed element per table variable, its type's
/// attributes after its own.
pub(crate) fn model_variables<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    if info.variables.len() as u64 > u64::from(TIME_VR) {
        let id = info.model_identifier;
        return Err(std::io::Error::other(format!(
            "{id}: a table position reaches TIME_VR"
        )));
    }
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
        let (element, ty) = type_attrs(Fmi::V3, info, v);
        let mut a = variable_attrs(vr, v);
        a.extend(ty);
        start(w, element, &a, true)?;
    }
    end(w, "ModelVariables")
}
