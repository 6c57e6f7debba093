//! The FMI 2.0 `<ModelVariables>`; the rest of the FMI 2.0 model
//! description is written by [`crate::xml_common`], with FMI 2.0's names.

use crate::xml_common::{Fmi, W, end, start, type_attrs, variable_attrs};
use fmi_layer::table::ModelInfo;

/// One `<ScalarVariable>` per table variable, holding its type element.
pub(crate) fn model_variables<M>(w: &mut W, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelVariables", &[], false)?;
    for (vr, v) in info.indexed() {
        start(w, "ScalarVariable", &variable_attrs(vr, v), false)?;
        let (element, a) = type_attrs(Fmi::V2, info, v);
        start(w, element, &a, true)?;
        end(w, "ScalarVariable")?;
    }
    end(w, "ModelVariables")
}
