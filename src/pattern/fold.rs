//! FOLD import: a crease pattern and its folded form from a FOLD file (the JSON format of the
//! FOLD specification and of Origami Simulator).
//!
//! Read: `vertices_coords` (the flat pattern, z = 0 if given), `faces_vertices`,
//! `edges_vertices`, `edges_assignment`, `edges_foldAngle` and, for the folded rest state, the
//! `vertices_coords` of a frame in `file_frames` whose `frame_classes` hold `"foldedForm"`
//! (the first, or the one asked for). Lengths are in the file's `frame_unit` (m, cm, mm, um,
//! in) or, where it says none (`"unit"`), in the unit the caller gives.
//!
//! Edges: M and V are creases (mountain, valley); B is boundary; F is flat: two triangles that
//! meet across an F edge and form a parallelogram are one facet. U (unassigned), C (cut) and J
//! (join) edges and faces that are not parallelograms (after merging) are refused with a
//! message that names them. A file without a folded form is folded rigidly by its
//! `edges_foldAngle` ([`super::fold_rigidly`]: facet 0 stays in z = 0, the deployment plane). `edges_foldAngle` is in degrees from flat, positive for valleys:
//! the paper's bilateral angle is θ = 180° − |fold angle|; the import reports how far the
//! folded form's angles are from it (Origami Simulator writes the target angles there, not the
//! folded form's).

use super::{side_key, Assignment, Pattern, PatternCrease, PatternError};

use serde_json::Value;
use std::collections::HashMap;

/// What an import found besides the pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct FoldReport {
    /// Faces of the file, and the facets they became.
    pub faces: usize,
    pub facets: usize,
    /// Triangle pairs merged across F edges.
    pub merged: usize,
    /// M and V creases.
    pub mountains: usize,
    pub valleys: usize,
    /// The folded-form frame used (index in `file_frames`); none: folded rigidly from
    /// `edges_foldAngle` ([`super::fold_rigidly`], facet 0 in z = 0).
    pub frame: Option<usize>,
    /// Largest |θ_folded − (180° − |edges_foldAngle|)| over the creases (deg), if the file
    /// gives fold angles.
    pub fold_angle_gap_deg: Option<f64>,
    /// Metres per file length unit.
    pub metres_per_unit: f64,
}

fn err<T>(msg: impl Into<String>) -> Result<T, PatternError> {
    Err(PatternError(format!("FOLD: {}", msg.into())))
}

/// Metres per length unit of FOLD's `frame_unit`.
pub fn unit_scale(unit: &str) -> Option<f64> {
    Some(match unit {
        "m" => 1.0,
        "cm" => 1e-2,
        "mm" => 1e-3,
        "um" => 1e-6,
        "nm" => 1e-9,
        "in" => 0.0254,
        "pt" => 0.0254 / 72.0,
        _ => return None,
    })
}

fn coords(v: &Value, key: &str) -> Result<Vec<Vec<f64>>, PatternError> {
    let Some(a) = v.get(key) else {
        return err(format!("`{key}` is missing"));
    };
    let Some(a) = a.as_array() else {
        return err(format!("`{key}` is not an array"));
    };
    a.iter()
        .enumerate()
        .map(|(k, p)| {
            let p = p.as_array().filter(|p| p.len() == 2 || p.len() == 3);
            let Some(p) = p else {
                return err(format!("`{key}`[{k}] is not a point of 2 or 3 coordinates"));
            };
            p.iter()
                .map(|x| {
                    x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                        PatternError(format!("FOLD: `{key}`[{k}] has a non-numeric coordinate"))
                    })
                })
                .collect()
        })
        .collect()
}

fn index_lists(v: &Value, key: &str, nv: usize) -> Result<Vec<Vec<usize>>, PatternError> {
    let Some(a) = v.get(key).and_then(Value::as_array) else {
        return err(format!("`{key}` is missing or not an array"));
    };
    a.iter()
        .enumerate()
        .map(|(k, l)| {
            let Some(l) = l.as_array() else {
                return err(format!("`{key}`[{k}] is not an array"));
            };
            l.iter()
                .map(|x| match x.as_u64() {
                    Some(i) if (i as usize) < nv => Ok(i as usize),
                    _ => err(format!(
                        "`{key}`[{k}] has {x}, not a vertex index below {nv}"
                    )),
                })
                .collect()
        })
        .collect()
}

