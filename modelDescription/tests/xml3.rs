//! The FMI 3.0 modelDescription.xml of every FMU, read back and held against
//! the FMI 2.0 one of the same table (the expected values are FMI 2.0's, or
//! the FMI 3.0 standard's).

mod common;

use common::{attr, elements};
use model_description::Fmi;
use model_description::date::FALLBACK;
use model_description::fmu::Fmu;
use model_description::models::{all, project_identity};
use model_description::xml3::TIME_VR;

type Element = (String, Vec<(String, String)>);

fn both(fmu: &Fmu) -> (Vec<Element>, Vec<Element>) {
    let xml2 = (fmu.xml)(Fmi::V2, &project_identity(), "tool", FALLBACK).unwrap();
    let xml3 = (fmu.xml)(Fmi::V3, &project_identity(), "tool", FALLBACK).unwrap();
    (elements(&xml2), elements(&xml3))
}

fn find<'a>(els: &'a [Element], name: &str) -> Option<&'a Element> {
    els.iter().find(|e| e.0 == name)
}

fn get<'a>(e: &'a Element, key: &str) -> Option<&'a str> {
    attr(&e.1, key)
}

/// FMI 2.0's variables: the `<ScalarVariable>`'s attributes and its type
/// element's, with the type's name under the key `type`.
fn fmi2_variables(els: &[Element]) -> Vec<Vec<(String, String)>> {
    els.iter()
        .enumerate()
        .filter(|(_, e)| e.0 == "ScalarVariable")
        .map(|(i, e)| {
            let ty = &els[i + 1];
            let mut a = e.1.clone();
            a.extend(ty.1.iter().cloned());
            a.push(("type".into(), ty.0.clone()));
            a
        })
        .collect()
}

/// FMI 3.0's variables, in order: the elements inside `<ModelVariables>`,
/// with the element's name under the key `type`.
fn fmi3_variables(els: &[Element]) -> Vec<Vec<(String, String)>> {
    let from = els.iter().position(|e| e.0 == "ModelVariables").unwrap() + 1;
    let to = els.iter().position(|e| e.0 == "ModelStructure").unwrap();
    els[from..to]
        .iter()
        .map(|e| {
            let mut a = e.1.clone();
            a.push(("type".into(), e.0.clone()));
            a
        })
        .collect()
}

fn sorted(mut a: Vec<(String, String)>) -> Vec<(String, String)> {
    a.sort();
    a
}

#[test]
fn reproducible_root_and_instantiation_token() {
    for fmu in all() {
        let a = (fmu.xml)(Fmi::V3, &project_identity(), "tool", FALLBACK).unwrap();
        assert_eq!(
            a,
            (fmu.xml)(Fmi::V3, &project_identity(), "tool", FALLBACK).unwrap(),
            "{}",
            fmu.key
        );
        let (e2, e3) = both(&fmu);
        let (r2, r3) = (&e2[0], &e3[0]);
        assert_eq!(r3.0, "fmiModelDescription");
        assert_eq!(get(r3, "fmiVersion"), Some("3.0"));
        assert_eq!(get(r3, "instantiationToken"), get(r2, "guid"));
        assert!(get(r3, "guid").is_none() && get(r3, "numberOfEventIndicators").is_none());
        for key in [
            "modelName",
            "description",
            "version",
            "copyright",
            "license",
            "generationTool",
            "generationDateAndTime",
            "variableNamingConvention",
        ] {
            assert_eq!(get(r3, key), get(r2, key), "{}: {key}", fmu.key);
        }
        let d = find(&e3, "DefaultExperiment").unwrap();
        assert_eq!(d.1, find(&e2, "DefaultExperiment").unwrap().1);
    }
}

#[test]
fn interface_flags() {
    // The attributes of fmi3InterfaceType and its two extensions (FMI 3.0
    // schema); the values are what the layer implements.
    let common = "needsExecutionTool=false canBeInstantiatedOnlyOncePerProcess=false \
                  canGetAndSetFMUState=true canSerializeFMUState=true";
    let me = "needsCompletedIntegratorStep=true providesEvaluateDiscreteStates=false";
    let cs = "canHandleVariableCommunicationStepSize=true maxOutputDerivativeOrder=0 \
              providesIntermediateUpdate=false mightReturnEarlyFromDoStep=false \
              canReturnEarlyAfterIntermediateUpdate=false hasEventMode=false \
              providesEvaluateDiscreteStates=false";
    let pairs = |text: &'static str| text.split_whitespace().map(|p| p.split_once('=').unwrap());
    for fmu in all() {
        let (e2, e3) = both(&fmu);
        for (element, own) in [("ModelExchange", me), ("CoSimulation", cs)] {
            let i2 = find(&e2, element);
            let Some(i3) = find(&e3, element) else {
                assert!(i2.is_none(), "{}: no FMI 3.0 {element}", fmu.key);
                continue;
            };
            let directional = get(i2.unwrap(), "providesDirectionalDerivative").unwrap();
            let mut expected = vec![("modelIdentifier", fmu.model_identifier)];
            expected.extend(pairs(common).chain(pairs(own)));
            let mut expected: Vec<(String, String)> = expected
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            for k in [
                "providesDirectionalDerivatives",
                "providesAdjointDerivatives",
            ] {
                expected.push((k.into(), directional.into()));
            }
            assert_eq!(
                sorted(i3.1.clone()),
                sorted(expected),
                "{} {element}",
                fmu.key
            );
        }
    }
}

