//! Generated bad input: mutations of the shipped scene files, of crease-law tables and of saved
//! FMU states. Every case must end in an error that names what is wrong, or in a valid model whose
//! step either fails with a reason or gives finite outputs; never a panic (proptest reports one as
//! a failure, with the smallest case it shrinks to).
//!
//! `PROPTEST_CASES=N` sets the cases per property (the suite's defaults are below; the long mode
//! is `PROPTEST_CASES=2000 PROPTEST_RNG_SEED=$RANDOM cargo test --release --test generated_inputs`;
//! without a seed the suite draws the same cases every run).

mod common;
use common::*;
use membrane::crease::law::CreaseLaw;
use membrane::fmi::instance::{Instance, Saved};
use membrane::fmi::model_description::guid;
use membrane::fmi::variables::{table, Value};
use membrane::problem::StaticModel;
use membrane::scene::plate::PlateScene;
use membrane::simulation::plate::solve_plate_scene;
use membrane::{simulation, Outputs, Scene};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use toml::Value as Toml;

fn config(default: u32) -> ProptestConfig {
    proptest_config(default, 13)
}

// ------------------------------------------------------------------ TOML documents as trees

#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Key(String),
    Idx(usize),
}

/// Every path of a document (tables, arrays and leaves), depth first.
fn paths(v: &Toml, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Toml::Table(t) => {
            for (k, x) in t {
                at.push(Seg::Key(k.clone()));
                out.push(at.clone());
                paths(x, at, out);
                at.pop();
            }
        }
        Toml::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Seg::Idx(i));
                out.push(at.clone());
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn parent_mut<'a>(v: &'a mut Toml, path: &[Seg]) -> Option<&'a mut Toml> {
    let mut cur = v;
    for s in &path[..path.len() - 1] {
        cur = match (cur, s) {
            (Toml::Table(t), Seg::Key(k)) => t.get_mut(k)?,
            (Toml::Array(a), Seg::Idx(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// The names a refusal about `path` may give: its keys, the last first (serde reports some errors
/// at the enclosing table, e.g. an array of the wrong length inside `[geometry]`), joined by '|'.
fn leaf_name(path: &[Seg]) -> String {
    path.iter()
        .rev()
        .filter_map(|s| match s {
            Seg::Key(k) => Some(k.clone()),
            Seg::Idx(_) => None,
        })
        .collect::<Vec<_>>()
        .join("|")
}

/// Values that do not belong where they are put.
#[derive(Clone, Copy, Debug)]
enum Junk {
    Nan,
    Inf,
    NegInf,
    Zero,
    Negative,
    Huge,
    Tiny,
    IntZero,
    IntNegative,
    IntJustAboveMesh,
    IntHuge,
    Text,
    Bool,
    EmptyArray,
    EmptyTable,
}

impl Junk {
    fn value(self) -> Toml {
        match self {
            Junk::Nan => Toml::Float(f64::NAN),
            Junk::Inf => Toml::Float(f64::INFINITY),
            Junk::NegInf => Toml::Float(f64::NEG_INFINITY),
            Junk::Zero => Toml::Float(0.0),
            Junk::Negative => Toml::Float(-1.5),
            Junk::Huge => Toml::Float(1e300),
            Junk::Tiny => Toml::Float(1e-300),
            Junk::IntZero => Toml::Integer(0),
            Junk::IntNegative => Toml::Integer(-3),
            Junk::IntJustAboveMesh => Toml::Integer(65),
            Junk::IntHuge => Toml::Integer(5_000_000_000),
            Junk::Text => Toml::String("abc".into()),
            Junk::Bool => Toml::Boolean(true),
            Junk::EmptyArray => Toml::Array(Vec::new()),
            Junk::EmptyTable => Toml::Table(Default::default()),
        }
    }
}

fn junk() -> impl Strategy<Value = Junk> {
    prop_oneof![
        Just(Junk::Nan),
        Just(Junk::Inf),
        Just(Junk::NegInf),
        Just(Junk::Zero),
        Just(Junk::Negative),
        Just(Junk::Huge),
        Just(Junk::Tiny),
        Just(Junk::IntZero),
        Just(Junk::IntNegative),
        Just(Junk::IntJustAboveMesh),
        Just(Junk::IntHuge),
        Just(Junk::Text),
        Just(Junk::Bool),
        Just(Junk::EmptyArray),
        Just(Junk::EmptyTable),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    Drop(Index),
    Rename(Index),
    Add(Index, Junk),
    Replace(Index, Junk),
    /// A number scaled by a factor: often still in range, and physically extreme.
    Scale(Index, f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::Drop),
        1 => any::<Index>().prop_map(Mutation::Rename),
        1 => (any::<Index>(), junk()).prop_map(|(i, j)| Mutation::Add(i, j)),
        3 => (any::<Index>(), junk()).prop_map(|(i, j)| Mutation::Replace(i, j)),
        3 => (any::<Index>(), prop::sample::select(vec![1e-6, 1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6]))
            .prop_map(|(i, f)| Mutation::Scale(i, f)),
    ]
}

/// Applies `m` to `doc`; returns the name the refusal must mention (None if nothing changed).
fn apply(doc: &mut Toml, m: &Mutation) -> Option<String> {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return None;
    }
    match m {
        Mutation::Drop(i)
        | Mutation::Rename(i)
        | Mutation::Replace(i, _)
        | Mutation::Scale(i, _) => {
            let path = i.get(&all).clone();
            let name = leaf_name(&path);
            let parent = parent_mut(doc, &path)?;
            match (parent, path.last()?, m) {
                (Toml::Table(t), Seg::Key(k), Mutation::Drop(_)) => {
                    t.remove(k);
                }
                (Toml::Array(a), Seg::Idx(k), Mutation::Drop(_)) => {
                    a.remove(*k);
                }
                (Toml::Table(t), Seg::Key(k), Mutation::Rename(_)) => {
                    let v = t.remove(k)?;
                    t.insert(format!("{k}x"), v);
                }
                (Toml::Table(t), Seg::Key(k), Mutation::Replace(_, j)) => {
                    t.insert(k.clone(), j.value());
                }
                (Toml::Array(a), Seg::Idx(k), Mutation::Replace(_, j)) => {
                    a[*k] = j.value();
                }
                (parent, seg, Mutation::Scale(_, f)) => {
                    let v = match (parent, seg) {
                        (Toml::Table(t), Seg::Key(k)) => t.get_mut(k)?,
                        (Toml::Array(a), Seg::Idx(k)) => a.get_mut(*k)?,
                        _ => return None,
                    };
                    match v {
                        Toml::Float(x) => *x *= f,
                        Toml::Integer(i) => *i = (*i as f64 * f).round() as i64,
                        _ => return None,
                    }
                }
                _ => return None,
            }
            Some(name)
        }
        Mutation::Add(i, j) => {
            // Into a table: the document itself or one of its tables.
            let tables: Vec<&Vec<Seg>> = all
                .iter()
                .filter(|p| matches!(get(doc, p), Some(Toml::Table(_))))
                .collect();
            let target = if tables.is_empty() {
                doc
            } else {
                let p = i.get(&tables).to_vec();
                let parent = parent_mut(doc, &p)?;
                match (parent, p.last()?) {
                    (Toml::Table(t), Seg::Key(k)) => t.get_mut(k)?,
                    (Toml::Array(a), Seg::Idx(k)) => a.get_mut(*k)?,
                    _ => return None,
                }
            };
            if let Toml::Table(t) = target {
                t.insert("zz_extra".into(), j.value());
            }
            Some("zz_extra".into())
        }
    }
}

fn get<'a>(v: &'a Toml, path: &[Seg]) -> Option<&'a Toml> {
    let mut cur = v;
    for s in path {
        cur = match (cur, s) {
            (Toml::Table(t), Seg::Key(k)) => t.get(k)?,
            (Toml::Array(a), Seg::Idx(i)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

// ------------------------------------------------------------------ scenes

/// The shipped deployment scenes, and variants of them that select the other model families
/// (small meshes: the suite runs hundreds of these).
fn base_scenes() -> Vec<(&'static str, String)> {
    let read = |f: &str| std::fs::read_to_string(root().join("fmu/scenes").join(f)).unwrap();
    let miura = read("miura.toml");
    let zfold = read("zfold.toml");
    // The edits must take (a changed default mesh would otherwise leave a slow scene here).
    let edited = |out: String, want: &str| {
        assert!(
            out.contains(want),
            "the scene's [mesh] block moved: {want:?} not made"
        );
        out
    };
    let flexible = |s: &str, mesh: &str| {
        edited(
            s.replace("fidelity = \"rigid\"", "fidelity = \"flexible\"")
                .replace("[mesh]\nn = 12", &format!("[mesh]\n{mesh}"))
                .replace("[mesh]\nnx = 10\nny = 10", &format!("[mesh]\n{mesh}")),
            &format!("[mesh]\n{mesh}\n"),
        )
    };
    vec![
        ("miura", miura.clone()),
        (
            "miura dynamic",
            miura.replace("mode = \"quasistatic\"", "mode = \"dynamic\""),
        ),
        ("miura flexible 1x1", flexible(&miura, "n = 1")),
        (
            "miura displacement 1x1",
            edited(
                read("miura_displacement.toml").replace("[mesh]\nn = 12", "[mesh]\nn = 1"),
                "[mesh]\nn = 1\n",
            ),
        ),
        ("zfold", zfold.clone()),
        ("zfold flexible 2x1", flexible(&zfold, "nx = 2\nny = 1")),
    ]
}

/// Keeps a valid scene cheap: meshes of at most 2 elements a side (a valid mesh above that is
/// still parsed and validated in full, only not built).
fn cap_mesh(s: &mut Scene) {
    s.mesh.n = s.mesh.n.min(2);
    s.mesh.nx = s.mesh.nx.min(2);
    s.mesh.ny = s.mesh.ny.min(2);
    s.solver.max_iterations = s.solver.max_iterations.min(100);
}

fn finite_outputs(o: &Outputs) -> bool {
    [o.rho, o.d_e, o.e_crease, o.e_strain, o.e_kinetic, o.w_ext]
        .iter()
        .chain(&o.theta)
        .all(|x| x.is_finite())
}

/// Whether a refusal's key (its last dotted part, without an index) is the mutated key, the
/// renamed `{key}x`, or a table enclosing it; `names` is [`leaf_name`]'s list.
fn names_key(key: &str, names: &str) -> bool {
    let last = key.rsplit('.').next().unwrap_or("");
    let last = last.split('[').next().unwrap_or("");
    let mut it = names.split('|');
    let leaf = it.next().unwrap_or("");
    last == leaf || last == format!("{leaf}x") || it.any(|n| n == last)
}

/// How a generated scene ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Outcome {
    /// Refused by the parser or the range checks, naming the key.
    Refused,
    /// Valid, but refused when building the model (a law file, an impossible equilibrium).
    NotBuilt,
    /// Built, and a step to 30% of the full load was taken: finite outputs.
    Stepped,
    /// Built; the step failed with a reason and left the state as it was.
    StepFailed,
}

fn law_dir() -> PathBuf {
    let d = tempdir("generated-law");
    std::fs::copy(
        root().join("fmu/scenes/crease_law.csv"),
        d.join("crease_law.csv"),
    )
    .unwrap();
    d
}

/// The oracle for one mutated scene text.
fn check_scene(
    text: &str,
    name: Option<&str>,
    single: bool,
    structural: bool,
    dir: &Path,
) -> Result<Outcome, String> {
    match Scene::from_toml_str(text) {
        Err(e) => {
            let msg = e.to_string();
            if e.message.is_empty() {
                return Err(format!("an empty refusal: {msg:?}"));
            }
            // One mutation: the refusal names a key; a broken structure (a key dropped, renamed,
            // added) names that key (a changed value may be refused at the key it conflicts with).
            if let (true, Some(n)) = (single, name) {
                if e.key.is_empty() || (structural && !names_key(&e.key, n)) {
                    return Err(format!("the refusal {msg:?} names `{}`, not `{n}`", e.key));
                }
            }
            Ok(Outcome::Refused)
        }
        Ok(mut scene) => {
            cap_mesh(&mut scene);
            let mut model = match simulation::build(&scene, dir) {
                Err(e) if e.to_string().is_empty() => return Err("an empty build error".into()),
                Err(_) => return Ok(Outcome::NotBuilt),
                Ok(m) => m,
            };
            if !finite_outputs(&model.outputs()) {
                return Err(format!("non-finite rest outputs {:?}", model.outputs()));
            }
            let before = model.state().clone();
            let u: Vec<f64> = scene.actuators.iter().map(|a| 0.3 * a.full_load).collect();
            match model.step(&u, 0.01) {
                Ok(()) if !finite_outputs(&model.outputs()) => Err(format!(
                    "a step gave non-finite outputs {:?}",
                    model.outputs()
                )),
                Ok(()) => Ok(Outcome::Stepped),
                Err(e) if model.state() != &before => {
                    Err(format!("a failed step ({e}) changed the state"))
                }
                Err(e) if e.to_string().is_empty() => Err("an empty step error".into()),
                Err(_) => Ok(Outcome::StepFailed),
            }
        }
    }
}

/// Keys dropped, added, renamed; values NaN, ±inf, 0, negative, huge, of the wrong type; meshes
/// 0 and above the validated maximum. Prints how the cases ended; refusals and completed steps
/// both occur.
#[test]
fn mutated_scene_files_are_refused_by_name_or_build() {
    let dir = law_dir();
    let bases = base_scenes();
    let counts = RefCell::new(std::collections::BTreeMap::<String, usize>::new());
    let mut runner = TestRunner::new(config(192));
    let strategy = (0..bases.len(), prop::collection::vec(mutation(), 1..4));
    let r = runner.run(&strategy, |(which, muts)| {
        let (label, text) = &bases[which];
        let mut doc: Toml = toml::from_str(text).unwrap();
        let mut name = None;
        for m in &muts {
            name = apply(&mut doc, m).or(name);
        }
        let mutated = toml::to_string(&doc).unwrap();
        let structural = matches!(
            muts[0],
            Mutation::Drop(_) | Mutation::Rename(_) | Mutation::Add(..)
        );
        match check_scene(&mutated, name.as_deref(), muts.len() == 1, structural, &dir) {
            Ok(o) => {
                *counts.borrow_mut().entry(format!("{o:?}")).or_default() += 1;
                *counts.borrow_mut().entry((*label).to_string()).or_default() += 1;
                Ok(())
            }
            Err(e) => Err(TestCaseError::fail(format!("{e}\n--- scene:\n{mutated}"))),
        }
    });
    let counts = counts.into_inner();
    eprintln!("generated scenes: {counts:?}");
    if let Err(e) = r {
        panic!("{e}");
    }
    for o in ["Refused", "Stepped"] {
        assert!(counts.get(o).copied().unwrap_or(0) > 0, "no case ended {o}");
    }
}

proptest! {
    #![proptest_config(config(96))]

    /// The plate scenes (benchmarks): the same mutations end in a refusal naming the key, or in
    /// a plate problem.
    #[test]
    fn mutated_plate_scenes_are_refused_by_name(
        which in 0usize..5,
        muts in prop::collection::vec(mutation(), 1..3),
    ) {
        let files = ["clamped_plate", "falling_plate", "morley_skew", "ss_plate", "sze_strip"];
        let text = std::fs::read_to_string(
            root().join(format!("fmu/scenes/benchmarks/{}.toml", files[which])),
        )
        .unwrap();
        let mut doc: Toml = toml::from_str(&text).unwrap();
        let mut name = None;
        for m in &muts {
            name = apply(&mut doc, m).or(name);
        }
        let mutated = toml::to_string(&doc).unwrap();
        match PlateScene::from_toml_str(&mutated) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!e.message.is_empty());
                let structural = matches!(
                    muts[0],
                    Mutation::Drop(_) | Mutation::Rename(_) | Mutation::Add(..)
                );
                if let (1, Some(n)) = (muts.len(), &name) {
                    prop_assert!(
                        !e.key.is_empty() && (!structural || names_key(&e.key, n)),
                        "the refusal {msg:?} names `{}`, not `{n}`\n{mutated}",
                        e.key
                    );
                }
            }
            Ok(mut s) => {
                // A valid plate scene builds (on a mesh capped at 2×2) into a model that is
                // stress-free at rest, and its load path is followed or refused with a reason.
                for f in &mut s.facets {
                    f.mesh = [f.mesh[0].min(2), f.mesh[1].min(2)];
                }
                let p = s.to_problem();
                prop_assert!(p.is_ok(), "{:?}", p.err());
                match StaticModel::try_new(&p.unwrap()) {
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                    Ok(m) => {
                        let x = m.initial_state();
                        prop_assert!(x.iter().all(|v| v.is_finite()));
                        // Stress-free to rounding: relative to E·h·L² of the scene.
                        let scale = s.material.young * s.material.h * s.size().powi(2);
                        prop_assert!(m.strain_energy(&x).abs() <= 1e-12 * scale);
                        if let Ok((m, x, _)) = solve_plate_scene(&s, |_, _| {}) {
                            prop_assert!(m.strain_energy(&x).is_finite());
                        }
                    }
                }
            }
        }
    }
}

// ------------------------------------------------------------------ crease-law tables

#[derive(Clone, Debug)]
enum LawMutation {
    /// Swap two rows (φ no longer increasing, unless equal).
    Swap(Index, Index),
    Duplicate(Index),
    Keep(usize),
    Value(Index, bool, Junk),
    Text(Index),
    ExtraColumn(Index),
    /// Scale the moment column: a softening law (negative slope somewhere) stays valid.
    Soften(Index),
}

fn law_mutation() -> impl Strategy<Value = LawMutation> {
    prop_oneof![
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| LawMutation::Swap(a, b)),
        any::<Index>().prop_map(LawMutation::Duplicate),
        (0usize..3).prop_map(LawMutation::Keep),
        (any::<Index>(), any::<bool>(), junk()).prop_map(|(i, c, j)| LawMutation::Value(i, c, j)),
        any::<Index>().prop_map(LawMutation::Text),
        any::<Index>().prop_map(LawMutation::ExtraColumn),
        any::<Index>().prop_map(LawMutation::Soften),
    ]
}