/// Reads a FOLD text. `unit` overrides the file's `frame_unit` (metres per length unit is taken
/// from it); `frame` picks the folded-form frame (index in `file_frames`).
pub fn import(
    text: &str,
    unit: Option<&str>,
    frame: Option<usize>,
) -> Result<(Pattern, FoldReport), PatternError> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| PatternError(format!("FOLD: not JSON: {e}")))?;
    if !v.is_object() {
        return err("the file is not a JSON object");
    }
    let file_unit = v
        .get("frame_unit")
        .and_then(Value::as_str)
        .unwrap_or("unit");
    // A unit given by the caller serves a file that says none; it may not contradict one.
    if let Some(u) = unit {
        if file_unit != "unit" && unit_scale(file_unit) != unit_scale(u) {
            return err(format!(
                "the file's frame_unit is {file_unit:?}, the unit given is {u:?}: a unit is given only for files in \"unit\""
            ));
        }
    }
    let unit_name = if file_unit == "unit" {
        unit.unwrap_or(file_unit)
    } else {
        file_unit
    };
    let Some(scale) = unit_scale(unit_name) else {
        return err(format!(
            "length unit {unit_name:?} is not one of m, cm, mm, um, nm, in, pt (a file whose frame_unit is \"unit\" needs the unit given: fold_unit in the scene, --unit on the command line)"
        ));
    };
    let flat = coords(&v, "vertices_coords")?;
    let nv = flat.len();
    for (k, p) in flat.iter().enumerate() {
        if p.len() == 3 && p[2].abs() > 1e-9 * (p[0].abs() + p[1].abs() + 1.0) {
            return err(format!(
                "vertices_coords[{k}] has z = {}: the top-level frame must be the flat crease pattern",
                p[2]
            ));
        }
    }
    let faces = index_lists(&v, "faces_vertices", nv)?;
    let edges = index_lists(&v, "edges_vertices", nv)?;
    let Some(assign) = v.get("edges_assignment").and_then(Value::as_array) else {
        return err("`edges_assignment` is missing: creases need their M/V assignment");
    };
    if assign.len() != edges.len() {
        return err(format!(
            "`edges_assignment` has {} entries, `edges_vertices` {}",
            assign.len(),
            edges.len()
        ));
    }
    let fold_angles: Option<Vec<f64>> = match v.get("edges_foldAngle") {
        None | Some(Value::Null) => None,
        Some(a) => {
            let a = a
                .as_array()
                .filter(|a| a.len() == edges.len())
                .ok_or_else(|| {
                    PatternError("FOLD: `edges_foldAngle` is not one number per edge".into())
                })?;
            Some(a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        }
    };
    // The folded form.
    let frames = v
        .get("file_frames")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let is_folded = |f: &Value| {
        f.get("frame_classes")
            .and_then(Value::as_array)
            .is_some_and(|c| c.iter().any(|x| x.as_str() == Some("foldedForm")))
            && f.get("vertices_coords").is_some()
    };
    // The folded form: a frame of the file, else the fold angles folded rigidly (below).
    let frame_index = match frame {
        Some(k) => {
            if k >= frames.len() || !is_folded(&frames[k]) {
                return err(format!(
                    "file_frames[{k}] is not a folded form with vertices_coords ({} frames)",
                    frames.len()
                ));
            }
            Some(k)
        }
        None => frames.iter().position(is_folded),
    };
    let folded = match frame_index {
        Some(k) => {
            let f = coords(&frames[k], "vertices_coords")?;
            if f.len() != nv {
                return err(format!(
                    "the folded form has {} vertices, the crease pattern {nv}",
                    f.len()
                ));
            }
            Some(f)
        }
        None if fold_angles.is_none() => {
            return err(
                "no folded form and no edges_foldAngle: the stress-free reference must be folded (a crease flat in the reference has no fold direction); add a file_frames entry with frame_classes [\"foldedForm\"] and its vertices_coords, or the fold angles",
            )
        }
        None => None,
    };
    // Edges by vertex pair.
    let mut edge_at: HashMap<(usize, usize), usize> = HashMap::new();
    for (e, uv) in edges.iter().enumerate() {
        if uv.len() != 2 || uv[0] == uv[1] {
            return err(format!("edges_vertices[{e}] is not two distinct vertices"));
        }
        edge_at.insert(side_key(uv[0], uv[1]), e);
    }
    let mut bad: Vec<String> = Vec::new();
    let mut kind: Vec<char> = Vec::with_capacity(edges.len());
    for (e, a) in assign.iter().enumerate() {
        let c = a.as_str().unwrap_or("?");
        let ch = match c {
            "M" | "m" => 'M',
            "V" | "v" => 'V',
            "B" | "b" => 'B',
            "F" | "f" => 'F',
            other => {
                bad.push(format!("edge {e} ({other})"));
                '?'
            }
        };
        kind.push(ch);
    }
    if !bad.is_empty() {
        return err(format!(
            "only M, V, B and F edges are modelled (U: unassigned, C: cut, J: join are not): {}",
            bad.join(", ")
        ));
    }
    // Merge triangle pairs across F edges.
    let side_edge = |f: &[usize], s: usize| -> Option<usize> {
        edge_at.get(&side_key(f[s], f[(s + 1) % f.len()])).copied()
    };
    let mut f_faces: HashMap<usize, Vec<usize>> = HashMap::new();
    for (fi, f) in faces.iter().enumerate() {
        if f.len() < 3 {
            return err(format!("faces_vertices[{fi}] has fewer than 3 vertices"));
        }
        for s in 0..f.len() {
            match side_edge(f, s) {
                None => {
                    return err(format!(
                        "face {fi}: its side {}–{} is not in edges_vertices",
                        f[s],
                        f[(s + 1) % f.len()]
                    ))
                }
                Some(e) if kind[e] == 'F' => f_faces.entry(e).or_default().push(fi),
                _ => {}
            }
        }
    }
    let mut used = vec![false; faces.len()];
    let mut facets: Vec<[usize; 4]> = Vec::new();
    let mut merged = 0;
    let mut f_edges: Vec<_> = f_faces.into_iter().collect();
    f_edges.sort();
    for (e, fs) in &f_edges {
        let ok = fs.len() == 2 && fs.iter().all(|&f| faces[f].len() == 3);
        if !ok || fs.iter().any(|&f| used[f]) {
            return err(format!(
                "flat edge {e} ({}–{}) does not join exactly two triangles that no other flat edge joins (faces {fs:?}): only a parallelogram split into two triangles is merged",
                edges[*e][0], edges[*e][1]
            ));
        }
        let (a, b) = (edges[*e][0], edges[*e][1]);
        let apex = |f: usize| {
            faces[f]
                .iter()
                .copied()
                .find(|&x| x != a && x != b)
                .ok_or_else(|| PatternError(format!("FOLD: face {f} repeats a vertex")))
        };
        let (c, d) = (apex(fs[0])?, apex(fs[1])?);
        facets.push([c, a, d, b]);
        used[fs[0]] = true;
        used[fs[1]] = true;
        merged += 1;
    }
    let mut bad_faces = Vec::new();
    for (fi, f) in faces.iter().enumerate() {
        if used[fi] {
            continue;
        }
        if f.len() == 4 {
            facets.push([f[0], f[1], f[2], f[3]]);
        } else {
            bad_faces.push(format!("face {fi} ({} vertices)", f.len()));
        }
    }
    if !bad_faces.is_empty() {
        return err(format!(
            "faces that are not parallelograms (nor two triangles across a flat edge): {}",
            bad_faces.join(", ")
        ));
    }
    // Creases.
    let mut creases = Vec::new();
    let (mut mountains, mut valleys) = (0, 0);
    let mut crease_edges = Vec::new();
    for (e, uv) in edges.iter().enumerate() {
        let assignment = match kind[e] {
            'M' => {
                mountains += 1;
                Assignment::Mountain
            }
            'V' => {
                valleys += 1;
                Assignment::Valley
            }
            _ => continue,
        };
        creases.push(PatternCrease {
            vertices: [uv[0], uv[1]],
            assignment,
        });
        crease_edges.push(e);
    }
    let flat_m: Vec<[f64; 2]> = flat.iter().map(|p| [p[0] * scale, p[1] * scale]).collect();
    let folded_m: Vec<[f64; 3]> = match &folded {
        Some(f) => f
            .iter()
            .map(|p| {
                [
                    p[0] * scale,
                    p[1] * scale,
                    p.get(2).copied().unwrap_or(0.0) * scale,
                ]
            })
            .collect(),
        None => {
            let fa = fold_angles.as_ref().expect("checked above");
            let angles: Vec<f64> = crease_edges.iter().map(|&e| fa[e].to_radians()).collect();
            super::fold_rigidly(&flat_m, &facets, &creases, &angles)?
        }
    };
    let pattern = Pattern {
        flat: flat_m,
        folded: folded_m,
        facets,
        creases,
        names: Vec::new(),
    };
    let fold_angle_gap_deg = match &fold_angles {
        Some(fa) if folded.is_some() => {
            let rest = pattern.rest_folds()?;
            Some(
                crease_edges
                    .iter()
                    .zip(&rest)
                    .map(|(&e, (theta, _))| (theta.to_degrees() - (180.0 - fa[e].abs())).abs())
                    .fold(0.0, f64::max),
            )
        }
        _ => None,
    };
    let report = FoldReport {
        faces: faces.len(),
        facets: pattern.facets.len(),
        merged,
        mountains,
        valleys,
        frame: frame_index,
        fold_angle_gap_deg,
        metres_per_unit: scale,
    };
    Ok((pattern, report))
}

