//! ParaView output: a [`SurfaceField`] as VTK XML unstructured grids (`.vtu`, binary data
//! inline as base64 with 64-bit headers, the form VTK's own writer uses when not appending), and
//! a time series of them as a `.pvd` collection.
//!
//! Each frame is two pieces: `<name>_<k>.vtu`, the facets as quadrilaterals (point data
//! `displacement_m`, `von_mises_mid_Pa`, `von_mises_faces_Pa`, `membrane_strain`; cell data
//! `facet`), and `<name>_creases_<k>.vtu`, each crease a polyline through its node couples (point
//! data `fold_angle_deg`, `crease_moment_N_m_per_m`; cell data `crease`). The collection lists
//! both under each time as parts 0 and 1, so ParaView opens the series as one multiblock dataset.
//! Degrees are used for the fold angle only here, at the edge, and say so in the name.

use crate::field::SurfaceField;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

const VTK_POLY_LINE: u8 = 4;
const VTK_QUAD: u8 = 9;

/// Standard base64 (RFC 4648, padded).
fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Values that a `DataArray` can hold.
trait Scalar: Copy {
    const TYPE: &'static str;
    fn put(self, out: &mut Vec<u8>);
}
macro_rules! scalar {
    ($($t:ty => $name:literal),*) => {$(
        impl Scalar for $t {
            const TYPE: &'static str = $name;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
scalar!(f64 => "Float64", i64 => "Int64", i32 => "Int32", u8 => "UInt8");

/// One `<DataArray>` element: `components` values per tuple, optionally named components.
fn data_array<T: Scalar>(
    xml: &mut String,
    name: &str,
    components: usize,
    component_names: &[&str],
    values: impl IntoIterator<Item = T>,
) {
    let mut raw = vec![0u8; 8];
    for v in values {
        v.put(&mut raw);
    }
    let len = (raw.len() - 8) as u64;
    raw[..8].copy_from_slice(&len.to_le_bytes());
    let tuples = (raw.len() - 8) / (components.max(1) * std::mem::size_of::<T>());
    let _ = write!(
        xml,
        r#"        <DataArray type="{}" Name="{name}" NumberOfComponents="{components}" NumberOfTuples="{tuples}""#,
        T::TYPE
    );
    for (i, c) in component_names.iter().enumerate() {
        let _ = write!(xml, r#" ComponentName{i}="{c}""#);
    }
    let _ = writeln!(xml, r#" format="binary">{}</DataArray>"#, base64(&raw));
}

/// An unstructured grid of `points` and cells (connectivity, offsets, types); `point_data` and
/// `cell_data` write their arrays.
fn unstructured_grid(
    time: f64,
    points: &[nalgebra::Vector3<f64>],
    cells: &[Vec<usize>],
    cell_type: u8,
    point_data: impl FnOnce(&mut String),
    cell_data: impl FnOnce(&mut String),
) -> String {
    let mut x = String::new();
    x += "<?xml version=\"1.0\"?>\n";
    x += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    x += "  <UnstructuredGrid>\n    <FieldData>\n";
    data_array(&mut x, "TimeValue", 1, &[], [time]);
    x += "    </FieldData>\n";
    let _ = writeln!(
        x,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        cells.len()
    );
    x += "      <PointData>\n";
    point_data(&mut x);
    x += "      </PointData>\n      <CellData>\n";
    cell_data(&mut x);
    x += "      </CellData>\n      <Points>\n";
    data_array(
        &mut x,
        "Points",
        3,
        &[],
        points.iter().flat_map(|p| [p.x, p.y, p.z]),
    );
    x += "      </Points>\n      <Cells>\n";
    data_array(
        &mut x,
        "connectivity",
        1,
        &[],
        cells.iter().flatten().map(|&i| i as i64),
    );
    data_array(
        &mut x,
        "offsets",
        1,
        &[],
        cells.iter().scan(0i64, |o, c| {
            *o += c.len() as i64;
            Some(*o)
        }),
    );
    data_array(&mut x, "types", 1, &[], cells.iter().map(|_| cell_type));
    x += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    x
}

/// The facets of `f` as a `.vtu` document.
pub fn surface_vtu(f: &SurfaceField, time: f64) -> String {
    let cells: Vec<Vec<usize>> = f.quads.iter().map(|q| q.to_vec()).collect();
    unstructured_grid(
        time,
        &f.points,
        &cells,
        VTK_QUAD,
        |x| {
            data_array(
                x,
                "displacement_m",
                3,
                &[],
                f.displacement.iter().flat_map(|d| [d.x, d.y, d.z]),
            );
            data_array(
                x,
                "von_mises_mid_Pa",
                1,
                &[],
                f.von_mises_mid.iter().copied(),
            );
            data_array(
                x,
                "von_mises_faces_Pa",
                1,
                &[],
                f.von_mises_faces.iter().copied(),
            );
            data_array(
                x,
                "membrane_strain",
                3,
                &["E11", "E22", "E12"],
                f.membrane_strain.iter().flatten().copied(),
            );
        },
        |x| data_array(x, "facet", 1, &[], f.quad_facet.iter().map(|&i| i as i32)),
    )
}

/// The creases of `f` as a `.vtu` document of polylines.
pub fn creases_vtu(f: &SurfaceField, time: f64) -> String {
    let points: Vec<_> = f.creases.iter().flat_map(|c| c.points.clone()).collect();
    let mut start = 0;
    let cells: Vec<Vec<usize>> = f
        .creases
        .iter()
        .map(|c| {
            let cell = (start..start + c.points.len()).collect();
            start += c.points.len();
            cell
        })
        .collect();
    unstructured_grid(
        time,
        &points,
        &cells,
        VTK_POLY_LINE,
        |x| {
            data_array(
                x,
                "fold_angle_deg",
                1,
                &[],
                f.creases
                    .iter()
                    .flat_map(|c| c.theta.iter().map(|t| t.to_degrees())),
            );
            data_array(
                x,
                "crease_moment_N_m_per_m",
                1,
                &[],
                f.creases.iter().flat_map(|c| c.moment.iter().copied()),
            );
        },
        |x| {
            data_array(
                x,
                "crease",
                1,
                &[],
                f.creases.iter().map(|c| c.crease as i32),
            )
        },
    )
}

/// A time series in one directory: frame files and the `.pvd` collection, rewritten after every
/// frame so that the series on disk is always complete.
#[derive(Clone, Debug)]
pub struct Series {
    dir: PathBuf,
    name: String,
    times: Vec<f64>,
}

impl Series {
    /// A series `dir/<name>.pvd`; creates `dir`.
    pub fn new(dir: &Path, name: &str) -> io::Result<Series> {
        std::fs::create_dir_all(dir)?;
        Ok(Series {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            times: Vec::new(),
        })
    }

    /// The collection file.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.name))
    }

    /// Frames written so far.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Time of the last frame.
    pub fn last_time(&self) -> Option<f64> {
        self.times.last().copied()
    }

    /// Forgets the frames after `time` and rewrites the collection (their files are overwritten by
    /// the next frames).
    pub fn truncate_after(&mut self, time: f64) -> io::Result<()> {
        let n = self.times.len();
        while self.times.last().is_some_and(|&t| t > time) {
            self.times.pop();
        }
        if self.times.len() < n {
            self.write_collection()?;
        }
        Ok(())
    }

    fn frame_files(&self, k: usize) -> [String; 2] {
        [
            format!("{}_{k:05}.vtu", self.name),
            format!("{}_creases_{k:05}.vtu", self.name),
        ]
    }

    /// Writes frame `time` (s) of the field and the updated collection.
    pub fn add(&mut self, f: &SurfaceField, time: f64) -> io::Result<()> {
        let k = self.times.len();
        let [a, b] = self.frame_files(k);
        std::fs::write(self.dir.join(a), surface_vtu(f, time))?;
        std::fs::write(self.dir.join(b), creases_vtu(f, time))?;
        self.times.push(time);
        self.write_collection()
    }

    /// The `.pvd` of the frames so far, replaced atomically.
    fn write_collection(&self) -> io::Result<()> {
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (k, t) in self.times.iter().enumerate() {
            for (part, file) in self.frame_files(k).iter().enumerate() {
                let _ = writeln!(
                    pvd,
                    "    <DataSet timestep=\"{t:.17e}\" part=\"{part}\" file=\"{file}\"/>"
                );
            }
        }
        pvd += "  </Collection>\n</VTKFile>\n";
        let tmp = self.dir.join(format!(".{}.pvd.tmp", self.name));
        std::fs::write(&tmp, pvd)?;
        std::fs::rename(tmp, self.pvd_path())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_lists_its_frames_and_forgets_those_after_a_restored_time() {
        let dir = std::env::temp_dir().join(format!("membrane_vtk_{}", std::process::id()));
        let mut f = SurfaceField::default();
        f.points = vec![nalgebra::Vector3::zeros(); 4];
        f.displacement = f.points.clone();
        f.von_mises_mid = vec![0.0; 4];
        f.von_mises_faces = vec![0.0; 4];
        f.membrane_strain = vec![[0.0; 3]; 4];
        f.quads = vec![[0, 1, 2, 3]];
        f.quad_facet = vec![0];
        let mut s = Series::new(&dir, "t").unwrap();
        for t in [0.0, 0.5, 1.0] {
            s.add(&f, t).unwrap();
        }
        let times = |s: &Series| {
            let pvd = std::fs::read_to_string(s.pvd_path()).unwrap();
            pvd.lines()
                .filter_map(|l| l.split("timestep=\"").nth(1))
                .map(|r| r.split('"').next().unwrap().parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        };
        assert_eq!(times(&s), [0.0, 0.0, 0.5, 0.5, 1.0, 1.0]);
        s.truncate_after(0.5).unwrap();
        assert_eq!(times(&s), [0.0, 0.0, 0.5, 0.5]);
        assert_eq!(s.last_time(), Some(0.5));
        s.add(&f, 0.75).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(times(&s), [0.0, 0.0, 0.5, 0.5, 0.75, 0.75]);
        let vtu = std::fs::read_to_string(dir.join("t_00002.vtu")).unwrap();
        assert!(vtu.contains(r#"NumberOfPoints="4" NumberOfCells="1""#));
        // The 8-byte header of the time value says 8 bytes, then 0.75.
        let mut raw = 8u64.to_le_bytes().to_vec();
        raw.extend_from_slice(&0.75f64.to_le_bytes());
        assert!(vtu.contains(&base64(&raw)));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn base64_matches_rfc_4648_test_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
