//! The generated modelDescription.xml of both FMUs: well-formed, complete,
//! reproducible, and consistent with the table the runtime dispatches on.

use model_description::Fmi;
use model_description::date::FALLBACK;
use model_description::models::{all, project_identity};
mod common;

use common::{attr, elements};

#[test]
fn reproducible_and_well_formed() {
    for fmu in all() {
        let a = (fmu.xml)(Fmi::V2, &project_identity(), "tool", FALLBACK).unwrap();
        let b = (fmu.xml)(Fmi::V2, &project_identity(), "tool", FALLBACK).unwrap();
        assert_eq!(a, b, "{}: not byte-identical", fmu.key);
        assert!(!elements(&a).is_empty());
    }
}

#[test]
fn required_attributes_and_sections() {
    let mut guids = Vec::new();
    for fmu in all() {
        let xml = (fmu.xml)(Fmi::V2, &project_identity(), "tool", FALLBACK).unwrap();
        let els = elements(&xml);
        let root = &els[0];
        assert_eq!(root.0, "fmiModelDescription");
        assert_eq!(attr(&root.1, "fmiVersion"), Some("2.0"));
        assert_eq!(
            attr(&root.1, "variableNamingConvention"),
            Some("structured")
        );
        assert_eq!(attr(&root.1, "numberOfEventIndicators"), Some("0"));
        guids.push(attr(&root.1, "guid").unwrap().to_string());
        let cs = els.iter().find(|e| e.0 == "CoSimulation").unwrap();
        assert_eq!(attr(&cs.1, "modelIdentifier"), Some(fmu.model_identifier));
        assert_eq!(attr(&cs.1, "canGetAndSetFMUstate"), Some("true"));
        assert_eq!(attr(&cs.1, "canSerializeFMUstate"), Some("true"));
        for section in [
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure",
            "Outputs",
        ] {
            assert!(
                els.iter().any(|e| e.0 == section),
                "{}: no {section}",
                fmu.key
            );
        }
        // Every variable has a description; every Real a declared unit.
        let units: Vec<&str> = els
            .iter()
            .filter(|e| e.0 == "Unit")
            .filter_map(|e| attr(&e.1, "name"))
            .collect();
        let mut n_vars = 0;
        for (i, e) in els.iter().enumerate() {
            if e.0 == "ScalarVariable" {
                n_vars += 1;
                assert!(attr(&e.1, "description").is_some_and(|d| !d.is_empty()));
                let ty = &els[i + 1];
                if ty.0 == "Real" {
                    let u = attr(&ty.1, "unit").expect("a unit on every Real");
                    assert!(units.contains(&u), "unit {u} not declared");
                }
            }
        }
        assert_eq!(
            n_vars, fmu.n_variables,
            "{}: one ScalarVariable per table entry",
            fmu.key
        );
        assert!(n_vars > 0);
        // Output indices point at outputs.
        let vars: Vec<_> = els.iter().filter(|e| e.0 == "ScalarVariable").collect();
        let outputs_at = els.iter().position(|e| e.0 == "Outputs").unwrap();
        for e in els[outputs_at + 1..]
            .iter()
            .take_while(|e| e.0 == "Unknown")
        {
            let idx: usize = attr(&e.1, "index").unwrap().parse().unwrap();
            assert_eq!(attr(&vars[idx - 1].1, "causality"), Some("output"));
        }
    }
    for (i, g) in guids.iter().enumerate() {
        assert!(!guids[..i].contains(g), "two FMUs share the GUID {g}");
    }
}

/// The C constants say what the XML says: `<id>_vr_<name>` equals the
/// variable's valueReference, for every variable of every model, and the
/// committed header holds exactly these enums.
#[test]
fn value_reference_constants_match_the_xml() {
    let mut enums = Vec::new();
    for fmu in all() {
        let xml = (fmu.xml)(Fmi::V2, &project_identity(), "test", FALLBACK).unwrap();
        let text = (fmu.vr_enum)();
        let els = elements(&xml);
        let mut n = 0;
        for e in els.iter().filter(|e| e.0 == "ScalarVariable") {
            let name = attr(&e.1, "name")
                .unwrap()
                .replace(|c: char| !c.is_ascii_alphanumeric(), "_");
            let vr = attr(&e.1, "valueReference").unwrap();
            let line = format!("    {}_vr_{name} = {vr},\n", fmu.model_identifier);
            assert!(text.contains(&line), "{line:?} not in\n{text}");
            n += 1;
        }
        assert_eq!(text.matches(" = ").count(), n, "{}", fmu.key);
        enums.push(text);
    }
    let committed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../include/fmu_value_references.h"
    ))
    .unwrap();
    assert_eq!(
        committed,
        model_description::header::value_references_h(&enums)
    );
}
