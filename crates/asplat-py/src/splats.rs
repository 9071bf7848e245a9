//! `asplat.fit`, `asplat.load` and the `SplatSet` they give.
use crate::arrays::{column, rows_array, vec3_array};
use crate::cloud::Cloud;
use crate::error;
use asplat_core::pipeline::{NoProgress, DEFAULT_DEGREE, DEFAULT_K};
use asplat_core::poly::num_coeffs;
use asplat_core::{fit_cloud, FitConfig, PointCloud, Selection};
use asplat_io::export::{export, ExportFormat, ExportOptions};
use asplat_io::Loaded;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A set of algebraic splats (paper §2.2): per splat an origin, a frame
/// (normal and tangent u; v = n × u), a disc radius R, the local feature
/// size h and the coefficients of its polynomial g(u, v). Arrays are
/// copied out on each access.
#[pyclass(module = "asplat", frozen)]
pub struct SplatSet {
    pub(crate) inner: asplat_core::SplatSet,
}

#[pymethods]
impl SplatSet {
    /// Polynomial degree of every splat (1 flat, 2 quadric, 3, 4).
    #[getter]
    fn degree(&self) -> usize {
        self.inner.degree
    }

    /// (N, 3) float32 splat origins.
    #[getter]
    fn centers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, self.inner.splats.iter().map(|s| s.origin))
    }

    /// (N, 3) float32 unit normals of the splats' frames.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, self.inner.splats.iter().map(|s| s.normal))
    }

    /// (N, 3) float32 unit tangents u (v = n × u).
    #[getter]
    fn tangents<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        vec3_array(py, self.inner.splats.iter().map(|s| s.u))
    }

    /// (N,) float32 disc radii R.
    #[getter]
    fn radius<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        column(py, self.inner.splats.iter().map(|s| s.radius).collect())
    }

    /// (N,) float32 local feature sizes h.
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        column(py, self.inner.splats.iter().map(|s| s.h).collect())
    }

    /// (N, K) float32 coefficients of g, K = (m + 1)(m + 2)/2, in the order
    /// 1, u, v, u², uv, v², u³, … (the splat file's).
    #[getter]
    fn coeffs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let k = num_coeffs(self.inner.degree);
        let n = self.inner.len();
        let flat: Vec<f32> = self
            .inner
            .splats
            .iter()
            .flat_map(|s| s.coeffs[..k].iter().copied())
            .collect();
        Array2::from_shape_vec((n, k), flat)
            .expect("n rows of K")
            .into_pyarray(py)
    }

    /// (N, 3) float32 clip lines (a, b, d): splat i keeps the part of its
    /// disc with a·u + b·v ≤ d·R; d = 1 keeps the whole disc.
    #[getter]
    fn clips<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let rows = self.inner.splats.iter().map(|s| {
            let c = s.clip;
            [c.dir[0], c.dir[1], c.offset.min(1.0)]
        });
        rows_array(py, rows)
    }

    /// (N, 3) uint8 colours, or None when the input had none.
    #[getter]
    fn colors<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<u8>>> {
        self.inner
            .has_color
            .then(|| rows_array(py, self.inner.splats.iter().map(|s| s.color)))
    }

    /// (2, 3) float32: the box of the input the splats were fitted to (the
    /// renderers frame it), else of the splats' origins.
    #[getter]
    fn bbox<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let (lo, hi) = self.inner.frame_bbox();
        vec3_array(py, [lo, hi].into_iter())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "SplatSet({} splats, degree {}{})",
            self.inner.len(),
            self.inner.degree,
            if self.inner.has_color { ", colors" } else { "" }
        )
    }

    /// Writes the splat file: binary PLY, or the compact file for a `.asz`
    /// path (layout 3, entropy coded, with `tolerance` its coefficient step
    /// in model units; `zstd`: layout 2 with its body through zstd),
    /// atomically.
    #[pyo3(signature = (path, zstd = false, tolerance = None))]
    fn save(
        &self,
        py: Python<'_>,
        path: PathBuf,
        zstd: bool,
        tolerance: Option<f32>,
    ) -> PyResult<()> {
        let layout = match (zstd, asplat_io::compact::Layout::from_zstd(zstd)) {
            (false, asplat_io::compact::Layout::Entropy(p)) => {
                asplat_io::compact::Layout::Entropy(asplat_io::compact::Precision {
                    tolerance,
                    ..p
                })
            }
            (_, l) => l,
        };
        py.detach(|| asplat_io::write_splats_as(&path, &self.inner, &layout))
            .map_err(error)
    }

    /// Exports for other tools: `"3dgs"` (the 3D Gaussian Splatting PLY),
    /// `"mesh"` (.ply, .obj or .glb by the path; `resolution` rings per
    /// disc, `whole_discs` to keep every disc whole), `"points"` (a dense
    /// resampled PLY at `spacing`) or `"compact"` (.asz). Returns what was
    /// written: `records`, `unit` and, for a mesh, `vertices`.
    #[pyo3(signature = (path, format = "3dgs", resolution = 4, whole_discs = false, spacing = None, zstd = false))]
    fn export<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        format: &str,
        resolution: usize,
        whole_discs: bool,
        spacing: Option<f64>,
        zstd: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let Some(f) = ExportFormat::from_name(format) else {
            return Err(error(format!(
                "{}: format '{format}': expected one of {}",
                path.display(),
                ExportFormat::NAMES.join(", ")
            )));
        };
        let opts = ExportOptions {
            resolution,
            whole_discs,
            spacing,
            layout: asplat_io::compact::Layout::from_zstd(zstd),
        };
        let w = py
            .detach(|| export(&path, &self.inner, f, &opts))
            .map_err(error)?;
        let d = PyDict::new(py);
        d.set_item("records", w.records)?;
        d.set_item("unit", w.unit)?;
        d.set_item("vertices", w.vertices)?;
        Ok(d)
    }
}

