//! The hard cases of numerical stability (issue 11), one named test each. The cases and their
//! checks live in `membrane::verify::hard`; `membrane hard-cases` prints the same runs as a table.
//! Cases marked `ignore` fail today: they are listed with their failure in the table and the
//! README, and run with `cargo test --release --test hard_cases -- --ignored`.

use membrane::verify::hard;

fn case(name: &str) {
    let o = hard::run(name);
    println!(
        "{name}: {} ({} Newton iterations, {:.2} s)",
        o.detail, o.iterations, o.seconds
    );
    assert!(o.passed, "{name}: {}", o.detail);
}

macro_rules! hard_case {
    ($($name:ident),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                case(stringify!($name));
            }
        )*
    };
}

hard_case!(
    miura_rigid_past_0999,
    miura_flexible_past_0999,
    zfold_rigid_past_0999,
    zfold_flexible_past_0999,
    folded_flat_rest_rigid,
    force_against_displacement,
    softening_rigid,
    softening_flexible,
    stiffening_rigid,
    stiffening_flexible,
    whole_load_in_one_step,
    controller_rate,
    load_and_unload,
    stiff_facets,
    soft_facets,
    thin_film,
    poisson_049,
    sector_170,
    sector_60_refused,
    one_element_per_facet,
    sixteen_elements_per_facet,
    aspect_ratio_20,
    rollup_follower_moment,
);

/// Fails today: with the zero-moment angle at 0.01° the flexible path stalls at 1% of the first
/// load step: a couple of crease 1 closes to θ = 0, where the facets would pass through each
/// other (the model has no self-contact), and the minimizer stalls at that barrier whatever its
/// iteration limit (200 and 1000 tried).
#[test]
#[ignore = "known failure, issue 11: the flexible unit folded nearly flat does not deploy"]
fn folded_flat_rest_flexible() {
    case("folded_flat_rest_flexible");
}

/// Fails today: at γ0 = 95° the flexible unit finds no stable equilibrium past 0.80 N (the rigid
/// unit has its limit point at 1.10 N): there too a couple of crease 1 closes to θ = 0.
#[test]
#[ignore = "known failure, issue 11: the flexible unit with a 95 deg sector angle does not pass its limit point"]
fn sector_95() {
    case("sector_95");
}

/// Every case of the table has a test here.
#[test]
fn every_case_is_tested() {
    let source = include_str!("hard_cases.rs");
    for c in hard::cases() {
        assert!(
            source.contains(&format!("    {},\n", c.name))
                || source.contains(&format!("fn {}()", c.name)),
            "{} has no test",
            c.name
        );
    }
}

/// What the two known failures end with: a crease closing completely blocks the path (the
/// crease potential cannot pass θ = 0 without contact between its facets), and the failed step
/// says so, with the state left as it was.
#[test]
fn a_crease_closing_completely_is_named_and_the_state_kept() {
    use membrane::crease::CreaseLaw;
    use membrane::flexible::FlexibleModel;
    use membrane::simulation::{Model, StepError};
    let mut sc = membrane::Scene::from_toml_str(include_str!("../fmu/scenes/miura.toml")).unwrap();
    sc.simulation.fidelity = membrane::scene::Fidelity::Flexible;
    sc.mesh.n = 2;
    sc.mesh.crease_grading = 1.0;
    let law: CreaseLaw = hard::nearly_flat_law();
    let mut m = FlexibleModel::new(&sc, law).unwrap();
    let before = m.state().q.clone();
    match m.step(&[0.6345], 1.0) {
        Err(StepError::NotConverged { detail }) => {
            println!("{detail}");
            assert!(detail.contains("closes completely"), "{detail}");
            assert!(detail.contains("no self-contact"), "{detail}");
        }
        other => panic!("expected a failed step, got {other:?}"),
    }
    assert_eq!(m.state().q, before);
}
