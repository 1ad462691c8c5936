//! The committed model descriptions are generated from the variable table and must not drift.

mod common;
use common::root;
use membrane::fmi::model_description::model_description;
use membrane::fmi::variables::{table, Causality};
use membrane::Scene;
use quick_xml::events::Event;
use quick_xml::Reader;

fn check(scene_file: &str) {
    let scene = Scene::from_file(&root().join("fmu/scenes").join(scene_file)).unwrap();
    let xml = model_description(&scene);
    let path = root()
        .join("modelDescription")
        .join(format!("{}.xml", scene.name));
    if std::env::var_os("MEMBRANE_BLESS").is_some() {
        std::fs::write(&path, &xml).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == xml,
        "{} is out of date: run MEMBRANE_BLESS=1 cargo test --test model_description",
        path.display()
    );

    // Parse the committed XML back and compare with the table.
    let vars = table(&scene);
    let mut reader = Reader::from_str(&committed);
    let mut seen = Vec::new();
    let mut outputs = Vec::new();
    let mut unknowns = Vec::new();
    let mut section = String::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let name = e.name().as_ref().to_string();
                let attr = |k: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == k)
                        .map(|a| a.value.to_string())
                };
                match name.as_str() {
                    "ScalarVariable" => seen.push((
                        attr("name").unwrap(),
                        attr("valueReference").unwrap().parse::<u32>().unwrap(),
                        attr("causality").unwrap(),
                    )),
                    "Outputs" | "InitialUnknowns" => section = name.clone(),
                    "Unknown" => {
                        let i: usize = attr("index").unwrap().parse().unwrap();
                        if section == "Outputs" {
                            outputs.push(i)
                        } else {
                            unknowns.push(i)
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    assert_eq!(seen.len(), vars.len());
    for ((name, vr, caus), v) in seen.iter().zip(&vars) {
        assert_eq!((name, *vr), (&v.name, v.vr));
        let c = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        assert_eq!(caus, c);
    }
    // ModelStructure indices are 1-based positions of the outputs in ModelVariables.
    let expected: Vec<usize> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.2 == "output")
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(outputs, expected);
    assert_eq!(unknowns, expected);
    // Value references are unique.
    let mut vrs: Vec<u32> = seen.iter().map(|s| s.1).collect();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), seen.len());
}

#[test]
fn miura_model_description_is_current() {
    check("miura.toml");
}

#[test]
fn miura_displacement_model_description_is_current() {
    check("miura_displacement.toml");
}

#[test]
fn miura_sheet_model_description_is_current() {
    check("miura_sheet.toml");
}

#[test]
fn zfold_model_description_is_current() {
    check("zfold.toml");
}

#[test]
fn committed_default_law_is_the_sampled_analytic_law() {
    let committed = std::fs::read_to_string(root().join("fmu/scenes/crease_law.csv")).unwrap();
    assert_eq!(committed, membrane::crease::AnalyticLaw::default().to_csv());
}
