//! modelDescription.xml written from the variable table with quick-xml.
//!
//! The GUID is a hash of the document written with an empty GUID, so it changes exactly when the
//! interface (variables, units, start values, capabilities) changes, and an instance can check a
//! GUID handed to it against the scene it finds in the FMU's resources.

use super::variables::{
    table, Binding, Causality, Initial, Value, VarType, Variability, Variable, ENUMS, UNITS,
};
use crate::scene::Scene;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

pub const FMI_VERSION: &str = "2.0";

fn fmt_real(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.1}")
    } else {
        format!("{x:e}")
    }
}

fn start_value(scene: &Scene, v: &Variable) -> Option<String> {
    match (v.causality, v.binding) {
        (Causality::Input, _) => Some(match v.ty {
            VarType::Real => "0.0".into(),
            _ => "0".into(),
        }),
        (Causality::Parameter, Binding::Param(k)) => {
            Some(match super::variables::get_param(scene, k) {
                Value::Real(x) => fmt_real(x),
                Value::Integer(i) => i.to_string(),
                Value::String(s) => s,
            })
        }
        _ => None,
    }
}

/// 128-bit FNV-1a as two 64-bit lanes, formatted as a GUID.
fn guid_of(bytes: &[u8]) -> String {
    let mut h1: u64 = 0xcbf29ce484222325;
    let mut h2: u64 = 0x84222325cbf29ce4;
    for &b in bytes {
        h1 = (h1 ^ b as u64).wrapping_mul(0x100000001b3);
        h2 = (h2 ^ b as u64).wrapping_mul(0x100000001b3).rotate_left(5);
    }
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}

fn write(scene: &Scene, guid: &str) -> String {
    let vars = table(scene);
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let ev = |w: &mut Writer<Vec<u8>>, e: Event| w.write_event(e).expect("write to Vec");
    ev(
        &mut w,
        Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)),
    );
    let mut root = BytesStart::new("fmiModelDescription");
    root.push_attribute(("fmiVersion", FMI_VERSION));
    root.push_attribute(("modelName", scene.name.as_str()));
    root.push_attribute(("guid", guid));
    root.push_attribute(("description", scene.description.as_str()));
    root.push_attribute((
        "generationTool",
        concat!("membrane ", env!("CARGO_PKG_VERSION")),
    ));
    root.push_attribute(("variableNamingConvention", "structured"));
    root.push_attribute(("numberOfEventIndicators", "0"));
    ev(&mut w, Event::Start(root));

    // A plan has no inputs: nothing to interpolate or differentiate by.
    let has_inputs = if scene.plan.is_some() {
        "false"
    } else {
        "true"
    };
    let mut cs = BytesStart::new("CoSimulation");
    for (k, v) in [
        ("modelIdentifier", scene.name.as_str()),
        ("needsExecutionTool", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", has_inputs),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", has_inputs),
    ] {
        cs.push_attribute((k, v));
    }
    ev(&mut w, Event::Empty(cs));

    ev(&mut w, Event::Start(BytesStart::new("UnitDefinitions")));
    for (name, exps, displays) in UNITS {
        let mut u = BytesStart::new("Unit");
        u.push_attribute(("name", *name));
        ev(&mut w, Event::Start(u));
        let mut b = BytesStart::new("BaseUnit");
        for (k, e) in ["kg", "m", "s", "rad"].iter().zip(exps) {
            if *e != 0 {
                b.push_attribute((*k, e.to_string().as_str()));
            }
        }
        ev(&mut w, Event::Empty(b));
        for (dn, f) in displays.iter() {
            let mut d = BytesStart::new("DisplayUnit");
            d.push_attribute(("name", *dn));
            d.push_attribute(("factor", format!("{f}").as_str()));
            ev(&mut w, Event::Empty(d));
        }
        ev(&mut w, Event::End(BytesEnd::new("Unit")));
    }
    ev(&mut w, Event::End(BytesEnd::new("UnitDefinitions")));

    ev(&mut w, Event::Start(BytesStart::new("TypeDefinitions")));
    for (name, items) in ENUMS {
        let mut st = BytesStart::new("SimpleType");
        st.push_attribute(("name", *name));
        ev(&mut w, Event::Start(st));
        ev(&mut w, Event::Start(BytesStart::new("Enumeration")));
        for (i, (item, desc)) in items.iter().enumerate() {
            let mut it = BytesStart::new("Item");
            it.push_attribute(("name", *item));
            it.push_attribute(("value", (i + 1).to_string().as_str()));
            it.push_attribute(("description", *desc));
            ev(&mut w, Event::Empty(it));
        }
        ev(&mut w, Event::End(BytesEnd::new("Enumeration")));
        ev(&mut w, Event::End(BytesEnd::new("SimpleType")));
    }
    ev(&mut w, Event::End(BytesEnd::new("TypeDefinitions")));

    ev(&mut w, Event::Start(BytesStart::new("LogCategories")));
    for (c, d) in super::instance::LOG_CATEGORIES {
        let mut e = BytesStart::new("Category");
        e.push_attribute(("name", *c));
        e.push_attribute(("description", *d));
        ev(&mut w, Event::Empty(e));
    }
    ev(&mut w, Event::End(BytesEnd::new("LogCategories")));

    let mut de = BytesStart::new("DefaultExperiment");
    de.push_attribute(("startTime", "0.0"));
    de.push_attribute(("stopTime", fmt_real(scene.simulation.stop_time).as_str()));
    de.push_attribute(("stepSize", fmt_real(scene.simulation.step_size).as_str()));
    ev(&mut w, Event::Empty(de));

    ev(&mut w, Event::Start(BytesStart::new("ModelVariables")));
    for v in &vars {
        let mut sv = BytesStart::new("ScalarVariable");
        sv.push_attribute(("name", v.name.as_str()));
        sv.push_attribute(("valueReference", v.vr.to_string().as_str()));
        sv.push_attribute(("description", v.description.as_str()));
        sv.push_attribute((
            "causality",
            match v.causality {
                Causality::Parameter => "parameter",
                Causality::CalculatedParameter => "calculatedParameter",
                Causality::Input => "input",
                Causality::Output => "output",
            },
        ));
        sv.push_attribute((
            "variability",
            match v.variability {
                Variability::Fixed => "fixed",
                Variability::Discrete => "discrete",
                Variability::Continuous => "continuous",
            },
        ));
        if let Some(i) = v.initial {
            sv.push_attribute((
                "initial",
                match i {
                    Initial::Exact => "exact",
                    Initial::Calculated => "calculated",
                },
            ));
        }
        ev(&mut w, Event::Start(sv));
        let (tag, declared) = match v.ty {
            VarType::Real => ("Real", None),
            VarType::Integer => ("Integer", None),
            VarType::String => ("String", None),
            VarType::Enumeration(t) => ("Enumeration", Some(t)),
        };
        let mut ty = BytesStart::new(tag);
        if let Some(t) = declared {
            ty.push_attribute(("declaredType", t));
        }
        if let Some(u) = v.unit {
            ty.push_attribute(("unit", u));
        }
        if let Some(d) = v.display_unit {
            ty.push_attribute(("displayUnit", d));
        }
        if let Some(s) = start_value(scene, v) {
            ty.push_attribute(("start", s.as_str()));
        }
        ev(&mut w, Event::Empty(ty));
        ev(&mut w, Event::End(BytesEnd::new("ScalarVariable")));
    }
    ev(&mut w, Event::End(BytesEnd::new("ModelVariables")));

    // ModelStructure indices are 1-based positions in ModelVariables, not value references.
    ev(&mut w, Event::Start(BytesStart::new("ModelStructure")));
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let initial_unknowns: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == Causality::CalculatedParameter
                || (v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
        })
        .map(|(i, _)| i + 1)
        .collect();
    for (section, list) in [
        ("Outputs", &outputs),
        ("InitialUnknowns", &initial_unknowns),
    ] {
        if list.is_empty() {
            continue;
        }
        ev(&mut w, Event::Start(BytesStart::new(section)));
        for i in list {
            let mut u = BytesStart::new("Unknown");
            u.push_attribute(("index", i.to_string().as_str()));
            ev(&mut w, Event::Empty(u));
        }
        ev(&mut w, Event::End(BytesEnd::new(section)));
    }
    ev(&mut w, Event::End(BytesEnd::new("ModelStructure")));
    ev(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
    let mut s = String::from_utf8(w.into_inner()).expect("utf8");
    s.push('\n');
    s
}