fn junk_text(j: Junk) -> String {
    match j.value() {
        Toml::Float(x) => format!("{x}"),
        Toml::Integer(i) => format!("{i}"),
        Toml::String(s) => s,
        other => other.to_string(),
    }
}

proptest! {
    #![proptest_config(config(512))]

    /// Non-monotone φ, duplicate rows, one row, empty, NaN, text: refused, with the row named
    /// where one row is at fault; a valid table gives a law whose M and dM/dφ are finite on
    /// [0°, 180°].
    #[test]
    fn mutated_crease_law_tables_are_refused_by_row_or_valid(
        // A short slice of the shipped table (every 40th row), so that rows matter.
        muts in prop::collection::vec(law_mutation(), 1..3),
    ) {
        let text = std::fs::read_to_string(root().join("fmu/scenes/crease_law.csv")).unwrap();
        let mut rows: Vec<String> = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("phi"))
            .step_by(40)
            .map(str::to_string)
            .collect();
        let mut row_fault = false;
        for m in &muts {
            if rows.is_empty() {
                break;
            }
            match m {
                LawMutation::Swap(a, b) => {
                    let (a, b) = (a.index(rows.len()), b.index(rows.len()));
                    rows.swap(a, b);
                    row_fault |= a != b;
                }
                LawMutation::Duplicate(i) => {
                    let k = i.index(rows.len());
                    rows.insert(k, rows[k].clone());
                    row_fault = true;
                }
                LawMutation::Keep(n) => rows.truncate(*n),
                LawMutation::Value(i, col, j) => {
                    let k = i.index(rows.len());
                    let (phi, m) = rows[k].split_once(',').unwrap();
                    rows[k] = if *col {
                        format!("{},{m}", junk_text(*j))
                    } else {
                        format!("{phi},{}", junk_text(*j))
                    };
                }
                LawMutation::Text(i) => {
                    let k = i.index(rows.len());
                    rows[k] = "twelve,degrees".into();
                    row_fault |= k > 0;
                }
                LawMutation::ExtraColumn(i) => {
                    let k = i.index(rows.len());
                    rows[k].push_str(",1.0");
                    row_fault = true;
                }
                LawMutation::Soften(i) => {
                    // A bump down in M: a softening (negative slope) region, which is valid.
                    let k = i.index(rows.len());
                    let (phi, m) = rows[k].split_once(',').unwrap();
                    let m: f64 = m.parse().unwrap_or(0.0);
                    rows[k] = format!("{phi},{}", m - 0.05);
                }
            }
        }
        let csv = format!("phi_deg,M_N_m_per_m\n{}\n", rows.join("\n"));
        match CreaseLaw::from_csv_str(&csv) {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.is_empty());
                if row_fault && muts.len() == 1 {
                    prop_assert!(msg.contains("line"), "{msg:?} names no row\n{csv}");
                }
            }
            Ok(law) => {
                for k in 0..=180 {
                    let (m, dm) = law.eval((k as f64).to_radians());
                    prop_assert!(m.is_finite() && dm.is_finite(), "M({k}°) = {m}, {dm}\n{csv}");
                }
                prop_assert!(law.zero_moment_phi().is_finite());
                prop_assert!(law.energy_theta(1.0).is_finite());
            }
        }
    }
}

