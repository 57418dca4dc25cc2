//! VTK XML writers for ParaView: unstructured hexahedra (`.vtu`), rectilinear grids (`.vtr`)
//! and time-series collections (`.pvd`), after "VTK File Formats" (Kitware, VTK User's Guide,
//! XML formats). Data arrays are inline `format="binary"`: base64 of a little-endian `UInt64`
//! byte count followed by the little-endian values, encoded as one stream (as VTK writes it).
//! Every file is written atomically ([`crate::io`]): a temporary in its folder, renamed into
//! place, so a reader never sees a half-written file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use thiserror::Error;

use crate::grid::RectilinearGrid;
use crate::io::Durability;

/// `VTK_HEXAHEDRON` cell type.
const VTK_HEXAHEDRON: u8 = 12;

/// Values of one field: one scalar or one 3-vector per point or cell.
#[derive(Clone, Copy, Debug)]
pub enum Field<'a> {
    /// One value per point or cell.
    Scalar(&'a [f64]),
    /// One 3-vector per point or cell.
    Vector(&'a [[f64; 3]]),
}

impl Field<'_> {
    /// Number of points or cells the field covers.
    pub fn len(&self) -> usize {
        match self {
            Field::Scalar(v) => v.len(),
            Field::Vector(v) => v.len(),
        }
    }

    /// Whether the field holds no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A field with the name ParaView shows for it.
#[derive(Clone, Copy, Debug)]
pub struct NamedField<'a> {
    /// Array name (unique within point data and within cell data).
    pub name: &'a str,
    /// The values.
    pub field: Field<'a>,
}

/// One dataset of a `.pvd` collection.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PvdEntry {
    /// Time of the dataset (s).
    pub time: f64,
    /// Part number (e.g. 0 for the substrate, 1 for the particle).
    pub part: u32,
    /// Path of the dataset relative to the folder of the `.pvd` file.
    pub file: String,
}

