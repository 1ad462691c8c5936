//! Writes a `.fmu` archive: modelDescription.xml, binaries/linux64/<modelIdentifier>.so (the
//! cdylib renamed: Cargo names it lib<crate>.so, importers look for the modelIdentifier),
//! resources/ (the scene as written and its crease law) and documentation/index.html.

use super::model_description::model_description;
use super::variables::table;
use crate::scene::Scene;
use std::io::Write;
use std::path::{Path, PathBuf};

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A short HTML page describing the model and its variables.
pub fn documentation(scene: &Scene) -> String {
    let mut rows = String::new();
    for v in table(scene) {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{:?}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(&v.name),
            v.causality,
            v.unit.unwrap_or("1"),
            html_escape(&v.description)
        ));
    }
    if let Some(p) = &scene.plan {
        return format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title></head><body>\n\
<h1>{name}</h1>\n<p>{desc}</p>\n\
<p>A driving-force plan as a table source: no inputs, no physics. The output <code>{input}</code> is the \
planned input at t &minus; <code>shift_time</code>, linear between the plan's {n} samples and held beyond them; \
connect it to the input of the same name of the structure's FMU. <code>rho_ref</code> is the deployment ratio \
the plan aims at. How the plan was made: {source}.</p>\n\
<table border=\"1\"><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
            name = html_escape(&scene.name),
            desc = html_escape(&scene.description),
            input = html_escape(&p.input),
            n = p.time.len(),
            source = html_escape(&p.source),
        );
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title></head><body>\n\
<h1>{name}</h1>\n<p>{desc}</p>\n\
<p>Deployment of a folded membrane after Wang et al. (2022): creases are nonlinear torsional springs with the \
moment&ndash;angle law in <code>resources/{law}</code>. Fidelity <code>rigid</code>: rigid panels (one-DOF \
mechanism); <code>flexible</code>: ANCF thin plate facets. Mode <code>quasistatic</code>: each step goes to the \
stable equilibrium for the input held over the step, snapping to the neighbouring stable equilibrium where \
the path has a limit point or a bifurcation (fmi2Discard, state unchanged, where none is found); \
<code>dynamic</code>: the equations of motion are integrated. SI units throughout.</p>\n\
<p>Bad input never stops the host: a step whose input lies outside the validated range stated with the \
input below, or that the solver cannot complete, returns fmi2Discard with the state unchanged and the reason \
logged; non-finite values, unknown value references and calls the FMI state machine forbids return fmi2Error \
with the reason logged (fmi2Reset makes the instance usable again). Serialized FMU states carry a checksum: \
a corrupted or truncated byte image is refused, as is a state of another model or parameter set.</p>\n\
<table border=\"1\"><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        name = html_escape(&scene.name),
        desc = html_escape(&scene.description),
        law = html_escape(&scene.crease_law.file),
    )
}

/// Builds `<out_dir>/<name>.fmu` from a scene file and the compiled library.
pub fn build_fmu(scene_path: &Path, library: &Path, out_dir: &Path) -> Result<PathBuf, String> {
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("cannot read {}: {e}", scene_path.display()))?;
    let scene = Scene::from_file(scene_path).map_err(|e| e.to_string())?;
    let dir = scene_path.parent().unwrap_or(Path::new("."));
    package(scene, Some(text), dir, library, out_dir)
}

/// Builds `<out_dir>/<name>.fmu` from a scene made in code (a plan, `membrane plan --fmu`);
/// `dir` resolves its crease law files, which ship with it.
pub fn build_scene_fmu(
    scene: &Scene,
    dir: &Path,
    library: &Path,
    out_dir: &Path,
) -> Result<PathBuf, String> {
    scene.validate().map_err(|e| e.to_string())?;
    package(scene.clone(), None, dir, library, out_dir)
}

/// The archive of a scene; `text` is the scene file as written (`None`: the scene is written
/// out).
fn package(
    mut scene: Scene,
    text: Option<String>,
    dir: &Path,
    library: &Path,
    out_dir: &Path,
) -> Result<PathBuf, String> {
    let law_path = scene.crease_law_path(dir);
    // The crease law goes to resources/ by its file name. The scene ships as written, unless it
    // names its law by a path or reads a FOLD file: then as resolved (the pattern inline).
    let law_name = law_path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| format!("crease law {} has no file name", law_path.display()))?
        .to_string();
    // A pattern's named laws go to resources/ by their file names too.
    let mut extra_files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut renamed = scene.crease_law.laws.clone();
    for (name, file) in &scene.crease_law.laws {
        let path = dir.join(file);
        crate::crease::CreaseLaw::from_csv_file(&path).map_err(|e| e.to_string())?;
        let base = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("crease law {} has no file name", path.display()))?
            .to_string();
        let bytes =
            std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let clash = (base == law_name && path != law_path)
            || extra_files.iter().any(|(b, x)| *b == base && *x != bytes);
        if clash {
            return Err(format!(
                "crease law {name:?}: another law file is also named {base:?}; the FMU's resources hold them by file name"
            ));
        }
        if base != law_name && !extra_files.iter().any(|(b, _)| *b == base) {
            extra_files.push((base.clone(), bytes));
        }
        renamed.insert(name.clone(), base);
    }
    let text = match text {
        Some(text)
            if law_name == scene.crease_law.file
                && renamed == scene.crease_law.laws
                && !matches!(scene.geometry, crate::scene::Geometry::Pattern { .. }) =>
        {
            text
        }
        _ => {
            scene.crease_law.file = law_name;
            scene.crease_law.laws = renamed;
            scene.to_toml_string()
        }
    };
    // Check the law loads before shipping it.
    crate::crease::CreaseLaw::from_csv_file(&law_path).map_err(|e| e.to_string())?;
    let law =
        std::fs::read(&law_path).map_err(|e| format!("cannot read {}: {e}", law_path.display()))?;
    let lib = std::fs::read(library)
        .map_err(|e| format!("cannot read the FMU library {}: {e}", library.display()))?;
    std::fs::create_dir_all(out_dir).map_err(|e| e.to_string())?;
    let out = out_dir.join(format!("{}.fmu", scene.name));
    let file = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let exe = opts.unix_permissions(0o755);
    let entries: Vec<(String, Vec<u8>, zip::write::SimpleFileOptions)> = vec![
        (
            "modelDescription.xml".into(),
            model_description(&scene).into_bytes(),
            opts,
        ),
        (format!("binaries/linux64/{}.so", scene.name), lib, exe),
        ("resources/scene.toml".into(), text.into_bytes(), opts),
        (format!("resources/{}", scene.crease_law.file), law, opts),
        (
            "documentation/index.html".into(),
            documentation(&scene).into_bytes(),
            opts,
        ),
    ];
    let mut entries = entries;
    for (base, bytes) in extra_files {
        entries.push((format!("resources/{base}"), bytes, opts));
    }
    for (name, bytes, o) in entries {
        zip.start_file(name.as_str(), o)
            .map_err(|e| e.to_string())?;
        zip.write_all(&bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(out)
}
