//! The XML of a model that is not one of ours, as a new user writes it: a
//! mass-spring-damper with a local (the spring force, exposed for plotting)
//! and display units of its own, read back in both versions.

mod common;

use common::{attr, elements};
use fmi_layer::decl::{derivative, local, output, parameter};
use fmi_layer::{
    DefaultExperiment, Log, Model, ModelInfo, Reader, StepError, Variable, Writer, field, units,
};
use model_description::identity::Identity;
use model_description::{Fmi, model_description};

#[derive(Clone)]
struct Msd {
    m: f64,
    c: f64,
    x: f64,
    v: f64,
    n: i32,
}

impl Msd {
    fn spring(&self) -> f64 {
        -self.c * self.x
    }
}

static VARIABLES: &[Variable<Msd>] = &[
    parameter("m", "Mass").min(0.0).real("kg", 1.0, field!(m)),
    parameter("c", "Spring rate").real("N/m", 10.0, field!(c)),
    output("x", "Position")
        .no_display_unit()
        .initial_depends_on(&[])
        .real_out("m", |s| s.x),
    output("v", "Velocity")
        .initial_depends_on(&[])
        .real_out("m/s", |s| s.v),
    local("F_spring", "Spring force")
        .display_unit(units::KN)
        .real_out("N", Msd::spring),
    local("n_steps", "Steps taken")
        .discrete()
        .integer_out(|s| s.n),
    derivative("der(x)", "Velocity", "x")
        .depends_on(&["v"])
        .initial_depends_on(&[])
        .real_out("m/s", |s| s.v),
    derivative("der(v)", "Acceleration", "v")
        .depends_on(&["x"])
        .initial_depends_on(&["m", "c"])
        .real_out("m/s2", |s| s.spring() / s.m),
];

static INFO: ModelInfo<Msd> = ModelInfo {
    model_name: "Msd",
    model_identifier: "Msd",
    description: "A mass-spring-damper",
    version: "1",
    variables: VARIABLES,
    units: &[
        units::KG,
        units::N_PER_M,
        units::METRE,
        units::M_PER_S,
        units::NEWTON,
        units::M_PER_S2,
    ],
    enums: &[],
    log_categories: &[],
    default_experiment: DefaultExperiment::from_zero(1.0, 1e-6, 0.01),
};

impl Model for Msd {
    fn info() -> &'static ModelInfo<Self> {
        &INFO
    }
    fn blank() -> Self {
        Msd {
            m: 0.0,
            c: 0.0,
            x: 0.1,
            v: 0.0,
            n: 0,
        }
    }
    fn initialize(&mut self, _: &mut dyn Log) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _: f64, h: f64, _: &mut dyn Log) -> Result<(), StepError> {
        self.v += h * self.spring() / self.m;
        self.x += h * self.v;
        self.n += 1;
        Ok(())
    }
    fn save_state(&self, w: &mut Writer) {
        w.f64(self.x);
        w.f64(self.v);
        w.i32(self.n);
    }
    fn load_state(&mut self, r: &mut Reader) -> Result<(), String> {
        self.x = r.f64()?;
        self.v = r.f64()?;
        self.n = r.i32()?;
        Ok(())
    }
    const MODEL_EXCHANGE: bool = true;
}

type Element = (String, Vec<(String, String)>);

fn xml(fmi: Fmi) -> Vec<Element> {
    elements(
        &model_description(
            fmi,
            &INFO,
            &Identity::default(),
            "test",
            "2024-01-01T00:00:00Z",
        )
        .unwrap(),
    )
}

/// The attributes of the variable `name` (FMI 2.0: the `<ScalarVariable>`'s
/// and its type element's), with the type element's name.
fn variable(els: &[Element], name: &str) -> (String, Vec<(String, String)>) {
    let i = els
        .iter()
        .position(|e| attr(&e.1, "name") == Some(name) && e.0 != "Unit")
        .unwrap_or_else(|| panic!("no variable {name}"));
    if els[i].0 == "ScalarVariable" {
        let mut a = els[i].1.clone();
        a.extend(els[i + 1].1.iter().cloned());
        (els[i + 1].0.clone(), a)
    } else {
        els[i].clone()
    }
}

