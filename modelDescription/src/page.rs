//! `documentation/index.html`, the page an importing tool shows first. It is
//! put together from three sources, each the only one of its content:
//!
//! - the variable table: the variables, grouped by causality, with unit,
//!   display unit, start, range, nominal and variability;
//! - the model's README: the opening paragraphs (what the model is) and the
//!   full notes, converted from Markdown ([`crate::markdown`]);
//! - the model's `documentation/page.html` in its crate: the sections the
//!   README does not have (equations, interfaces, figures, the reference
//!   result), in HTML with `<eq n="…">…</eq>` (a numbered display equation)
//!   and `<m>…</m>` (inline) in the notation of [`crate::math`], written as
//!   MathML.
//!
//! No script, font or style sheet is fetched: the page is one file, its
//! figures and reference files sit beside it in the FMU.

use crate::identity::Identity;
use crate::lower_camel;
use crate::markdown::{esc, to_html};
use crate::math::to_mathml;
use fmi_layer::table::{Causality, Kind, ModelInfo, Variability, Variable, fmt_real};
use fmi_layer::units::display_unit;

/// What the page links to besides itself: files under `documentation/`.
pub struct Links<'a> {
    /// The attachments (figures, reference result), relative to documentation/.
    pub attachments: &'a [&'a str],
    /// The licence files, relative to documentation/licenses/.
    pub licences: &'a [String],
    /// Whose model it is, under which licence.
    pub identity: &'a Identity,
}

const STYLE: &str = "\
body{font:16px/1.5 system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;\
color:#1d2329;background:#fff;margin:0}\
main{max-width:72rem;margin:0 auto;padding:1.5rem 2rem 4rem}\
header{border-bottom:3px solid #2b5d8a;margin-bottom:1rem}\
h1{font-size:2rem;margin:.2em 0}h2{border-bottom:1px solid #c8d1da;margin-top:2.2em;color:#173a5c}\
h3{margin-top:1.6em;color:#173a5c}h4{margin-top:1.3em}\
.lead{font-size:1.1rem;color:#3a4651}\
nav{background:#f3f6f9;border:1px solid #d6dee6;border-radius:6px;padding:.6rem 1rem;margin:1rem 0}\
nav ol{margin:.2rem 0;padding-left:1.4rem;columns:2}\
table{border-collapse:collapse;margin:.6rem 0;font-size:.9rem}\
td,th{border:1px solid #c8d1da;padding:3px 7px;vertical-align:top;text-align:left}\
th{background:#eef2f6}tr:nth-child(even) td{background:#fafbfc}\
.wide{overflow-x:auto}.vars{font-size:.84rem}.vars td:nth-child(-n+9){white-space:nowrap}.vars td:last-child{min-width:14em}.vars td:last-child{min-width:16em}\
code{font-family:'DejaVu Sans Mono',Menlo,Consolas,monospace;font-size:.88em;background:#f3f5f7;\
padding:0 .2em;border-radius:3px}\
pre{background:#f6f8fa;border:1px solid #dfe4ea;border-radius:5px;padding:.6rem .8rem;\
overflow-x:auto;font-size:.85rem;line-height:1.35}\
pre code{background:none;padding:0}\
.eq{display:flex;align-items:center;gap:1rem;margin:.8rem 0}\
.eq math{flex:1;font-size:1.1rem}.eq .n{color:#56616c;min-width:3.5em;text-align:right}\
figure{margin:1.2rem 0;text-align:center}figure img{max-width:100%;height:auto;border:1px solid #e1e6eb}\
figcaption{font-size:.9rem;color:#3a4651;text-align:left;margin-top:.3rem}\
.note{border-left:4px solid #2b5d8a;background:#f3f6f9;padding:.4rem .9rem}\
footer{margin-top:3rem;font-size:.85rem;color:#56616c}";