#[test]
fn softening_laws_are_valid_and_law_refusals_name_the_row() {
    let ok = "0,-0.2\n10,0.1\n20,0.05\n30,0.3\n";
    assert!(
        CreaseLaw::from_csv_str(ok).is_ok(),
        "a softening law is valid"
    );
    let e = CreaseLaw::from_csv_str("0,-0.2\n10,0.1\n10,0.2\n").unwrap_err();
    assert!(e.to_string().contains("line 3"), "{e}");
    let e = CreaseLaw::from_csv_str("0,-0.2\n10,nan\n").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = CreaseLaw::from_csv_str("0,-0.2\nten,0.1\n").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    assert!(CreaseLaw::from_csv_str("0,-0.2\n").is_err());
    assert!(CreaseLaw::from_csv_str("").is_err());
}

// ------------------------------------------------------------------ saved FMU states

/// An initialized instance of a built-in scene (with parameter overrides), stepped `steps`
/// times towards a third of the full load.
fn stepped(scene: &str, params: &[(&str, Value)], steps: usize, dir: &Path) -> Instance {
    let res = resources(scene, dir);
    let sc = Scene::from_file(&res.join("scene.toml")).unwrap();
    let g = guid(&sc);
    let mut inst = Instance::new("gen", &g, &res, Box::new(|_, _, _| {}), false).unwrap();
    let vars = table(&sc);
    let vr = |n: &str| vars.iter().find(|v| v.name == n).unwrap().vr;
    for (n, v) in params {
        inst.set(&[vr(n)], std::slice::from_ref(v)).unwrap();
    }
    inst.setup_experiment(0.0);
    inst.enter_initialization_mode();
    assert_eq!(inst.exit_initialization_mode() as i32, 0);
    let input = vr(&sc.actuators[0].name);
    for k in 1..=steps {
        let u = sc.actuators[0].full_load * k as f64 / (3 * steps) as f64;
        inst.set(&[input], &[Value::Real(u)]).unwrap();
        let t = 0.01 * (k - 1) as f64;
        assert_eq!(inst.do_step(t, 0.01) as i32, 0);
    }
    inst
}