/// The GUID of a scene's model description; for sheets and patterns also of their geometry
/// (two patterns with as many creases have the same variables).
pub fn guid(scene: &Scene) -> String {
    let mut text = write(scene, "");
    if matches!(
        scene.geometry,
        crate::scene::Geometry::MiuraSheet { .. } | crate::scene::Geometry::Pattern { .. }
    ) {
        text.push_str(&format!("{:?}", scene.geometry));
    }
    // A plan's samples are not in its variables.
    if let Some(p) = &scene.plan {
        text.push_str(&format!("{p:?}"));
    }
    guid_of(text.as_bytes())
}

/// The complete modelDescription.xml of a scene.
pub fn model_description(scene: &Scene) -> String {
    write(scene, &guid(scene))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ForcePlan;

    fn plan_scene() -> Scene {
        let base = Scene::from_toml_str(include_str!("../../fmu/scenes/miura.toml")).unwrap();
        crate::plan::plan_scene(
            &base,
            "MiuraOriPlan",
            &[(0.0, 0.0), (5.0, 1.0), (10.0, 3.0)],
            0.02,
            0.95,
            "test",
        )
    }

    #[test]
    fn a_plan_declares_its_outputs_and_no_inputs() {
        let s = plan_scene();
        let md = model_description(&s);
        let vars = table(&s);
        let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["F1", "rho_ref", "shift_time"]);
        assert!(vars.iter().all(|v| v.causality != Causality::Input));
        for cap in ["canInterpolateInputs", "providesDirectionalDerivative"] {
            assert!(md.contains(&format!("{cap}=\"false\"")), "{cap}");
        }
        assert!(md.contains("stopTime=\"10.0\""));
        let p: &ForcePlan = s.plan.as_ref().unwrap();
        assert_eq!((p.rho[0], p.rho[2]), (0.02, 0.95));
        assert!((p.rho[1] - 0.485).abs() < 1e-15);
        // The samples are in the GUID though not in the variables.
        let mut other = s.clone();
        other.plan.as_mut().unwrap().value[1] = 1.5;
        assert_eq!(write(&s, ""), write(&other, ""));
        assert_ne!(guid(&s), guid(&other));
        // The structure's FMU keeps its capabilities.
        let base = Scene::from_toml_str(include_str!("../../fmu/scenes/miura.toml")).unwrap();
        assert!(model_description(&base).contains("canInterpolateInputs=\"true\""));
    }
}