#[test]
fn units_enumerations_and_log_categories() {
    let unit_parts = ["Unit", "BaseUnit", "DisplayUnit"];
    for fmu in all() {
        let (e2, e3) = both(&fmu);
        let units = |els: &[Element]| -> Vec<Element> {
            els.iter()
                .filter(|e| unit_parts.contains(&e.0.as_str()))
                .cloned()
                .collect()
        };
        assert_eq!(units(&e3), units(&e2), "{}", fmu.key);
        // FMI 2.0 <SimpleType><Enumeration><Item/>… is FMI 3.0
        // <EnumerationType><Item/>….
        let enums = |els: &[Element], ty: &str| -> Vec<Element> {
            els.iter()
                .filter(|e| e.0 == ty || e.0 == "Item")
                .map(|e| {
                    (
                        if e.0 == ty {
                            "type".into()
                        } else {
                            e.0.clone()
                        },
                        e.1.clone(),
                    )
                })
                .collect()
        };
        assert_eq!(enums(&e3, "EnumerationType"), enums(&e2, "SimpleType"));
        assert!(find(&e3, "SimpleType").is_none() && find(&e3, "Float64Type").is_none());
        let categories = |els: &[Element]| -> Vec<Option<String>> {
            els.iter()
                .filter(|e| e.0 == "Category")
                .map(|e| get(e, "name").map(String::from))
                .collect()
        };
        assert_eq!(categories(&e3), categories(&e2));
        assert!(!categories(&e3).is_empty());
    }
    // Independent of the table: the SI base units of Pa and the bar.
    let plant = all()
        .into_iter()
        .find(|f| f.model_identifier == "HydraulicServo");
    let (_, e3) = both(&plant.unwrap());
    let pa = e3
        .iter()
        .position(|e| e.0 == "Unit" && get(e, "name") == Some("Pa"))
        .unwrap();
    let base: Vec<_> = ["kg", "m", "s", "A"].map(|k| get(&e3[pa + 1], k)).into();
    assert_eq!(base, [Some("1"), Some("-1"), Some("-2"), None]);
    assert_eq!(get(&e3[pa + 2], "name"), Some("bar"));
    assert_eq!(get(&e3[pa + 2], "factor").unwrap().parse(), Ok(1e-5));
}

#[test]
fn controller_law_is_an_enumeration() {
    // The items as the README documents them.
    let ctrl = all()
        .into_iter()
        .find(|f| f.model_identifier == "IntegralSMC");
    let (_, e3) = both(&ctrl.unwrap());
    let law = e3.iter().find(|e| get(e, "name") == Some("law")).unwrap();
    assert_eq!(law.0, "Enumeration");
    let ty = get(law, "declaredType").unwrap();
    let at = e3
        .iter()
        .position(|e| e.0 == "EnumerationType" && get(e, "name") == Some(ty))
        .unwrap();
    let items: Vec<_> = e3[at + 1..]
        .iter()
        .take_while(|e| e.0 == "Item")
        .map(|e| (get(e, "value").unwrap(), get(e, "name").unwrap()))
        .collect();
    let expected = [
        ("1", "P"),
        ("2", "PI"),
        ("3", "PI_antiwindup"),
        ("4", "ISMC"),
        ("5", "ISMC_realizable"),
    ];
    assert_eq!(items, expected);
}

