//! `asplat.render` (the CPU ray tracer, SPEC §5) and `asplat.compare`.
use crate::cloud::Cloud;
use crate::error;
use crate::splats::SplatSet;
use asplat_render::{Camera, Image, RenderConfig, SplatRenderer, UpAxis, View};
use glam::Vec3;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Renders `splats` on the CPU into an (height, width, 3) uint8 array,
/// with the camera `asplat render` puts there: orbiting the box `frame`
/// (a `Cloud`, a `SplatSet` or a (2, 3) array of its corners; default the
/// box the splats were fitted to) at `azimuth` and `elevation` degrees,
/// `fov` degrees of vertical field, `distance` in bounding radii (None:
/// fit the box's sphere), `up` one of x, y, z, -y. `blend=False` draws the
/// nearest splat only; `cull=False` draws back faces too.
#[pyfunction]
#[pyo3(signature = (splats, width = 512, height = 512, azimuth = 0.0, elevation = 15.0, *, fov = 30.0, distance = None, up = "y", frame = None, blend = true, cull = true))]
pub fn render<'py>(
    py: Python<'py>,
    splats: &SplatSet,
    width: u32,
    height: u32,
    azimuth: f32,
    elevation: f32,
    fov: f32,
    distance: Option<f32>,
    up: &str,
    frame: Option<&Bound<'py, PyAny>>,
    blend: bool,
    cull: bool,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    if width == 0 || height == 0 || width > 16384 || height > 16384 {
        return Err(error("width and height must be 1 to 16384"));
    }
    if !(fov > 1.0 && fov < 179.0) {
        return Err(error("fov must be between 1 and 179 degrees"));
    }
    let up =
        UpAxis::parse(up).ok_or_else(|| error(format!("up '{up}': expected x, y, z or -y")))?;
    let (lo, hi) = match frame {
        None => splats.inner.frame_bbox(),
        Some(f) => frame_box(f)?,
    };
    let view = View {
        azimuth,
        elevation,
        fov,
        distance,
        up,
    };
    let cam = Camera::framing(lo, hi, &view, width, height);
    let cfg = RenderConfig {
        blend,
        cull_back: cull,
        ..RenderConfig::default()
    };
    let set = &splats.inner;
    let img = py.detach(|| {
        let mut img = Image::default();
        SplatRenderer::new(set).render(&cam, &cfg, &mut img);
        img
    });
    Ok(
        Array3::from_shape_vec((height as usize, width as usize, 3), img.rgb)
            .expect("h × w × 3 bytes")
            .into_pyarray(py),
    )
}

fn frame_box(f: &Bound<'_, PyAny>) -> PyResult<(Vec3, Vec3)> {
    if let Ok(c) = f.cast::<Cloud>() {
        return Ok(c.get().inner.bbox());
    }
    if let Ok(s) = f.cast::<SplatSet>() {
        return Ok(s.get().inner.frame_bbox());
    }
    let v = crate::arrays::vec3s(f, "frame")?;
    match v[..] {
        [lo, hi] if lo.cmple(hi).all() => Ok((lo, hi)),
        _ => Err(error(
            "frame: expected a Cloud, a SplatSet or the box's two corners [[x0, y0, z0], [x1, y1, z1]]",
        )),
    }
}

/// Compares two (H, W, 3) uint8 images, `a` the reference, as `asplat
/// compare` does: a dict with `psnr` (dB), `ssim`, `hole_fraction` (b's
/// background where a has surface, as a share of a's surface),
/// `excess_fraction` (b's surface where a has background, on the same
/// scale), `silhouette_share` (the share of the squared error on pixels
/// where exactly one of the two is background) and `reference_pixels`.
#[pyfunction]
pub fn compare<'py>(
    py: Python<'py>,
    a: PyReadonlyArray3<'py, u8>,
    b: PyReadonlyArray3<'py, u8>,
) -> PyResult<Bound<'py, PyDict>> {
    let (sa, sb) = (a.shape().to_vec(), b.shape().to_vec());
    if sa != sb || sa[2] != 3 {
        return Err(error(format!(
            "compare: images must be (H, W, 3) of one size, got {sa:?} and {sb:?}"
        )));
    }
    // read in place when C-contiguous (what render returns), else copied
    fn bytes<'a>(x: &'a PyReadonlyArray3<'_, u8>) -> std::borrow::Cow<'a, [u8]> {
        match x.as_slice() {
            Ok(s) => s.into(),
            Err(_) => x.as_array().iter().copied().collect::<Vec<u8>>().into(),
        }
    }
    let (ba, bb) = (bytes(&a), bytes(&b));
    let c = py
        .detach(|| asplat_render::compare::compare(&ba, &bb, sa[1], sa[0]))
        .map_err(error)?;
    let d = PyDict::new(py);
    d.set_item("psnr", c.psnr)?;
    d.set_item("ssim", c.ssim)?;
    d.set_item("hole_fraction", c.hole_fraction)?;
    d.set_item("excess_fraction", c.excess_fraction)?;
    d.set_item("silhouette_share", c.silhouette_share)?;
    d.set_item("reference_pixels", c.reference_pixels)?;
    Ok(d)
}
