//! The rules of the FMI 2.0 and 3.0 schemas (fmi2ModelDescription.xsd,
//! fmi3ModelDescription.xsd) that a master relies on when it loads an FMU,
//! written out as code (no XSD engine is linked):
//! the root's required attributes, at least one interface with a
//! `modelIdentifier` that is a C name, unique variable names and value
//! references, one type element per FMI 2.0 variable, the enumerated values
//! of causality, variability and initial, numbers where numbers belong,
//! declared units and types, and the ModelStructure's references.

use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::BTreeSet;

/// FMI 2.0's causalities (FMI 3.0 adds structuralParameter).
const CAUSALITIES: &[&str] = &[
    "parameter",
    "calculatedParameter",
    "input",
    "output",
    "local",
    "independent",
];

/// An element: its name, attributes and children.
#[derive(Debug, Default)]
pub struct Node {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Node>,
}

impl Node {
    pub fn attr(&self, k: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(a, _)| a == k)
            .map(|(_, v)| v.as_str())
    }

    fn kids<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    fn kid(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
}

fn parse_tree(xml: &[u8]) -> Result<Node, String> {
    let text = std::str::from_utf8(xml).map_err(|e| format!("not UTF-8: {e}"))?;
    let mut r = Reader::from_str(text);
    let mut stack: Vec<Node> = vec![Node::default()];
    loop {
        let ev = r
            .read_event()
            .map_err(|e| format!("not well-formed at byte {}: {e}", r.buffer_position()))?;
        let open = |e: &quick_xml::events::BytesStart| -> Result<Node, String> {
            let mut n = Node {
                name: String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                ..Node::default()
            };
            for a in e.attributes() {
                let a = a.map_err(|e| format!("bad attribute: {e}"))?;
                let v = a
                    .unescape_value()
                    .map_err(|e| format!("bad attribute value: {e}"))?;
                n.attrs.push((
                    String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                    v.into_owned(),
                ));
            }
            Ok(n)
        };
        match ev {
            Event::Start(e) => stack.push(open(&e)?),
            Event::Empty(e) => {
                let n = open(&e)?;
                stack.last_mut().ok_or("unbalanced")?.children.push(n);
            }
            Event::End(_) => {
                let n = stack.pop().ok_or("unbalanced end tag")?;
                stack
                    .last_mut()
                    .ok_or("unbalanced end tag")?
                    .children
                    .push(n);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if stack.len() != 1 {
        return Err("not well-formed: an element is not closed".into());
    }
    let mut doc = stack.pop().unwrap_or_default();
    match doc.children.len() {
        1 => Ok(doc.children.remove(0)),
        0 => Err("no root element".into()),
        _ => Err("more than one root element".into()),
    }
}

/// What `check` needs of a model description, and its faults.
pub struct Description {
    /// 2 or 3.
    pub version: u8,
    /// The guid (FMI 2.0) or instantiationToken (FMI 3.0).
    pub token: String,
    /// (interface element, modelIdentifier) of each interface declared.
    pub interfaces: Vec<(String, String)>,
    pub faults: Vec<String>,
}

impl Description {
    pub fn model_identifiers(&self) -> Vec<&str> {
        let mut ids: Vec<&str> = self.interfaces.iter().map(|(_, id)| id.as_str()).collect();
        ids.sort();
        ids.dedup();
        ids
    }

    pub fn has(&self, interface: &str) -> bool {
        self.interfaces.iter().any(|(i, _)| i == interface)
    }

    /// Fails only when the XML cannot be read as a model description at all.
    pub fn parse(xml: &[u8]) -> Result<Description, String> {
        let root = parse_tree(xml)?;
        if root.name != "fmiModelDescription" {
            return Err(format!(
                "the root is <{}>, not <fmiModelDescription>",
                root.name
            ));
        }
        let version = match root.attr("fmiVersion") {
            Some("2.0") => 2,
            Some(v) if v.starts_with("3.") => 3,
            Some(v) => return Err(format!("fmiVersion=\"{v}\" is neither 2.0 nor 3.x")),
            None => return Err("the root has no fmiVersion".into()),
        };
        let mut d = Description {
            version,
            token: String::new(),
            interfaces: Vec::new(),
            faults: Vec::new(),
        };
        d.check(&root);
        Ok(d)
    }

    fn fault(&mut self, f: String) {
        self.faults.push(f);
    }

    fn check(&mut self, root: &Node) {
        let token_attr = if self.version == 2 {
            "guid"
        } else {
            "instantiationToken"
        };
        for a in ["modelName", token_attr] {
            if root.attr(a).is_none_or(|v| v.is_empty()) {
                self.fault(format!("<fmiModelDescription> has no {a}"));
            }
        }
        self.token = root.attr(token_attr).unwrap_or("").to_string();
        if let Some(n) = root.attr("numberOfEventIndicators") {
            if n.parse::<u32>().is_err() {
                self.fault(format!(
                    "numberOfEventIndicators=\"{n}\" is not an unsigned integer"
                ));
            }
        }
        let interfaces: &[&str] = if self.version == 2 {
            &["ModelExchange", "CoSimulation"]
        } else {
            &["ModelExchange", "CoSimulation", "ScheduledExecution"]
        };
        for i in interfaces {
            if let Some(n) = root.kid(i) {
                match n.attr("modelIdentifier") {
                    Some(id) if is_c_name(id) => self.interfaces.push((i.to_string(), id.into())),
                    Some(id) => {
                        self.fault(format!("<{i}> modelIdentifier=\"{id}\" is not a C name"))
                    }
                    None => self.fault(format!("<{i}> has no modelIdentifier")),
                }
            }
        }
        if self.interfaces.is_empty() && !self.faults.iter().any(|f| f.contains("modelIdentifier"))
        {
            self.fault(format!(
                "no interface: none of <{}>",
                interfaces.join(">, <")
            ));
        }
        let units: BTreeSet<&str> = root
            .kid("UnitDefinitions")
            .into_iter()
            .flat_map(|u| u.kids("Unit"))
            .filter_map(|u| u.attr("name"))
            .collect();
        let types: BTreeSet<&str> = root
            .kid("TypeDefinitions")
            .into_iter()
            .flat_map(|t| t.children.iter())
            .filter_map(|t| t.attr("name"))
            .collect();
        let Some(vars) = root.kid("ModelVariables") else {
            self.fault("no <ModelVariables>".into());
            return;
        };
        if self.version == 2 {
            self.variables2(vars, &units, &types);
        } else {
            self.variables3(vars, &units, &types);
        }
        match root.kid("ModelStructure") {
            None => self.fault("no <ModelStructure>".into()),
            Some(ms) if self.version == 2 => {
                let n = vars.kids("ScalarVariable").count();
                self.structure2(ms, n);
            }
            Some(ms) => {
                let vrs: BTreeSet<u32> = vars
                    .children
                    .iter()
                    .filter_map(|v| v.attr("valueReference")?.parse().ok())
                    .collect();
                self.structure3(ms, &vrs);
            }
        }
    }

    /// Name, value reference and the enumerated attributes, common to both.
    fn variable_common(
        &mut self,
        v: &Node,
        at: usize,
        names: &mut BTreeSet<String>,
        vrs: &mut BTreeSet<(String, u32)>,
        causalities: &[&str],
        vr_kind: &str,
    ) -> String {
        let name = match v.attr("name") {
            Some(n) if !n.is_empty() => n.to_string(),
            _ => {
                self.fault(format!("variable {at} has no name"));
                format!("#{at}")
            }
        };
        if !names.insert(name.clone()) {
            self.fault(format!("{name}: the name is used twice"));
        }
        match v.attr("valueReference").map(str::parse::<u32>) {
            Some(Ok(vr)) => {
                if !vrs.insert((vr_kind.to_string(), vr)) {
                    self.fault(format!("{name}: valueReference {vr} is used twice"));
                }
            }
            Some(Err(_)) => {
                self.fault(format!("{name}: valueReference is not an unsigned integer"))
            }
            None => self.fault(format!("{name}: no valueReference")),
        }
        let enums: [(&str, &[&str]); 3] = [
            ("causality", causalities),
            (
                "variability",
                &["constant", "fixed", "tunable", "discrete", "continuous"],
            ),
            ("initial", &["exact", "approx", "calculated"]),
        ];
        for (attr, allowed) in enums {
            if let Some(x) = v.attr(attr) {
                if !allowed.contains(&x) {
                    self.fault(format!(
                        "{name}: {attr}=\"{x}\" is not one of {}",
                        allowed.join(", ")
                    ));
                }
            }
        }
        name
    }

    fn typed_attrs(
        &mut self,
        name: &str,
        t: &Node,
        units: &BTreeSet<&str>,
        types: &BTreeSet<&str>,
    ) {
        for a in ["start", "min", "max", "nominal"] {
            if let Some(x) = t.attr(a) {
                let numeric = matches!(
                    t.name.as_str(),
                    "Real"
                        | "Integer"
                        | "Float64"
                        | "Float32"
                        | "Int8"
                        | "Int16"
                        | "Int32"
                        | "Int64"
                        | "UInt8"
                        | "UInt16"
                        | "UInt32"
                        | "UInt64"
                );
                if numeric && x.split_whitespace().any(|w| w.parse::<f64>().is_err()) {
                    self.fault(format!("{name}: {a}=\"{x}\" is not a number"));
                }
            }
        }
        if let Some(u) = t.attr("unit") {
            if !units.contains(u) {
                self.fault(format!("{name}: unit \"{u}\" is not in <UnitDefinitions>"));
            }
        }
        if let Some(d) = t.attr("declaredType") {
            if !types.contains(d) {
                self.fault(format!(
                    "{name}: declaredType \"{d}\" is not in <TypeDefinitions>"
                ));
            }
        }
    }

    fn variables2(&mut self, vars: &Node, units: &BTreeSet<&str>, types: &BTreeSet<&str>) {
        let (mut names, mut vrs) = (BTreeSet::new(), BTreeSet::new());
        let n = vars.kids("ScalarVariable").count();
        for (i, v) in vars.kids("ScalarVariable").enumerate() {
            let typed: Vec<&Node> = v
                .children
                .iter()
                .filter(|c| {
                    ["Real", "Integer", "Boolean", "String", "Enumeration"]
                        .contains(&c.name.as_str())
                })
                .collect();
            // FMI 2.0 value references are unique per base type (an
            // Enumeration is an Integer).
            let kind = match typed.first().map(|t| t.name.as_str()) {
                Some("Enumeration") => "Integer",
                Some(k) => k,
                None => "",
            };
            let name = self.variable_common(v, i + 1, &mut names, &mut vrs, CAUSALITIES, kind);
            if let [t] = typed.as_slice() {
                self.typed_attrs(&name, t, units, types);
                if let Some(d) = t.attr("derivative") {
                    if d.parse::<usize>().map_or(true, |d| d < 1 || d > n) {
                        self.fault(format!(
                            "{name}: derivative=\"{d}\" is not the index of a variable"
                        ));
                    }
                }
            } else {
                self.fault(format!(
                    "{name}: {} type elements (Real, Integer, Boolean, String or Enumeration), not one",
                    typed.len()
                ));
            }
        }
    }

    fn variables3(&mut self, vars: &Node, units: &BTreeSet<&str>, types: &BTreeSet<&str>) {
        let (mut names, mut vrs) = (BTreeSet::new(), BTreeSet::new());
        let kinds = [
            "Float32",
            "Float64",
            "Int8",
            "UInt8",
            "Int16",
            "UInt16",
            "Int32",
            "UInt32",
            "Int64",
            "UInt64",
            "Boolean",
            "String",
            "Binary",
            "Enumeration",
            "Clock",
        ];
        let causalities = [CAUSALITIES, &["structuralParameter"]].concat();
        for (i, v) in vars.children.iter().enumerate() {
            if !kinds.contains(&v.name.as_str()) {
                self.fault(format!(
                    "<{}> in <ModelVariables> is not a variable type",
                    v.name
                ));
                continue;
            }
            let name = self.variable_common(v, i + 1, &mut names, &mut vrs, &causalities, "all");
            self.typed_attrs(&name, v, units, types);
        }
    }

    fn structure2(&mut self, ms: &Node, n: usize) {
        for part in ["Outputs", "Derivatives", "InitialUnknowns"] {
            for u in ms.kids(part).flat_map(|p| p.kids("Unknown")) {
                let index = u.attr("index").unwrap_or("");
                if index.parse::<usize>().map_or(true, |i| i < 1 || i > n) {
                    self.fault(format!(
                        "<ModelStructure><{part}>: index=\"{index}\" is not a variable"
                    ));
                }
                self.dependencies(part, u, |d| {
                    d.parse::<usize>().is_ok_and(|i| i >= 1 && i <= n)
                });
            }
        }
    }

    fn structure3(&mut self, ms: &Node, vrs: &BTreeSet<u32>) {
        for u in &ms.children {
            let vr = u.attr("valueReference").unwrap_or("");
            if !vr.parse::<u32>().is_ok_and(|v| vrs.contains(&v)) {
                self.fault(format!(
                    "<ModelStructure><{}>: valueReference=\"{vr}\" is not a variable",
                    u.name
                ));
            }
            self.dependencies(&u.name, u, |d| {
                d.parse::<u32>().is_ok_and(|v| vrs.contains(&v))
            });
        }
    }

    fn dependencies(&mut self, part: &str, u: &Node, known: impl Fn(&str) -> bool) {
        let deps: Vec<&str> = u
            .attr("dependencies")
            .unwrap_or("")
            .split_whitespace()
            .collect();
        for d in &deps {
            if !known(d) {
                self.fault(format!(
                    "<ModelStructure><{part}>: dependency \"{d}\" is not a variable"
                ));
            }
        }
        if let Some(kinds) = u.attr("dependenciesKind") {
            let kinds: Vec<&str> = kinds.split_whitespace().collect();
            if kinds.len() != deps.len() {
                self.fault(format!(
                    "<ModelStructure><{part}>: {} dependenciesKind for {} dependencies",
                    kinds.len(),
                    deps.len()
                ));
            }
            let allowed = ["dependent", "constant", "fixed", "tunable", "discrete"];
            for k in kinds.iter().filter(|k| !allowed.contains(k)) {
                self.fault(format!(
                    "<ModelStructure><{part}>: dependenciesKind \"{k}\" is unknown"
                ));
            }
        }
    }
}

/// A C identifier: what a modelIdentifier must be (it names the binary and,
/// for static linking, prefixes the functions).
fn is_c_name(s: &str) -> bool {
    s.chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}
