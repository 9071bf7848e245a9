//! numpy arrays in and out: (N, 3) rows to and from the library's
//! `Vec<Vec3>` and colour triples, with shapes and dtypes checked.
use crate::error;
use glam::Vec3;
use numpy::ndarray::{Array1, Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// An (N, 3) array of any real dtype as points (one copy: float32 and
/// float64 arrays are read in place; anything else numpy converts first).
pub fn vec3s(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vec3>> {
    fn rows<T: Copy + Into<f64>>(a: ArrayView2<'_, T>) -> Vec<Vec3> {
        a.rows()
            .into_iter()
            .map(|r| Vec3::new(r[0].into() as f32, r[1].into() as f32, r[2].into() as f32))
            .collect()
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f32>>() {
        check_shape(a.shape(), what)?;
        return Ok(rows(a.as_array()));
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f64>>() {
        check_shape(a.shape(), what)?;
        return Ok(rows(a.as_array()));
    }
    let a = as_f64_array(obj, what)?;
    check_shape(a.shape(), what)?;
    Ok(rows(a.as_array()))
}

/// Colours: (N, 3) uint8 as they are; any other real dtype as unit floats
/// when every value is within [0, 1] (Open3D's colours), else as 0–255.
pub fn colors(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u8; 3]>> {
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, u8>>() {
        check_shape(a.shape(), "colors")?;
        return Ok(a
            .as_array()
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect());
    }
    let a = as_f64_array(obj, "colors")?;
    check_shape(a.shape(), "colors")?;
    let col: Vec<[f64; 3]> = a
        .as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    if col.iter().flatten().any(|v| !v.is_finite()) {
        return Err(error("colors: holds NaN or infinite values"));
    }
    Ok(asplat_io::points::colors_to_u8(&col))
}

/// Triangles: an (M, 3) array of integers.
pub fn faces(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<[u32; 3]>> {
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "int64"))
        .map_err(|_| error("faces: expected an (M, 3) array of vertex indices"))?;
    let a = a
        .extract::<PyReadonlyArray2<'_, i64>>()
        .map_err(|_| error("faces: expected an (M, 3) array of vertex indices"))?;
    check_shape(a.shape(), "faces")?;
    a.as_array()
        .rows()
        .into_iter()
        .map(|r| {
            let t = [r[0], r[1], r[2]];
            if t.iter().all(|&i| i >= 0 && (i as usize) < n) {
                Ok(t.map(|i| i as u32))
            } else {
                Err(error(format!(
                    "faces: a triangle {t:?} refers past the {n} points"
                )))
            }
        })
        .collect()
}

fn as_f64_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| error(format!("{what}: expected an (N, 3) array of numbers")))?;
    a.extract::<PyReadonlyArray2<'py, f64>>()
        .map_err(|_| error(format!("{what}: expected an (N, 3) array of numbers")))
}

fn check_shape(shape: &[usize], what: &str) -> PyResult<()> {
    if shape.len() != 2 || shape[1] != 3 {
        return Err(error(format!(
            "{what}: expected shape (N, 3), got {shape:?}"
        )));
    }
    Ok(())
}

/// Points out as an (N, 3) float32 array.
pub fn vec3_array<'py>(
    py: Python<'py>,
    v: impl ExactSizeIterator<Item = Vec3>,
) -> Bound<'py, PyArray2<f32>> {
    let n = v.len();
    let flat: Vec<f32> = v.flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((n, 3), flat)
        .expect("n rows of 3")
        .into_pyarray(py)
}

/// Rows of `K` numbers out as an (N, K) array.
pub fn rows_array<'py, T: numpy::Element, const K: usize>(
    py: Python<'py>,
    v: impl ExactSizeIterator<Item = [T; K]>,
) -> Bound<'py, PyArray2<T>> {
    let n = v.len();
    let flat: Vec<T> = v.flatten().collect();
    Array2::from_shape_vec((n, K), flat)
        .expect("n rows of K")
        .into_pyarray(py)
}

/// Numbers out as an (N,) array.
pub fn column<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    Array1::from_vec(v).into_pyarray(py)
}
