//! `<ModelStructure>` of both versions, from the table: its unknowns, with
//! the knowns they depend on, each written as FMI 2.0 or FMI 3.0 refers to
//! variables ([`Fmi::reference`]).

use crate::xml_common::{Fmi, W, end, s, start};
use fmi_layer::table::{Causality, Initial, ModelInfo};

/// One unknown of ModelStructure: its value reference and those of the
/// knowns it depends on, ascending (`None`: not declared).
struct Unknown {
    vr: u32,
    deps: Option<Vec<u32>>,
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
fn outputs<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.indexed()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(vr, v)| unknown(info, vr, Some(v.depends_on)))
        .collect()
}

/// The state derivatives (Model Exchange), in state order.
fn derivatives<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.derivatives()
        .map(|(vr, v)| unknown(info, vr, Some(v.depends_on)))
        .collect()
}

/// The InitialUnknowns, in table order: outputs, calculated parameters and
/// state derivatives with `initial` approx or calculated, and states with
/// such an `initial` (the rule is the same in FMI 2.0 and FMI 3.0).
fn initial_unknowns<M>(info: &ModelInfo<M>) -> Vec<Unknown> {
    info.indexed()
        .filter(|(vr, v)| {
            v.is_initial_unknown()
                || (info.is_state(*vr)
                    && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .map(|(vr, v)| unknown(info, vr, v.initial_depends_on))
        .collect()
}

/// An empty `<element index|valueReference dependencies dependenciesKind>`:
/// `dependencies=""` where none (a master reads a missing attribute as
/// "depends on every known"), no attribute where undeclared (refused by
/// `ModelInfo::check`), each kind "dependent".
fn write_unknown(w: &mut W, fmi: Fmi, element: &str, u: &Unknown) -> std::io::Result<()> {
    let key = fmi.pick("index", "valueReference");
    let mut a = vec![(key, s(fmi.reference(u.vr)))];
    if let Some(deps) = &u.deps {
        let refs: Vec<String> = deps.iter().map(|d| s(fmi.reference(*d))).collect();
        a.push(("dependencies", refs.join(" ")));
        if !deps.is_empty() {
            a.push(("dependenciesKind", vec!["dependent"; deps.len()].join(" ")));
        }
    }
    start(w, element, &a, true)
}

/// `<ModelStructure>`: FMI 2.0 groups `<Unknown index>` in `<Outputs>`,
/// `<Derivatives>`, `<InitialUnknowns>` (each only if not empty); FMI 3.0
/// lists `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`
/// elements, in this order. Neither has event indicators.
pub(crate) fn model_structure<M>(w: &mut W, fmi: Fmi, info: &ModelInfo<M>) -> std::io::Result<()> {
    start(w, "ModelStructure", &[], false)?;
    let lists = [
        (("Outputs", "Output"), outputs(info)),
        (
            ("Derivatives", "ContinuousStateDerivative"),
            derivatives(info),
        ),
        (
            ("InitialUnknowns", "InitialUnknown"),
            initial_unknowns(info),
        ),
    ];
    for ((group, element), unknowns) in lists.iter().filter(|(_, u)| !u.is_empty()) {
        match fmi {
            Fmi::V2 => {
                start(w, group, &[], false)?;
                for u in unknowns {
                    write_unknown(w, fmi, "Unknown", u)?;
                }
                end(w, group)?;
            }
            Fmi::V3 => {
                for u in unknowns {
                    write_unknown(w, fmi, element, u)?;
                }
            }
        }
    }
    end(w, "ModelStructure")
}