#[test]
fn the_table_is_consistent() {
    fmi_layer::assert_table_ok::<Msd>();
}

#[test]
fn locals_are_calculated_locals_outside_model_structure() {
    for (fmi, real, int, key) in [
        (Fmi::V2, "Real", "Integer", "index"),
        (Fmi::V3, "Float64", "Int32", "valueReference"),
    ] {
        let els = xml(fmi);
        for (name, element, variability, vr) in [
            ("F_spring", real, "continuous", 4),
            ("n_steps", int, "discrete", 5),
        ] {
            let (ty, a) = variable(&els, name);
            assert_eq!(ty, element, "{fmi:?} {name}");
            assert_eq!(attr(&a, "causality"), Some("local"), "{fmi:?} {name}");
            assert_eq!(attr(&a, "variability"), Some(variability));
            assert_eq!(attr(&a, "initial"), Some("calculated"));
            assert_eq!(attr(&a, "valueReference"), Some(vr.to_string().as_str()));
            assert_eq!(attr(&a, "start"), None);
            assert_eq!(attr(&a, "derivative"), None);
            // Not an output, a derivative or an initial unknown.
            let reference = fmi.pick_reference(vr);
            let structure = els.iter().position(|e| e.0 == "ModelStructure").unwrap();
            assert!(
                !els[structure..]
                    .iter()
                    .any(|e| attr(&e.1, key) == Some(reference.as_str())),
                "{fmi:?}: {name} in ModelStructure"
            );
        }
        let (_, f) = variable(&els, "F_spring");
        assert_eq!(attr(&f, "unit"), Some("N"));
    }
}

/// How each version refers to value reference `vr` in ModelStructure.
trait Reference {
    fn pick_reference(self, vr: u32) -> String;
}

impl Reference for Fmi {
    fn pick_reference(self, vr: u32) -> String {
        match self {
            Fmi::V2 => (vr + 1).to_string(),
            Fmi::V3 => vr.to_string(),
        }
    }
}

#[test]
fn display_units_are_the_variables_own_and_each_is_defined() {
    for fmi in [Fmi::V2, Fmi::V3] {
        let els = xml(fmi);
        let shown = |name: &str| {
            let (_, a) = variable(&els, name);
            attr(&a, "displayUnit").map(str::to_string)
        };
        assert_eq!(shown("F_spring").as_deref(), Some("kN"), "{fmi:?}");
        assert_eq!(shown("x"), None, "{fmi:?}: no display unit");
        assert_eq!(shown("v").as_deref(), Some("mm/s"), "{fmi:?}: the default");
        // Each display unit under its unit, once: N has kN (used), m keeps
        // its default mm (unused here, as for every table).
        let units = els.iter().position(|e| e.0 == "UnitDefinitions").unwrap();
        let mut under = Vec::new();
        let mut unit = String::new();
        for e in els[units + 1..]
            .iter()
            .take_while(|e| e.0 != "LogCategories")
        {
            match e.0.as_str() {
                "Unit" => unit = attr(&e.1, "name").unwrap().to_string(),
                "DisplayUnit" => under.push((
                    unit.clone(),
                    attr(&e.1, "name").unwrap().to_string(),
                    attr(&e.1, "factor").unwrap().to_string(),
                )),
                _ => {}
            }
        }
        let expected = [
            ("m", "mm", "1000"),
            ("m/s", "mm/s", "1000"),
            ("N", "kN", "0.001"),
        ];
        let expected: Vec<_> = expected
            .iter()
            .map(|(u, d, f)| (u.to_string(), d.to_string(), f.to_string()))
            .collect();
        assert_eq!(under, expected, "{fmi:?}");
    }
}
