//! `asplat.read(path)` and the `Cloud` it gives.
use crate::arrays::{rows_array, vec3_array};
use crate::error;
use asplat_core::PointCloud;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A point cloud (or mesh) as read: its arrays are copied out on each
/// access.
#[pyclass(module = "asplat", frozen)]
pub struct Cloud {
    pub(crate) inner: PointCloud,
    dropped: usize,
}

#[pymethods]
impl Cloud {
    /// (N, 3) float32 positions (re-centred where the file's were large;
    /// see `offset`).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, self.inner.positions.iter().copied())
    }

    /// (N, 3) float32 unit normals, or None.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.normals.as_ref()?;
        Some(vec3_array(py, n.iter().copied()))
    }

    /// (N, 3) uint8 colours, or None.
    #[getter]
    fn colors<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<u8>>> {
        let c = self.inner.colors.as_ref()?;
        Some(rows_array(py, c.iter().copied()))
    }

    /// (M, 3) uint32 triangles where the file had faces, else None.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<u32>>> {
        let f = &self.inner.faces;
        (!f.is_empty()).then(|| rows_array(py, f.iter().copied()))
    }

    /// (3,) float64: what was subtracted from the file's coordinates
    /// (large georeferenced ones are re-centred before going to f32).
    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        crate::arrays::column(py, self.inner.offset.to_array().to_vec())
    }

    /// (S, 3) float32 sensor positions the file recorded (may be empty).
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, self.inner.sensors.iter().copied())
    }

    /// Points dropped on reading for NaN or infinite coordinates.
    #[getter]
    fn dropped_points(&self) -> usize {
        self.dropped
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Cloud({} points{}{}{})",
            c.len(),
            if c.normals.is_some() { ", normals" } else { "" },
            if c.colors.is_some() { ", colors" } else { "" },
            if c.faces.is_empty() {
                String::new()
            } else {
                format!(", {} faces", c.faces.len())
            }
        )
    }
}

/// Reads a point cloud or mesh: PLY, OBJ, XYZ, IFS, LAS/LAZ, PCD, E57, a
/// scanalyze .conf, or a .zip of one.
#[pyfunction]
pub fn read(py: Python<'_>, path: PathBuf) -> PyResult<Cloud> {
    let (inner, dropped) = py.detach(|| asplat_io::read_cloud(&path)).map_err(error)?;
    Ok(Cloud { inner, dropped })
}