/// Fits algebraic splats to points, as `asplat fit` does: `points` an
/// (N, 3) array (or a `Cloud`, whose normals, colours and faces are used),
/// optional (N, 3) `normals` and `colors` (uint8, or floats in [0, 1]),
/// `degree` 1–4, the hole-free selection with quality factor `quality`
/// (or exactly `count` splats placed by LOP), neighbourhood size `k`.
/// `faces` marks the points as a mesh's vertices (no outlier filter, as
/// for a mesh file); `keep_outliers` and `trim=False` switch off the
/// outlier filter and the overhang trim. Rows with NaN or infinite
/// coordinates are dropped, with a warning.
#[pyfunction]
#[pyo3(signature = (points, normals = None, colors = None, degree = DEFAULT_DEGREE, quality = 1.0, count = None, k = DEFAULT_K, *, faces = None, keep_outliers = false, trim = true, seed = 0))]
pub fn fit(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
    colors: Option<&Bound<'_, PyAny>>,
    degree: usize,
    quality: f64,
    count: Option<usize>,
    k: usize,
    faces: Option<&Bound<'_, PyAny>>,
    keep_outliers: bool,
    trim: bool,
    seed: u64,
) -> PyResult<SplatSet> {
    let mut cloud = if let Ok(c) = points.cast::<Cloud>() {
        c.get().inner.clone()
    } else {
        PointCloud::from_positions(crate::arrays::vec3s(points, "points")?)
    };
    let n = cloud.len();
    let same_length = |len: usize, what: &str| -> PyResult<()> {
        if len == n {
            Ok(())
        } else {
            Err(error(format!("{what}: {len} rows for {n} points")))
        }
    };
    if let Some(nr) = normals {
        let v = crate::arrays::vec3s(nr, "normals")?;
        same_length(v.len(), "normals")?;
        cloud.normals = asplat_io::points::clean_normals(v);
    }
    if let Some(c) = colors {
        let v = crate::arrays::colors(c)?;
        same_length(v.len(), "colors")?;
        cloud.colors = Some(v);
    }
    if let Some(f) = faces {
        cloud.faces = crate::arrays::faces(f, n)?;
    }
    let dropped = cloud.drop_non_finite();
    if dropped > 0 {
        let msg = format!("dropped {dropped} points with NaN or infinite coordinates");
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &std::ffi::CString::new(msg)?,
            1,
        )?;
    }
    let selection = match count {
        Some(0) => return Err(error("count must be at least 1")),
        Some(m) => Selection::Count(m),
        None if quality > 0.0 && quality.is_finite() => Selection::HoleFree { quality },
        None => {
            return Err(error(format!(
                "quality must be a positive number, got {quality}"
            )))
        }
    };
    let mut cfg = FitConfig {
        degree,
        k,
        selection,
        seed,
        ..FitConfig::default()
    };
    if keep_outliers {
        cfg.outliers = None;
    }
    if !trim {
        cfg.overhang = None;
    }
    let out = py
        .detach(|| fit_cloud(&cloud, &cfg, &NoProgress))
        .map_err(error)?;
    Ok(SplatSet { inner: out.splats })
}

/// Reads a splat file (PLY or the compact `.asz`).
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<SplatSet> {
    match py.detach(|| asplat_io::read_any(&path)).map_err(error)? {
        Loaded::Splats(inner) => Ok(SplatSet { inner }),
        Loaded::Points(_) => Err(error(format!(
            "{}: is a point cloud, not a splat file (asplat.read reads it; asplat.fit fits it)",
            path.display()
        ))),
    }
}
