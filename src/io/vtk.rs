//! VTK output: one `.vtu` (XML unstructured grid) per output time and a
//! `result.pvd` collection with the time values, for ParaView.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
};

use crate::error::{Error, Result};
use crate::material::tensor::SQRT2;
use crate::solver::Model;

/// Writes the `.vtu` files and the `.pvd` collection of a run.
#[derive(Debug)]
pub struct VtkSeries {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

fn tensor6(v: [f64; 4]) -> [f64; 6] {
    // ParaView's symmetric-tensor order: XX, YY, ZZ, XY, YZ, XZ.
    [v[0], v[1], v[2], v[3] / SQRT2, 0.0, 0.0]
}

impl VtkSeries {
    /// A series written into `dir`.
    pub fn new(dir: &Path) -> VtkSeries {
        VtkSeries {
            dir: dir.to_path_buf(),
            entries: Vec::new(),
        }
    }

    /// Writes the model's current state as `step_NNNNN.vtu` and rewrites
    /// `result.pvd`. Returns the file written.
    pub fn write(&mut self, model: &Model) -> Result<PathBuf> {
        let name = format!("step_{:05}.vtu", self.entries.len());
        let path = self.dir.join(&name);
        let n = model.n_nodes();
        let x = model.positions();
        let mut points = Vec::with_capacity(3 * n);
        for p in x {
            points.extend_from_slice(&[p[0], p[1], 0.0]);
        }
        let tris = model.mesh().triangles();
        let mut connectivity = Vec::with_capacity(3 * tris.len());
        let mut offsets = Vec::with_capacity(tris.len());
        for (k, t) in tris.iter().enumerate() {
            connectivity.extend(t.iter().map(|&v| v as u64));
            offsets.push(3 * (k as u64 + 1));
        }
        let vec3 =
            |f: &[[f64; 2]]| -> Vec<f64> { f.iter().flat_map(|v| [v[0], v[1], 0.0]).collect() };
        let mut point = vec![
            Attribute::DataArray(
                DataArray::vectors("displacement").with_data(vec3(model.displacements())),
            ),
            Attribute::DataArray(
                DataArray::vectors("velocity").with_data(vec3(model.velocities())),
            ),
            Attribute::DataArray(
                DataArray::vectors("acceleration").with_data(vec3(model.accelerations_now())),
            ),
            Attribute::DataArray(
                DataArray::tensors("stress").with_data(
                    (0..n)
                        .flat_map(|j| tensor6(model.stress(j)))
                        .collect::<Vec<f64>>(),
                ),
            ),
            Attribute::DataArray(
                DataArray::tensors("strain").with_data(
                    (0..n)
                        .flat_map(|j| tensor6(model.strain(j)))
                        .collect::<Vec<f64>>(),
                ),
            ),
            Attribute::DataArray(
                DataArray::scalars("material", 1).with_data(
                    (0..n)
                        .map(|j| model.material_of(j).map_or(-1, |m| m.0 as i32))
                        .collect::<Vec<i32>>(),
                ),
            ),
            Attribute::DataArray(
                DataArray::scalars("boundary", 1).with_data(
                    model
                        .mesh()
                        .boundary()
                        .iter()
                        .map(|&b| b as u8)
                        .collect::<Vec<u8>>(),
                ),
            ),
            Attribute::DataArray(DataArray::scalars("mass", 1).with_data(model.masses().to_vec())),
            Attribute::DataArray(
                DataArray::scalars("smoothing_area", 1)
                    .with_data(model.mesh().smoothing_areas().to_vec()),
            ),
        ];
        let has_p = (0..n).any(|j| model.internal_state(j, "EquivalentPlasticStrain").is_some());
        if has_p {
            let p: Vec<f64> = (0..n)
                .map(|j| {
                    model
                        .internal_state(j, "EquivalentPlasticStrain")
                        .map_or(0.0, |v| v[0])
                })
                .collect();
            point.push(Attribute::DataArray(
                DataArray::scalars("equivalent_plastic_strain", 1).with_data(p),
            ));
        }
        let vtk = Vtk {
            version: Version::new((1, 0)),
            byte_order: ByteOrder::LittleEndian,
            title: format!("nspfem t = {} s", model.time()),
            file_path: None,
            data: DataSet::inline(UnstructuredGridPiece {
                points: points.into(),
                cells: Cells {
                    cell_verts: VertexNumbers::XML {
                        connectivity,
                        offsets,
                    },
                    types: vec![CellType::Triangle; tris.len()],
                },
                data: Attributes {
                    point,
                    cell: vec![],
                },
            }),
        };
        vtk.export(&path).map_err(|e| Error::Output {
            path: path.clone(),
            what: format!("{e:?}"),
        })?;
        self.entries.push((model.time(), name));
        self.write_pvd()?;
        Ok(path)
    }

    fn write_pvd(&self) -> Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, f) in &self.entries {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        let path = self.dir.join("result.pvd");
        std::fs::write(&path, s).map_err(|e| Error::io(path, e))
    }

    /// Number of files written.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// `true` when nothing was written.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}
