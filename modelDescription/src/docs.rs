//! The variables table for `documentation/`, from the same variable table.

use crate::lower_camel;
use fmi2_export::table::{Kind, ModelInfo, fmt_real};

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

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `documentation/index.html`: the model's notes and the variables table.
pub fn variables_html<M>(info: &ModelInfo<M>, notes_markdown: &str) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px}}\
         pre{{white-space:pre-wrap}}</style></head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n",
        esc(info.model_name),
        esc(info.description)
    );
    out.push_str("<h2>Variables</h2>\n<table>\n<tr>");
    for h in HEADER {
        out.push_str(&format!("<th>{h}</th>"));
    }
    out.push_str("</tr>\n");
    for r in rows(info) {
        out.push_str("<tr>");
        for c in r {
            out.push_str(&format!("<td>{}</td>", esc(&c)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n<h2>Model notes</h2>\n<pre>");
    out.push_str(&esc(notes_markdown));
    out.push_str("</pre>\n</body></html>\n");
    out
}