fn flexible_params() -> Vec<(&'static str, Value)> {
    vec![("fidelity", Value::Integer(2)), ("mesh", Value::Integer(1))]
}

#[derive(Clone, Debug)]
enum Corruption {
    Flip(Vec<Index>),
    Truncate(Index),
    Extend(Vec<u8>),
}

fn corruption() -> impl Strategy<Value = Corruption> {
    prop_oneof![
        prop::collection::vec(any::<Index>(), 1..4).prop_map(Corruption::Flip),
        any::<Index>().prop_map(Corruption::Truncate),
        prop::collection::vec(any::<u8>(), 1..64).prop_map(Corruption::Extend),
    ]
}

/// After a refused or accepted restore the instance still steps: to a finite state, or with a
/// discard or an error that leaves the model's state as it was.
fn steps_on(inst: &mut Instance, t: f64) -> Result<(), String> {
    let before = inst.save()?.model;
    let s = inst.do_step(t, 0.01) as i32;
    let after = inst.save()?.model;
    match s {
        0 | 1 if after.non_finite().is_some() => Err(format!(
            "a completed step left a non-finite {}",
            after.non_finite().unwrap()
        )),
        0 | 1 => Ok(()),
        2 | 3 if after != before => Err(format!("a refused step (status {s}) changed the state")),
        2 | 3 => Ok(()),
        _ => Err(format!("status {s}")),
    }
}