/// Why a VTK file could not be written.
#[derive(Debug, Error)]
pub enum VtkError {
    /// The file (or its temporary) could not be created, written or renamed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A field does not hold one value per point or per cell.
    #[error("{location} field `{name}` holds {found} values, expected {expected}")]
    LengthMismatch {
        /// Field name.
        name: String,
        /// `"point"` or `"cell"`.
        location: &'static str,
        /// Number of points or cells.
        expected: usize,
        /// Number of values given.
        found: usize,
    },
    /// A cell refers to a point that does not exist.
    #[error("cell {cell} refers to point {node}, but there are only {points} points")]
    NodeOutOfRange {
        /// Cell index.
        cell: usize,
        /// The offending point index.
        node: usize,
        /// Number of points.
        points: usize,
    },
    /// Two fields of the same location share a name, or a name is empty.
    #[error("{location} field name `{name}` is empty or used twice")]
    BadName {
        /// The name.
        name: String,
        /// `"point"` or `"cell"`.
        location: &'static str,
    },
    /// A `.pvd` entry has a non-finite time.
    #[error("pvd entry {index} has a non-finite time {time}")]
    NonFiniteTime {
        /// Entry index.
        index: usize,
        /// The time given (s).
        time: f64,
    },
    /// A grid axis is empty (a grid needs at least one node per axis).
    #[error("grid axis {axis} has no node")]
    EmptyAxis {
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
}

/// Write an unstructured grid of 8-node hexahedra (VTK node order) to `path` (`.vtu`), with
/// point fields (one value per point) and cell fields (one value per cell).
pub fn write_vtu(
    path: &Path,
    points: &[[f64; 3]],
    cells: &[[usize; 8]],
    point_data: &[NamedField<'_>],
    cell_data: &[NamedField<'_>],
) -> Result<(), VtkError> {
    check_fields(point_data, "point", points.len())?;
    check_fields(cell_data, "cell", cells.len())?;
    for (c, cell) in cells.iter().enumerate() {
        if let Some(&node) = cell.iter().find(|&&n| n >= points.len()) {
            return Err(VtkError::NodeOutOfRange {
                cell: c,
                node,
                points: points.len(),
            });
        }
    }
    let mut s = String::with_capacity(64 + 45 * points.len() + 90 * cells.len());
    header(&mut s, "UnstructuredGrid");
    let _ = writeln!(
        s,
        "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        cells.len()
    );
    s.push_str("      <Points>\n");
    data_array(
        &mut s,
        "Float64",
        "Points",
        3,
        &f64_bytes(points.as_flattened()),
    );
    s.push_str("      </Points>\n      <Cells>\n");
    let conn: Vec<u8> = cells
        .as_flattened()
        .iter()
        .flat_map(|&n| (n as i64).to_le_bytes())
        .collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    let offsets: Vec<u8> = (1..=cells.len())
        .flat_map(|c| (8 * c as i64).to_le_bytes())
        .collect();
    data_array(&mut s, "Int64", "offsets", 1, &offsets);
    data_array(
        &mut s,
        "UInt8",
        "types",
        1,
        &vec![VTK_HEXAHEDRON; cells.len()],
    );
    s.push_str("      </Cells>\n");
    fields(&mut s, "PointData", point_data);
    fields(&mut s, "CellData", cell_data);
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}

/// Write a rectilinear grid to `path` (`.vtr`): point fields in node order
/// `i + (nx+1)(j + (ny+1) k)` and cell fields in cell order `i + nx (j + ny k)`, as in
/// [`RectilinearGrid`] (which is VTK's order).
pub fn write_vtr(
    path: &Path,
    grid: &RectilinearGrid,
    point_data: &[NamedField<'_>],
    cell_data: &[NamedField<'_>],
) -> Result<(), VtkError> {
    for axis in 0..3 {
        if grid.axis(axis).is_empty() {
            return Err(VtkError::EmptyAxis { axis });
        }
    }
    check_fields(point_data, "point", grid.node_count())?;
    check_fields(cell_data, "cell", grid.cell_count())?;
    let [nx, ny, nz] = grid.cells();
    let extent = format!("0 {nx} 0 {ny} 0 {nz}");
    let mut s = String::with_capacity(1024);
    header(&mut s, "RectilinearGrid");
    let _ = writeln!(
        s,
        "  <RectilinearGrid WholeExtent=\"{extent}\">\n    <Piece Extent=\"{extent}\">"
    );
    fields(&mut s, "PointData", point_data);
    fields(&mut s, "CellData", cell_data);
    s.push_str("      <Coordinates>\n");
    for (name, axis) in [("x", &grid.x), ("y", &grid.y), ("z", &grid.z)] {
        data_array(&mut s, "Float64", name, 1, &f64_bytes(axis));
    }
    s.push_str("      </Coordinates>\n    </Piece>\n  </RectilinearGrid>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}

/// Write a ParaView collection (`.pvd`) listing datasets by time and part.
pub fn write_pvd(path: &Path, entries: &[PvdEntry]) -> Result<(), VtkError> {
    let mut s = String::with_capacity(128 + 96 * entries.len());
    s.push_str(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (index, e) in entries.iter().enumerate() {
        if !e.time.is_finite() {
            return Err(VtkError::NonFiniteTime {
                index,
                time: e.time,
            });
        }
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{:e}\" group=\"\" part=\"{}\" file=\"{}\"/>",
            e.time,
            e.part,
            escape(&e.file)
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}

pub(crate) fn check_fields(
    fields: &[NamedField<'_>],
    location: &'static str,
    expected: usize,
) -> Result<(), VtkError> {
    for (i, f) in fields.iter().enumerate() {
        if f.name.is_empty() || fields[..i].iter().any(|g| g.name == f.name) {
            return Err(VtkError::BadName {
                name: f.name.to_string(),
                location,
            });
        }
        if f.field.len() != expected {
            return Err(VtkError::LengthMismatch {
                name: f.name.to_string(),
                location,
                expected,
                found: f.field.len(),
            });
        }
    }
    Ok(())
}

pub(crate) fn header(s: &mut String, kind: &str) {
    let _ = writeln!(
        s,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    );
}

pub(crate) fn fields(s: &mut String, tag: &str, fields: &[NamedField<'_>]) {
    let _ = writeln!(s, "      <{tag}>");
    for f in fields {
        match f.field {
            Field::Scalar(v) => data_array(s, "Float64", f.name, 1, &f64_bytes(v)),
            Field::Vector(v) => data_array(s, "Float64", f.name, 3, &f64_bytes(v.as_flattened())),
        }
    }
    let _ = writeln!(s, "      </{tag}>");
}

/// One inline binary `DataArray`: base64 of the `UInt64` byte count and the bytes.
pub(crate) fn data_array(s: &mut String, ty: &str, name: &str, components: usize, bytes: &[u8]) {
    let _ = write!(
        s,
        "        <DataArray type=\"{ty}\" Name=\"{}\"",
        escape(name)
    );
    if components != 1 {
        let _ = write!(s, " NumberOfComponents=\"{components}\"");
    }
    s.push_str(" format=\"binary\">\n          ");
    let mut raw = Vec::with_capacity(8 + bytes.len());
    raw.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    raw.extend_from_slice(bytes);
    base64::engine::general_purpose::STANDARD.encode_string(&raw, s);
    s.push_str("\n        </DataArray>\n");
}

pub(crate) fn f64_bytes(v: &[f64]) -> Vec<u8> {
    if cfg!(target_endian = "little") {
        bytemuck::cast_slice(v).to_vec()
    } else {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }
}

/// Escape the characters XML does not allow inside an attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// [`crate::io::write_atomic`] with the path in the error.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), VtkError> {
    crate::io::write_atomic(path, bytes, Durability::Flushed).map_err(|source| VtkError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HexMesh, Symmetry, sphere};
    use serde_json::Value;
    use std::fs;
    use std::process::Command;

    /// Run an inline Python script on `path` and parse what it prints as JSON, with the
    /// interpreter `COLDSPRAY_PYTHON` names (set by `scripts/test.sh`, which installs the
    /// readers in a virtual environment when the system's Python lacks them), else
    /// `python3`. Fails (never skips) when Python or the reader module is missing, saying
    /// how to get it.
    fn python_json(script: &str, module: &str, path: &Path) -> Value {
        let python = std::env::var("COLDSPRAY_PYTHON").unwrap_or_else(|_| "python3".into());
        let out = Command::new(&python)
            .arg("-c")
            .arg(script)
            .arg(path)
            .output()
            .unwrap_or_else(|e| {
                panic!("cannot run {python} ({e}): run the suite with `scripts/test.sh`")
            });
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.contains("ModuleNotFoundError"),
            "{python} lacks the independent VTK reader {module}: run the suite with \
             `scripts/test.sh`, which installs it in a virtual environment\n{stderr}"
        );
        assert!(out.status.success(), "python reader failed:\n{stderr}");
        serde_json::from_slice(&out.stdout).expect("reader output is JSON")
    }

    const MESHIO: &str = r#"
import sys, json, meshio
m = meshio.read(sys.argv[1])
print(json.dumps({
    "points": m.points.tolist(),
    "cells": [[c.type, c.data.tolist()] for c in m.cells],
    "point_data": {k: v.tolist() for k, v in m.point_data.items()},
    "cell_data": {k: [b.tolist() for b in v] for k, v in m.cell_data.items()},
}))
"#;

    const VTK_VTR: &str = r#"
import sys, json
from vtkmodules.vtkIOXML import vtkXMLRectilinearGridReader
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkXMLRectilinearGridReader()
r.SetFileName(sys.argv[1])
r.Update()
assert r.GetErrorCode() == 0, r.GetErrorCode()
g = r.GetOutput()
def arrays(d):
    return {d.GetArrayName(i): vtk_to_numpy(d.GetArray(i)).tolist() for i in range(d.GetNumberOfArrays())}
print(json.dumps({
    "dims": list(g.GetDimensions()),
    "x": vtk_to_numpy(g.GetXCoordinates()).tolist(),
    "y": vtk_to_numpy(g.GetYCoordinates()).tolist(),
    "z": vtk_to_numpy(g.GetZCoordinates()).tolist(),
    "point_data": arrays(g.GetPointData()),
    "cell_data": arrays(g.GetCellData()),
}))
"#;

    /// ParaView's own reader (VTK): counts, hexahedron type and the total cell volume.
    const VTK_VTU: &str = r#"
import sys, json
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.vtkFiltersVerdict import vtkCellSizeFilter
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
assert r.GetErrorCode() == 0, r.GetErrorCode()
g = r.GetOutput()
f = vtkCellSizeFilter()
f.SetInputData(g)
f.Update()
vol = vtk_to_numpy(f.GetOutput().GetCellData().GetArray("Volume"))
print(json.dumps({
    "points": g.GetNumberOfPoints(),
    "hexahedra": sum(1 for i in range(g.GetNumberOfCells()) if g.GetCellType(i) == 12),
    "volume": float(vol.sum()),
    "temperature": vtk_to_numpy(g.GetPointData().GetArray("temperature")).tolist(),
}))
"#;

    const PVD: &str = r#"
import sys, json
import xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.get("type") == "Collection"
print(json.dumps([[float(d.get("timestep")), int(d.get("part")), d.get("file")]
                  for d in root.find("Collection").findall("DataSet")]))
"#;

    fn scalars(v: &Value) -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    }

    fn vectors(v: &Value) -> Vec<[f64; 3]> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let s = scalars(p);
                [s[0], s[1], s[2]]
            })
            .collect()
    }

    fn no_temporaries(dir: &Path) {
        let tmp: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(tmp.is_empty(), "temporary files left: {tmp:?}");
    }

    /// A quarter-sphere `.vtu` with point and cell scalars and vectors.
    fn sphere_vtu(dir: &Path) -> (PathBuf, HexMesh, Vec<f64>, Vec<f64>, Vec<[f64; 3]>) {
        let path = dir.join("particle.vtu");
        let m = sphere(1.0e-5, 3.0e-6, Symmetry::Quarter).unwrap();
        let temp: Vec<f64> = m
            .nodes
            .iter()
            .map(|p| 300.0 + 1e6 * (p[0] * p[1] - p[2]))
            .collect();
        let vol = m.element_volumes();
        let centroid: Vec<[f64; 3]> = m
            .elements
            .iter()
            .map(|e| [0, 1, 2].map(|d| e.iter().map(|&n| m.nodes[n][d]).sum::<f64>() / 8.0))
            .collect();
        write_vtu(
            &path,
            &m.nodes,
            &m.elements,
            &[
                NamedField {
                    name: "temperature",
                    field: Field::Scalar(&temp),
                },
                NamedField {
                    name: "position <&\"'>",
                    field: Field::Vector(&m.nodes),
                },
            ],
            &[
                NamedField {
                    name: "volume",
                    field: Field::Scalar(&vol),
                },
                NamedField {
                    name: "centroid",
                    field: Field::Vector(&centroid),
                },
            ],
        )
        .unwrap();
        no_temporaries(dir);
        (path, m, temp, vol, centroid)
    }

    #[test]
    fn vtu_reads_back_with_meshio() {
        let dir = tempfile::tempdir().unwrap();
        let (path, m, temp, vol, centroid) = sphere_vtu(dir.path());
        let r = python_json(MESHIO, "meshio", &path);
        assert_eq!(vectors(&r["points"]), m.nodes);
        let cells = r["cells"].as_array().unwrap();
        assert_eq!(cells.len(), 1);
        assert_eq!(cells[0][0], "hexahedron");
        let conn: Vec<[usize; 8]> = cells[0][1]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                let v: Vec<usize> = c
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_u64().unwrap() as usize)
                    .collect();
                v.try_into().unwrap()
            })
            .collect();
        assert_eq!(conn, m.elements);
        assert_eq!(scalars(&r["point_data"]["temperature"]), temp);
        assert_eq!(vectors(&r["point_data"]["position <&\"'>"]), m.nodes);
        assert_eq!(scalars(&r["cell_data"]["volume"][0]), vol);
        assert_eq!(vectors(&r["cell_data"]["centroid"][0]), centroid);
        println!(
            "vtu: {} points, {} cells, {} bytes",
            m.nodes.len(),
            m.elements.len(),
            fs::metadata(&path).unwrap().len()
        );
    }

    #[test]
    fn vtu_reads_back_with_vtk() {
        let dir = tempfile::tempdir().unwrap();
        let (path, m, temp, _, _) = sphere_vtu(dir.path());
        let v = python_json(VTK_VTU, "vtk", &path);
        assert_eq!(v["points"].as_u64(), Some(m.nodes.len() as u64));
        assert_eq!(v["hexahedra"].as_u64(), Some(m.elements.len() as u64));
        let vol = m.volume();
        assert!((v["volume"].as_f64().unwrap() - vol).abs() < 1e-12 * vol);
        assert_eq!(scalars(&v["temperature"]), temp);
    }

    #[test]
    fn vtr_reads_back_with_vtk() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("substrate.vtr");
        let grid = RectilinearGrid {
            x: vec![0.0, 1e-6, 2e-6, 3.2e-6, 4.6e-6],
            y: vec![0.0, 0.5e-6, 1.5e-6],
            z: vec![-3e-6, -1e-6, 0.0, 1e-6],
        };
        let [nx, ny, nz] = grid.nodes();
        let mut node_pos = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    assert_eq!(grid.node_index(i, j, k), node_pos.len());
                    node_pos.push([grid.x[i], grid.y[j], grid.z[k]]);
                }
            }
        }
        let [cx, cy, cz] = grid.cells();
        let (mut centre, mut volume) = (Vec::new(), Vec::new());
        for k in 0..cz {
            for j in 0..cy {
                for i in 0..cx {
                    assert_eq!(grid.cell_index(i, j, k), centre.len());
                    centre.push(grid.cell_center(i, j, k));
                    volume.push(grid.cell_volume(i, j, k));
                }
            }
        }
        let height: Vec<f64> = node_pos.iter().map(|p| p[2]).collect();
        write_vtr(
            &path,
            &grid,
            &[
                NamedField {
                    name: "height",
                    field: Field::Scalar(&height),
                },
                NamedField {
                    name: "velocity",
                    field: Field::Vector(&node_pos),
                },
            ],
            &[
                NamedField {
                    name: "volume fraction",
                    field: Field::Scalar(&volume),
                },
                NamedField {
                    name: "centre",
                    field: Field::Vector(&centre),
                },
            ],
        )
        .unwrap();
        no_temporaries(dir.path());
        let r = python_json(VTK_VTR, "vtk", &path);
        assert_eq!(r["dims"], serde_json::json!([nx, ny, nz]));
        assert_eq!(scalars(&r["x"]), grid.x);
        assert_eq!(scalars(&r["y"]), grid.y);
        assert_eq!(scalars(&r["z"]), grid.z);
        assert_eq!(scalars(&r["point_data"]["height"]), height);
        assert_eq!(vectors(&r["point_data"]["velocity"]), node_pos);
        assert_eq!(scalars(&r["cell_data"]["volume fraction"]), volume);
        assert_eq!(vectors(&r["cell_data"]["centre"]), centre);
    }

    #[test]
    fn pvd_lists_every_entry() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.pvd");
        let entries: Vec<PvdEntry> = (0..4)
            .flat_map(|i| {
                let t = 2.5e-9 * i as f64;
                [
                    PvdEntry {
                        time: t,
                        part: 0,
                        file: format!("substrate_{i:04}.vtr"),
                    },
                    PvdEntry {
                        time: t,
                        part: 1,
                        file: format!("particle_{i:04}.vtu"),
                    },
                ]
            })
            .collect();
        write_pvd(&path, &entries).unwrap();
        no_temporaries(dir.path());
        let r = python_json(PVD, "(nothing: xml is in the standard library)", &path);
        let back: Vec<PvdEntry> = r
            .as_array()
            .unwrap()
            .iter()
            .map(|e| PvdEntry {
                time: e[0].as_f64().unwrap(),
                part: e[1].as_u64().unwrap() as u32,
                file: e[2].as_str().unwrap().to_string(),
            })
            .collect();
        assert_eq!(back, entries);
    }

    #[test]
    fn bad_data_is_an_error_and_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("block.vtu");
        let m = HexMesh::block([2, 1, 1], [2.0, 1.0, 1.0]);
        write_vtu(&path, &m.nodes, &m.elements, &[], &[]).unwrap();
        let before = fs::read(&path).unwrap();
        let short = vec![0.0; m.nodes.len() - 1];
        let err = write_vtu(
            &path,
            &m.nodes,
            &m.elements,
            &[NamedField {
                name: "t",
                field: Field::Scalar(&short),
            }],
            &[],
        )
        .unwrap_err();
        assert!(matches!(
            err,
            VtkError::LengthMismatch {
                location: "point",
                expected: 12,
                found: 11,
                ..
            }
        ));
        let cells3 = vec![[0.0; 3]; 3];
        assert!(matches!(
            write_vtu(
                &path,
                &m.nodes,
                &m.elements,
                &[],
                &[NamedField {
                    name: "v",
                    field: Field::Vector(&cells3)
                }]
            ),
            Err(VtkError::LengthMismatch {
                location: "cell",
                expected: 2,
                found: 3,
                ..
            })
        ));
        let mut bad = m.elements.clone();
        bad[1][7] = 99;
        assert!(matches!(
            write_vtu(&path, &m.nodes, &bad, &[], &[]),
            Err(VtkError::NodeOutOfRange {
                cell: 1,
                node: 99,
                points: 12
            })
        ));
        let t = vec![0.0; 12];
        let twice = [
            NamedField {
                name: "t",
                field: Field::Scalar(&t),
            },
            NamedField {
                name: "t",
                field: Field::Scalar(&t),
            },
        ];
        assert!(matches!(
            write_vtu(&path, &m.nodes, &m.elements, &twice, &[]),
            Err(VtkError::BadName { .. })
        ));
        let grid = RectilinearGrid::uniform([2, 2, 2], [0.0; 3], [1.0; 3]);
        assert!(matches!(
            write_vtr(
                &dir.path().join("g.vtr"),
                &grid,
                &[],
                &[NamedField {
                    name: "c",
                    field: Field::Scalar(&t)
                }]
            ),
            Err(VtkError::LengthMismatch {
                location: "cell",
                expected: 8,
                found: 12,
                ..
            })
        ));
        assert!(matches!(
            write_pvd(
                &dir.path().join("a.pvd"),
                &[PvdEntry {
                    time: f64::NAN,
                    part: 0,
                    file: "x".into()
                }]
            ),
            Err(VtkError::NonFiniteTime { index: 0, .. })
        ));
        assert!(matches!(
            write_vtr(&dir.path().join("missing").join("g.vtr"), &grid, &[], &[]),
            Err(VtkError::Io { .. })
        ));
        assert_eq!(fs::read(&path).unwrap(), before);
        assert!(!dir.path().join("g.vtr").exists() && !dir.path().join("a.pvd").exists());
        no_temporaries(dir.path());
    }
}
