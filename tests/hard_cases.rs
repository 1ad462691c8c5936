//! The hard cases of numerical stability (issue 11), one named test each. The cases and their
//! checks live in `membrane::verify::hard`; `membrane hard-cases` prints the same runs as a table.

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
    folded_flat_rest_flexible,
    sector_95,
);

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