/// Replaces `<eq n="…">…</eq>` and `<m>…</m>` by MathML.
pub fn expand_math(fragment: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = fragment;
    loop {
        let eq = rest.find("<eq");
        let m = rest.find("<m>");
        let (at, display) = match (eq, m) {
            (Some(a), Some(b)) if b < a => (b, false),
            (Some(a), _) => (a, true),
            (None, Some(b)) => (b, false),
            (None, None) => break,
        };
        out.push_str(&rest[..at]);
        let close = if display { "</eq>" } else { "</m>" };
        let open_end = rest[at..]
            .find('>')
            .ok_or("unclosed <eq tag in page.html")?
            + at
            + 1;
        let end = rest[open_end..]
            .find(close)
            .ok_or_else(|| format!("{close} missing in page.html"))?
            + open_end;
        let tex = rest[open_end..end].trim();
        let ml = to_mathml(tex)?;
        if display {
            let tag = &rest[at..open_end];
            let number = tag
                .split_once("n=\"")
                .and_then(|(_, r)| r.split_once('"'))
                .map(|(n, _)| format!("({n})"))
                .unwrap_or_default();
            out.push_str(&format!(
                "<div class=\"eq\"><math display=\"block\">{ml}</math><span class=\"n\">{number}</span></div>"
            ));
        } else {
            out.push_str(&format!("<math>{ml}</math>"));
        }
        rest = &rest[end + close.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The README split into its opening (before the first `##`, without the
/// title line) and the rest.
fn split_readme(readme: &str) -> (&str, &str) {
    let body = match readme.strip_prefix('#') {
        Some(r) => r.split_once('\n').map_or("", |(_, b)| b),
        None => readme,
    };
    match body.find("\n## ") {
        Some(i) => (&body[..i], &body[i + 1..]),
        None => (body, ""),
    }
}

const GROUPS: [(Causality, &str, &str); 5] = [
    (Causality::Parameter, "var-parameters", "Parameters"),
    (
        Causality::CalculatedParameter,
        "var-calculated",
        "Calculated parameters",
    ),
    (Causality::Input, "var-inputs", "Inputs"),
    (Causality::Output, "var-outputs", "Outputs"),
    (Causality::Local, "var-locals", "Local variables"),
];

fn variable_row<M>(vr: u32, v: &Variable<M>, parameter: bool) -> String {
    let (ty, unit, display, range, nominal) = match &v.kind {
        Kind::Real {
            unit,
            min,
            max,
            nominal,
            ..
        } => (
            "Real".to_string(),
            unit.to_string(),
            display_unit(unit).map_or(String::new(), |d| d.name.to_string()),
            range(min.map(fmt_real), max.map(fmt_real)),
            nominal.map(fmt_real).unwrap_or_default(),
        ),
        Kind::Integer { min, max, .. } => (
            "Integer".into(),
            String::new(),
            String::new(),
            range(min.map(|x| x.to_string()), max.map(|x| x.to_string())),
            String::new(),
        ),
        Kind::Boolean { .. } => (
            "Boolean".into(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
        ),
        Kind::Enumeration { ty, .. } => (
            format!("Enumeration<br>{}", esc(ty.name)),
            String::new(),
            String::new(),
            ty.items
                .iter()
                .enumerate()
                .map(|(i, (n, _))| format!("{} = {}", i + 1, esc(n)))
                .collect::<Vec<_>>()
                .join("<br>"),
            String::new(),
        ),
    };
    let start = match (&v.kind, v.start_text()) {
        (Kind::Enumeration { ty, .. }, Some(s)) => {
            let name = s
                .parse::<usize>()
                .ok()
                .and_then(|i| ty.items.get(i.wrapping_sub(1)))
                .map_or(String::new(), |(n, _)| format!("<br>({})", esc(n)));
            format!("{s}{name}")
        }
        (_, s) => esc(&s.unwrap_or_default()),
    };
    let mut cells = vec![
        format!("<code>{}</code>", esc(v.name)),
        vr.to_string(),
        ty,
        esc(&unit),
        esc(&display),
        start,
        range,
        esc(&nominal),
    ];
    if parameter {
        let tunable = if v.variability == Variability::Tunable {
            "<strong>tunable</strong>".to_string()
        } else {
            lower_camel(v.variability)
        };
        cells.push(tunable);
    } else {
        cells.push(lower_camel(v.variability));
    }
    cells.push(esc(v.description));
    format!("<tr><td>{}</td></tr>\n", cells.join("</td><td>"))
}

fn range(min: Option<String>, max: Option<String>) -> String {
    match (min, max) {
        (None, None) => String::new(),
        (a, b) => format!(
            "[{}, {}]",
            a.unwrap_or_else(|| "−∞".into()),
            b.unwrap_or_else(|| "∞".into())
        ),
    }
}

/// The interfaces, from the model's declarations: for a model whose
/// `page.html` has no section of its own on them.
fn interfaces_section<M: fmi_layer::Model>(info: &ModelInfo<M>) -> String {
    let e = &info.default_experiment;
    let mut out = String::from(
        "<section id=\"interfaces\">\n<h2 id=\"interfaces-h\">Interfaces</h2>\n<ul>\n\
         <li>Co-Simulation, FMI 2.0 and 3.0: any communication step; the FMU state can be \
         got, set and serialized.</li>\n",
    );
    if M::MODEL_EXCHANGE {
        out.push_str(&format!(
            "<li>Model Exchange, FMI 2.0 and 3.0: {} continuous state{}, {} event indicator{}.</li>\n",
            info.n_states(),
            if info.n_states() == 1 { "" } else { "s" },
            M::N_EVENT_INDICATORS,
            if M::N_EVENT_INDICATORS == 1 { "" } else { "s" },
        ));
    }
    if M::PROVIDES_DIRECTIONAL_DERIVATIVE {
        out.push_str("<li>Directional derivatives: exact, from the model.</li>\n");
    }
    out.push_str(&format!(
        "<li>Default experiment: from {} s to {} s, step {} s, tolerance {}.</li>\n</ul>\n</section>\n",
        fmt_real(e.start_time),
        fmt_real(e.stop_time),
        fmt_real(e.step_size),
        fmt_real(e.tolerance)
    ));
    out
}

fn variables_section<M>(info: &ModelInfo<M>) -> String {
    let mut out = String::from(
        "<section id=\"variables\">\n<h2 id=\"variables-h\">Variables</h2>\n\
         <p>From the variable table the binary dispatches on, the same table \
         <code>modelDescription.xml</code> is written from. Values are SI; the display \
         unit is the one declared in the XML for tools that show one (bar, mm, mA, mm/s). \
         <em>vr</em> is the value reference.</p>\n",
    );
    for (causality, id, title) in GROUPS {
        let vars: Vec<_> = info
            .indexed()
            .filter(|(_, v)| v.causality == causality)
            .collect();
        if vars.is_empty() {
            continue;
        }
        let parameter = causality == Causality::Parameter;
        out.push_str(&format!("<h3 id=\"{id}\">{title} ({})</h3>\n", vars.len()));
        if parameter {
            out.push_str(
                "<p>A <strong>tunable</strong> parameter may be set between \
                 communication steps; a <em>fixed</em> one only before \
                 <code>fmi2ExitInitializationMode</code>.</p>\n",
            );
        }
        let last = if parameter { "tunable" } else { "variability" };
        out.push_str(&format!(
            "<div class=\"wide\"><table class=\"vars\">\n<tr><th>name</th><th>vr</th><th>type</th>\
             <th>unit</th><th>display</th><th>start</th><th>range</th>\
             <th>nominal</th><th>{last}</th><th>description</th></tr>\n"
        ));
        for (vr, v) in vars {
            out.push_str(&variable_row(vr, v, parameter));
        }
        out.push_str("</table></div>\n");
    }
    out.push_str("</section>\n");
    out
}

fn files_section(links: &Links) -> String {
    let mut out = String::from(
        "<section id=\"files\">\n<h2 id=\"files-h\">Files and licences</h2>\n<ul>\n\
         <li><a href=\"../modelDescription.xml\">modelDescription.xml</a>: the model \
         description</li>\n\
         <li><a href=\"model.md\">model.md</a>: the model's notes (its README), as \
         Markdown</li>\n\
         <li><a href=\"variables.md\">variables.md</a>: the variables, as a Markdown \
         table</li>\n",
    );
    for a in links.attachments {
        out.push_str(&format!("<li><a href=\"{0}\">{0}</a></li>\n", esc(a)));
    }
    out.push_str("</ul>\n");
    let id = links.identity;
    let who = if id.copyright.is_empty() {
        "This FMU".to_string()
    } else {
        id.copyright.replacen("Copyright (c) ", "© ", 1)
    };
    let own: Vec<String> = id
        .licence_names()
        .iter()
        .map(|n| format!("<a href=\"licenses/{0}\">{0}</a>", esc(n)))
        .collect();
    let choice = if id.license.contains(" OR ") {
        " at your option"
    } else {
        ""
    };
    let files = if own.is_empty() {
        String::new()
    } else {
        format!(": {}", own.join(", "))
    };
    out.push_str(&format!(
        "<p>{} is licensed under {}{choice}{files}. Its binaries statically \
         link the Rust standard library and the crates listed in \
         <a href=\"licenses/README.md\">licenses/README.md</a>; their licence files:</p>\n<ul>\n",
        esc(&who),
        esc(id.license_text()),
    ));
    for l in links.licences {
        if l.contains('/') {
            out.push_str(&format!(
                "<li><a href=\"licenses/{0}\">{0}</a></li>\n",
                esc(l)
            ));
        }
    }
    out.push_str("</ul>\n</section>\n");
    out
}

/// The table of contents, from every `<h2 id="…">` of the body.
fn contents(body: &str) -> String {
    let mut out = String::from("<nav><strong>Contents</strong><ol>\n");
    for part in body.split("<h2 id=\"").skip(1) {
        if let Some((id, rest)) = part.split_once("\">") {
            let title = rest.split_once("</h2>").map_or(rest, |(t, _)| t);
            out.push_str(&format!("<li><a href=\"#{id}\">{title}</a></li>\n"));
        }
    }
    out.push_str("</ol></nav>\n");
    out
}

/// The whole page.
pub fn page<M: fmi_layer::Model>(
    info: &ModelInfo<M>,
    readme: &str,
    fragment: &str,
    links: &Links,
    fmi: crate::Fmi,
) -> Result<String, String> {
    let (opening, notes) = split_readme(readme);
    let mut body = format!(
        "<section id=\"model\">\n<h2 id=\"model-h\">The model</h2>\n{}</section>\n",
        to_html(opening, 1)
    );
    body.push_str(&expand_math(fragment)?);
    if !fragment.contains("<section id=\"interfaces\">") {
        body.push_str(&interfaces_section(info));
    }
    body.push_str(&variables_section(info));
    if !notes.trim().is_empty() {
        body.push_str(&format!(
        "<section id=\"notes\">\n<h2 id=\"notes-h\">Model notes</h2>\n\
         <p class=\"note\">The model's full notes (also in <a href=\"model.md\">model.md</a>).</p>\n{}\
         </section>\n",
        to_html(notes, 1)
    ));
    }
    body.push_str(&files_section(links));
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{name} — FMU documentation</title>\n<style>{STYLE}</style></head><body><main>\n\
         <header><h1>{name}</h1>\n<p class=\"lead\">{desc}</p></header>\n{nav}{body}\
         <footer>FMI {version_fmi} FMU <code>{id}</code>, version {version}. This page was generated \
         by the packager from the model's variable table and notes; it loads nothing from \
         outside the FMU.</footer>\n</main></body></html>\n",
        name = esc(info.model_name),
        desc = esc(info.description),
        nav = contents(&body),
        id = esc(info.model_identifier),
        version = esc(info.version),
        version_fmi = if fmi == crate::Fmi::V2 { "2.0" } else { "3.0" },
    );
    // The page's own words name FMI 2.0's calls; FMI 3.0's page names its own.
    crate::versioned::for_version(&html, fmi)
}

#[cfg(all(test, feature = "workspace-models"))]
mod tests {
    use super::*;
    use fmi_layer::Model;

    #[test]
    fn every_model_page_renders_its_math_and_sections() {
        for fmu in crate::models::all() {
            let html = (fmu.html)(
                &fmu.doc,
                &crate::models::project_identity(),
                &["crate-1.0/LICENSE".into()],
                crate::Fmi::V2,
            )
            .unwrap_or_else(|e| panic!("{}: {e}", fmu.key));
            assert!(
                !html.contains("<eq") && !html.contains("<m>"),
                "{}",
                fmu.key
            );
            assert!(html.contains("<math display=\"block\">"), "{}", fmu.key);
            for id in ["model", "equations", "interfaces", "figures", "reference"] {
                assert!(
                    html.contains(&format!("<section id=\"{id}\">")),
                    "{}: {id}",
                    fmu.key
                );
                assert!(
                    html.contains(&format!("<a href=\"#{id}-h\">")),
                    "{}: {id}",
                    fmu.key
                );
            }
            assert!(html.contains("<a href=\"licenses/crate-1.0/LICENSE\">"));
            for (name, _) in &fmu.doc.attachments {
                assert!(html.contains(&format!("<a href=\"{name}\">")), "{name}");
            }
            assert_eq!(
                html.matches("<section").count(),
                html.matches("</section>").count()
            );
        }
    }

    #[test]
    fn variables_are_grouped_by_causality_with_display_units() {
        let fmu = &crate::models::all()[0];
        let html = (fmu.html)(
            &fmu.doc,
            &crate::models::project_identity(),
            &[],
            crate::Fmi::V2,
        )
        .unwrap();
        let at = |s: &str| html.find(s).unwrap_or_else(|| panic!("{s} missing"));
        assert!(at("id=\"var-parameters\"") < at("id=\"var-inputs\""));
        assert!(at("id=\"var-inputs\"") < at("id=\"var-outputs\""));
        // P1_start: Pa, shown in bar; u: A, shown in mA.
        assert!(html.contains(
            "<td><code>P1_start</code></td><td>16</td><td>Real</td><td>Pa</td><td>bar</td>"
        ));
        assert!(
            html.contains("<td><code>u</code></td><td>0</td><td>Real</td><td>A</td><td>mA</td>")
        );
    }

    #[test]
    fn a_model_without_a_page_gets_one_from_its_table_and_readme() {
        let id = crate::models::project_identity();
        let links = Links {
            attachments: &[],
            licences: &[],
            identity: &id,
        };
        let readme = "# D\n\nThe test equation.\n\n## More\n\nNotes.\n";
        let html = page(
            fmu_dahlquist::Dahlquist::info(),
            readme,
            "",
            &links,
            crate::Fmi::V2,
        )
        .unwrap();
        for id in ["model", "interfaces", "variables", "notes", "files"] {
            assert_eq!(
                html.matches(&format!("<section id=\"{id}\">")).count(),
                1,
                "{id}"
            );
        }
        assert!(html.contains("1 continuous state, 0 event indicators"));
        assert!(html.contains("from 0 s to 5 s, step 0.1 s"));
        // A page that has its own interfaces section keeps it alone.
        let own = "<section id=\"interfaces\"><h2 id=\"interfaces-h\">I</h2></section>";
        let html = page(
            fmu_dahlquist::Dahlquist::info(),
            readme,
            own,
            &links,
            crate::Fmi::V3,
        )
        .unwrap();
        assert_eq!(html.matches("<section id=\"interfaces\">").count(), 1);
        assert!(!html.contains("continuous state,"));
    }

    #[test]
    fn a_bad_equation_is_an_error() {
        assert!(expand_math("<eq n=\"1\">\\frac{a}</eq>").is_err());
        assert!(expand_math("<eq n=\"1\">a").is_err());
        assert_eq!(
            expand_math("x <m>a_1</m>.").unwrap(),
            "x <math><msub><mi>a</mi><mn>1</mn></msub></math>."
        );
    }
}
