//! The variables table of `documentation/variables.md` and the README, from
//! the same variable table (the HTML page is [`crate::page`]).

use crate::lower_camel;
use fmi_layer::table::{Kind, ModelInfo, fmt_real};

/// One row per variable: name, vr, causality, variability, type, unit,
/// start, range, description.
fn rows<M>(info: &ModelInfo<M>) -> Vec<[String; 9]> {
    info.indexed()
        .map(|(vr, v)| {
            let (ty, unit, range) = match &v.kind {
                Kind::Real { unit, min, max, .. } => (
                    "Real".to_string(),
                    unit.to_string(),
                    range(min.map(fmt_real), max.map(fmt_real)),
                ),
                Kind::Integer { min, max, .. } => (
                    "Integer".into(),
                    String::new(),
                    range(min.map(|x| x.to_string()), max.map(|x| x.to_string())),
                ),
                Kind::Boolean { .. } => ("Boolean".into(), String::new(), String::new()),
                Kind::Enumeration { ty, .. } => (
                    format!("Enumeration {}", ty.name),
                    String::new(),
                    ty.items
                        .iter()
                        .enumerate()
                        .map(|(i, (n, _))| format!("{}={n}", i + 1))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
            };
            [
                v.name.to_string(),
                vr.to_string(),
                lower_camel(v.causality),
                lower_camel(v.variability),
                ty,
                unit,
                v.start_text().unwrap_or_default(),
                range,
                v.description.to_string(),
            ]
        })
        .collect()
}

fn range(min: Option<String>, max: Option<String>) -> String {
    match (min, max) {
        (None, None) => String::new(),
        (a, b) => format!(
            "[{}, {}]",
            a.unwrap_or_else(|| "-inf".into()),
            b.unwrap_or_else(|| "inf".into())
        ),
    }
}

const HEADER: [&str; 9] = [
    "name",
    "vr",
    "causality",
    "variability",
    "type",
    "unit",
    "start",
    "range",
    "description",
];

/// A Markdown table of every variable.
pub fn variables_markdown<M>(info: &ModelInfo<M>) -> String {
    let mut out = format!(
        "### {} (`{}`)\n\n{}\n\n",
        info.model_name, info.model_identifier, info.description
    );
    out.push_str(&format!("| {} |\n", HEADER.join(" | ")));
    out.push_str(&format!("|{}\n", "---|".repeat(HEADER.len())));
    for r in rows(info) {
        let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}