/// The pattern as a FOLD text (flat crease pattern, one folded-form frame, in metres; facets
/// as quadrilateral faces), e.g. to view it in Origami Simulator or to start a new pattern.
pub fn export(p: &Pattern, title: &str) -> String {
    let rest = p.rest_folds().ok();
    let mut edges: Vec<([usize; 2], &str, f64)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (k, c) in p.creases.iter().enumerate() {
        seen.insert(side_key(c.vertices[0], c.vertices[1]));
        let theta = rest.as_ref().map_or(std::f64::consts::PI, |r| r[k].0);
        let sign = if c.assignment == Assignment::Valley {
            1.0
        } else {
            -1.0
        };
        edges.push((
            c.vertices,
            if sign > 0.0 { "V" } else { "M" },
            sign * (180.0 - theta.to_degrees()),
        ));
    }
    for f in &p.facets {
        for s in 0..4 {
            let (u, w) = (f[s], f[(s + 1) % 4]);
            if seen.insert(side_key(u, w)) {
                edges.push(([u, w], "B", 0.0));
            }
        }
    }
    let json = serde_json::json!({
        "file_spec": 1.1,
        "file_creator": "membrane",
        "file_title": title,
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "frame_unit": "m",
        "vertices_coords": p.flat.iter().map(|v| vec![v[0], v[1], 0.0]).collect::<Vec<_>>(),
        "faces_vertices": p.facets,
        "edges_vertices": edges.iter().map(|e| e.0).collect::<Vec<_>>(),
        "edges_assignment": edges.iter().map(|e| e.1).collect::<Vec<_>>(),
        "edges_foldAngle": edges.iter().map(|e| e.2).collect::<Vec<_>>(),
        "file_frames": [{
            "frame_classes": ["foldedForm"],
            "frame_inherit": true,
            "frame_parent": 0,
            "frame_unit": "m",
            "vertices_coords": p.folded,
        }],
    });
    serde_json::to_string_pretty(&json).expect("a FOLD object serializes")
}
