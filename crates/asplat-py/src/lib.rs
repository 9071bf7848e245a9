//! # asplat-py: the Python package `asplat`
//!
//! PyO3 bindings over the same library calls the CLI makes, with numpy
//! arrays in and out:
//!
//! | Python | module | Rust |
//! |---|---|---|
//! | `read(path)` → `Cloud` | [`cloud`] | `asplat_io::read_cloud` |
//! | `fit(points, …)` → `SplatSet` | [`splats`] | `asplat_core::fit_cloud` |
//! | `load(path)`, `SplatSet.save`, `SplatSet.export` | [`splats`] | `asplat_io` |
//! | `render(splats, …)` → `(H, W, 3) uint8`, `compare(a, b)` | [`render`] | `asplat_render` (CPU) |
//!
//! Every call that works releases the GIL. Errors become
//! `asplat.AsplatError` with the CLI's one-line message (the file and what
//! is wrong). Arrays are copied once on the way in (into the library's own
//! layout) and once on the way out.
use pyo3::prelude::*;

mod arrays;
mod cloud;
mod render;
mod splats;

pyo3::create_exception!(
    asplat,
    AsplatError,
    pyo3::exceptions::PyException,
    "An asplat error; the message names the file (where there is one) and what is wrong, as the command line's does."
);

/// `AsplatError` with `e`'s message (its whole chain of causes).
pub(crate) fn error(e: impl std::fmt::Display) -> PyErr {
    AsplatError::new_err(e.to_string())
}

/// The extension module `asplat._asplat`; the package `asplat` re-exports
/// it.
#[pymodule]
fn _asplat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AsplatError", m.py().get_type::<AsplatError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<cloud::Cloud>()?;
    m.add_class::<splats::SplatSet>()?;
    m.add_function(wrap_pyfunction!(cloud::read, m)?)?;
    m.add_function(wrap_pyfunction!(splats::fit, m)?)?;
    m.add_function(wrap_pyfunction!(splats::load, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::compare, m)?)?;
    Ok(())
}