/// Bit flips, truncation and extension of serialized states of the rigid and a small flexible
/// Miura-ori model: refused with a reason (the checksum catches every flip), and the instance
/// keeps its own state and steps on. The two instances are built once and put back into their
/// saved state before each case.
#[test]
fn corrupted_serialized_states_are_refused() {
    let dir = tempdir("gen-state");
    let mut built = [
        stepped("miura.toml", &[], 2, &dir.join("rigid")),
        stepped("miura.toml", &flexible_params(), 2, &dir.join("flexible")),
    ];
    let goods: Vec<Vec<u8>> = built
        .iter_mut()
        .map(|i| i.save().unwrap().to_bytes())
        .collect();
    let insts = RefCell::new(built);
    let mut runner = TestRunner::new(config(256));
    let r = runner.run(&(0usize..2, corruption()), |(which, c)| {
        let mut insts = insts.borrow_mut();
        let inst = &mut insts[which];
        let bytes = &goods[which];
        prop_assert!(inst.restore(&Saved::from_bytes(bytes).unwrap()).is_ok());
        let mut bad = bytes.clone();
        match &c {
            Corruption::Flip(bits) => {
                for b in bits {
                    let bit = b.index(8 * bad.len());
                    bad[bit / 8] ^= 1 << (bit % 8);
                }
            }
            Corruption::Truncate(i) => bad.truncate(i.index(bad.len())),
            Corruption::Extend(extra) => bad.extend_from_slice(extra),
        }
        let unchanged = &bad == bytes;
        match Saved::from_bytes(&bad) {
            Ok(s) => {
                prop_assert!(unchanged, "corrupted bytes were accepted: {c:?}");
                prop_assert!(inst.restore(&s).is_ok());
            }
            Err(e) => prop_assert!(!e.is_empty()),
        }
        let t = inst.last_successful_time();
        let r = steps_on(inst, t);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
        Ok(())
    });
    if let Err(e) = r {
        panic!("{e}");
    }
}