#[test]
fn time_is_the_one_independent_variable() {
    assert_eq!(TIME_VR, 2_147_483_647);
    for fmu in all() {
        let (_, e3) = both(&fmu);
        let vars = fmi3_variables(&e3);
        let time: Vec<_> = vars
            .iter()
            .filter(|v| attr(v, "causality") == Some("independent"))
            .collect();
        assert_eq!(time.len(), 1, "{}", fmu.key);
        let expected = [
            ("name", "time"),
            ("valueReference", "2147483647"),
            ("causality", "independent"),
            ("variability", "continuous"),
            ("description", "Simulation time"),
            ("type", "Float64"),
        ]
        .map(|(k, v)| (k.to_string(), v.to_string()));
        assert_eq!(sorted(time[0].clone()), sorted(expected.to_vec()));
        assert_eq!(&vars[0], time[0], "{}: time first", fmu.key);
        let named_time = vars.iter().filter(|v| attr(v, "name") == Some("time"));
        assert_eq!(named_time.count(), 1);
    }
}

#[test]
fn every_variable_with_its_fmi2_value_reference_and_type() {
    for fmu in all() {
        let (e2, e3) = both(&fmu);
        let v2 = fmi2_variables(&e2);
        let v3 = fmi3_variables(&e3);
        assert_eq!(v2.len(), fmu.n_variables);
        assert_eq!(v3.len(), v2.len() + 1, "{}: the table's and time", fmu.key);
        for (a2, a3) in v2.iter().zip(&v3[1..]) {
            let name = attr(a2, "name").unwrap();
            // Same name and value reference, in the same order; FMI 3.0's
            // type for FMI 2.0's; `derivative` the state's value reference
            // for FMI 2.0's index; every other attribute the same.
            let ty2 = attr(a2, "type").unwrap();
            let ty3 = match ty2 {
                "Real" => "Float64",
                "Integer" => "Int32",
                other => other, // Boolean, Enumeration
            };
            let mut expected: Vec<(String, String)> = a2
                .iter()
                .filter(|(k, _)| k != "type" && k != "derivative")
                .cloned()
                .collect();
            expected.push(("type".into(), ty3.into()));
            if let Some(index) = attr(a2, "derivative") {
                let state = &v2[index.parse::<usize>().unwrap() - 1];
                let vr = attr(state, "valueReference").unwrap();
                expected.push(("derivative".into(), vr.into()));
            }
            assert_eq!(sorted(a3.clone()), sorted(expected), "{}: {name}", fmu.key);
            if let Some(start) = attr(a3, "start").filter(|_| ty3 == "Boolean") {
                assert!(start == "true" || start == "false", "{name}: {start}");
            }
        }
    }
}

/// ModelStructure as (list, value reference, dependencies, dependenciesKind).
type Unknowns = Vec<(&'static str, String, Option<String>, Option<String>)>;

#[test]
fn model_structure_is_fmi2s_in_value_references() {
    let lists = [
        ("Outputs", "Output"),
        ("Derivatives", "ContinuousStateDerivative"),
        ("InitialUnknowns", "InitialUnknown"),
    ];
    for fmu in all() {
        let (e2, e3) = both(&fmu);
        let v2 = fmi2_variables(&e2);
        let vr_of = |index: &str| -> String {
            let i: usize = index.parse().unwrap();
            attr(&v2[i - 1], "valueReference").unwrap().to_string()
        };
        let mut expected: Unknowns = Vec::new();
        for (group, element) in lists {
            let Some(at) = e2.iter().position(|e| e.0 == group) else {
                continue;
            };
            for u in e2[at + 1..].iter().take_while(|e| e.0 == "Unknown") {
                let deps = get(u, "dependencies").map(|d| {
                    let vrs: Vec<String> = d.split_whitespace().map(vr_of).collect();
                    vrs.join(" ")
                });
                let kinds = get(u, "dependenciesKind").map(String::from);
                expected.push((element, vr_of(get(u, "index").unwrap()), deps, kinds));
            }
        }
        let from = e3.iter().position(|e| e.0 == "ModelStructure").unwrap() + 1;
        let actual: Unknowns = e3[from..]
            .iter()
            .map(|e| {
                let element = lists.iter().find(|(_, el)| *el == e.0).unwrap().1;
                let vr = get(e, "valueReference").unwrap().to_string();
                assert_eq!(
                    e.1.len(),
                    1 + e.1.iter().filter(|(k, _)| k.starts_with("dep")).count()
                );
                let deps = get(e, "dependencies").map(String::from);
                (
                    element,
                    vr,
                    deps,
                    get(e, "dependenciesKind").map(String::from),
                )
            })
            .collect();
        assert_eq!(actual, expected, "{}", fmu.key);
        // Every unknown declares its dependencies, `dependencies=""` where none.
        assert!(actual.iter().all(|u| u.2.is_some()), "{}", fmu.key);
        assert!(
            actual.iter().any(|u| u.2.as_deref() == Some("")),
            "{}",
            fmu.key
        );
        assert!(!actual.iter().any(|u| u.0 == "EventIndicator"));
    }
}
