//! VTK XML output of the r–z quadrilateral meshes: an unstructured grid of `VTK_QUAD` cells
//! with the r–z plane mapped to x–y (points `[r, z, 0]`), which ParaView opens as it is
//! (the same inline binary arrays and atomic write as [`crate::vtk::write_vtu`]).

use std::fmt::Write as _;
use std::path::Path;

use crate::vtk::{
    NamedField, VtkError, check_fields, data_array, f64_bytes, fields, header, write_atomic,
};

/// `VTK_QUAD` cell type.
const VTK_QUAD: u8 = 9;

/// Write an unstructured grid of 4-node quadrilaterals to `path` (`.vtu`): `points` are
/// `[r, z]` (written as `[r, z, 0]`), `cells` counter-clockwise in the (r, z) plane, with point
/// fields (one value per point) and cell fields (one value per cell). Vector fields are
/// 3-vectors; an r–z vector `[v_r, v_z]` is given as `[v_r, v_z, 0]`.
pub fn write_vtu_quads(
    path: &Path,
    points: &[[f64; 2]],
    cells: &[[usize; 4]],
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
    let mut s = String::with_capacity(64 + 45 * points.len() + 50 * cells.len());
    header(&mut s, "UnstructuredGrid");
    let _ = writeln!(
        s,
        "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        cells.len()
    );
    s.push_str("      <Points>\n");
    let xyz: Vec<f64> = points.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
    data_array(&mut s, "Float64", "Points", 3, &f64_bytes(&xyz));
    s.push_str("      </Points>\n      <Cells>\n");
    let conn: Vec<u8> = cells
        .as_flattened()
        .iter()
        .flat_map(|&n| (n as i64).to_le_bytes())
        .collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    let offsets: Vec<u8> = (1..=cells.len())
        .flat_map(|c| (4 * c as i64).to_le_bytes())
        .collect();
    data_array(&mut s, "Int64", "offsets", 1, &offsets);
    data_array(&mut s, "UInt8", "types", 1, &vec![VTK_QUAD; cells.len()]);
    s.push_str("      </Cells>\n");
    fields(&mut s, "PointData", point_data);
    fields(&mut s, "CellData", cell_data);
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quad_mesh::half_disk;
    use crate::vtk::Field;
    use std::process::Command;

    /// ParaView's own reader (VTK): quad count and the total cell area.
    const READER: &str = r#"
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
area = vtk_to_numpy(f.GetOutput().GetCellData().GetArray("Area"))
print(json.dumps({
    "points": g.GetNumberOfPoints(),
    "quads": sum(1 for i in range(g.GetNumberOfCells()) if g.GetCellType(i) == 9),
    "area": float(area.sum()),
    "radius": vtk_to_numpy(g.GetPointData().GetArray("radius")).tolist(),
}))
"#;

    #[test]
    fn paraview_reads_the_half_disk_with_its_area_and_fields() {
        let m = half_disk(1e-3, 0.2e-3).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("disk.vtu");
        let radius: Vec<f64> = m.nodes.iter().map(|p| p[0]).collect();
        let area = m.element_areas();
        write_vtu_quads(
            &path,
            &m.nodes,
            &m.elements,
            &[NamedField {
                name: "radius",
                field: Field::Scalar(&radius),
            }],
            &[NamedField {
                name: "area",
                field: Field::Scalar(&area),
            }],
        )
        .unwrap();
        let python = std::env::var("COLDSPRAY_PYTHON").unwrap_or_else(|_| "python3".into());
        let out = Command::new(&python)
            .arg("-c")
            .arg(READER)
            .arg(&path)
            .output()
            .unwrap_or_else(|e| {
                panic!("cannot run {python} ({e}): run the suite with `scripts/test.sh`")
            });
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "the VTK reader failed:\n{stderr}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["points"], m.nodes.len());
        assert_eq!(v["quads"], m.elements.len());
        let read = v["area"].as_f64().unwrap();
        assert!((read - m.area()).abs() < 1e-12 * m.area(), "{read}");
        let r: Vec<f64> = serde_json::from_value(v["radius"].clone()).unwrap();
        assert_eq!(r, radius);
    }

    #[test]
    fn a_cell_with_a_missing_point_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = write_vtu_quads(
            &dir.path().join("x.vtu"),
            &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            &[[0, 1, 2, 3]],
            &[],
            &[],
        )
        .unwrap_err();
        assert!(matches!(e, VtkError::NodeOutOfRange { node: 3, .. }), "{e}");
    }
}