#[test]
fn states_of_another_scene_or_parameter_set_are_refused() {
    let dir = tempdir("gen-other");
    let mut rigid = stepped("miura.toml", &[], 2, &dir.join("a"));
    let mut soft = stepped("miura.toml", &[("E", Value::Real(1e9))], 2, &dir.join("b"));
    let mut flex = stepped("miura.toml", &flexible_params(), 2, &dir.join("c"));
    let mut zfold = stepped("zfold.toml", &[], 2, &dir.join("d"));
    let states: Vec<Saved> = [&mut rigid, &mut soft, &mut flex, &mut zfold]
        .into_iter()
        .map(|i| Saved::from_bytes(&i.save().unwrap().to_bytes()).unwrap())
        .collect();
    let mut insts = [rigid, soft, flex, zfold];
    for (i, inst) in insts.iter_mut().enumerate() {
        for (j, s) in states.iter().enumerate() {
            let r = inst.restore(s);
            assert_eq!(r.is_ok(), i == j, "state {j} into instance {i}: {r:?}");
            if let Err(e) = r {
                assert!(e.contains("other parameters or another model"), "{e}");
            }
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// A state whose checksum is right but whose numbers are not (what a host's memory
    /// corruption of an in-process fmi2FMUstate would be): refused when non-finite or of the
    /// wrong shape; otherwise the step from it fails with a reason or gives finite outputs.
    #[test]
    fn resealed_states_with_garbage_numbers_step_or_fail_cleanly(
        which in 0usize..2,
        at in prop::collection::vec((any::<Index>(), junk()), 1..4),
        grow in 0usize..3,
    ) {
        let dir = tempdir("gen-reseal");
        let params = if which == 0 { Vec::new() } else { flexible_params() };
        let mut inst = stepped("miura.toml", &params, 2, &dir);
        let good = inst.save().unwrap();
        let mut s = good.clone();
        for (i, j) in &at {
            let x = match j.value() {
                Toml::Float(x) => x,
                Toml::Integer(i) => i as f64,
                _ => 1e6,
            };
            let k = i.index(s.model.q.len() + 2);
            if k < s.model.q.len() {
                s.model.q[k] += x;
            } else if k == s.model.q.len() {
                s.model.time = x;
            } else {
                s.model.inputs[0] = x;
            }
        }
        if grow == 2 {
            s.model.q.push(0.0);
        }
        if grow == 1 {
            // Inputs of another length (the byte image allows any).
            s.inputs.push(0.0);
        }
        let t = match inst.restore(&s) {
            Ok(()) => s.model.time,
            Err(e) => {
                prop_assert!(!e.is_empty());
                prop_assert!(inst.save().unwrap() == good, "a refused restore changed the state");
                good.model.time
            }
        };
        let r = steps_on(&mut inst, t);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}
