//! The typed results of `asplat eval`, as stored in `models/NAME.json` and
//! `results.json` (serde). Figures that can be non-finite (PSNR of two
//! identical pictures) are written as JSON null and read back as NaN.
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::Value;

/// A number that JSON may hold as null (non-finite when written).
fn lenient<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`lenient`] for every number of a list.
fn lenient_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|x| x.unwrap_or(f64::NAN))
        .collect())
}

/// One fitted representation of a model, measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepRow {
    /// "quadric s=1", …
    pub label: String,
    /// "holefree", "lop" or "count".
    pub kind: String,
    /// s, the LOP share in %, or the count.
    pub param: f64,
    /// Polynomial degree.
    pub degree: usize,
    /// Splats.
    pub splats: usize,
    /// Splats as a share of the points, %.
    pub percent: f64,
    /// Seconds of the fit.
    pub fit_seconds: f64,
    /// Bytes of the splat file.
    pub file_bytes: u64,
    /// RMS error relative to the diagonal.
    #[serde(deserialize_with = "lenient")]
    pub rms_error_rel: f64,
    /// Max error relative to the diagonal.
    #[serde(deserialize_with = "lenient")]
    pub max_error_rel: f64,
    /// Input points no disc covers.
    pub uncovered_points: usize,
    /// The patches' side: 99th percentile of the samples' distance to the
    /// mesh, relative to the diagonal (absent in older reports).
    #[serde(default)]
    pub surface_p99_error_rel: f64,
    /// The patches' side, per area (`metrics::sample_area`): 99th
    /// percentile, relative (absent in older reports).
    #[serde(default)]
    pub surface_p99_area_rel: f64,
    /// The patches' side: maximum, relative.
    #[serde(default)]
    pub surface_max_error_rel: f64,
    /// Symmetric Hausdorff distance, relative.
    #[serde(default)]
    pub hausdorff_rel: f64,
    /// Φ (eq. 3–4).
    #[serde(deserialize_with = "lenient")]
    pub phi: f64,
    /// CPU ms per frame, median of the views.
    #[serde(deserialize_with = "lenient")]
    pub cpu_ms: f64,
    /// CPU ms per frame per view.
    #[serde(deserialize_with = "lenient_vec")]
    pub cpu_ms_views: Vec<f64>,
    /// GPU ms per frame, median of the views (a GPU used only).
    pub gpu_ms: Option<f64>,
    /// Mean PSNR over the views, dB.
    #[serde(deserialize_with = "lenient")]
    pub psnr: f64,
    /// Mean SSIM over the views.
    #[serde(deserialize_with = "lenient")]
    pub ssim: f64,
    /// Mean hole fraction over the views.
    #[serde(deserialize_with = "lenient")]
    pub hole_fraction: f64,
    /// PSNR per view, dB.
    #[serde(deserialize_with = "lenient_vec")]
    pub psnr_views: Vec<f64>,
    /// Bytes of the same splats as the compact file (`.asz`).
    #[serde(default)]
    pub compact_bytes: u64,
    /// PSNR per view of the compact file (decoded), dB.
    #[serde(default, deserialize_with = "lenient_vec")]
    pub compact_psnr_views: Vec<f64>,
    /// The input mesh decimated to `file_bytes` (meshed models only):
    /// its bytes and PSNR per view.
    #[serde(default)]
    pub mesh_at_file: Option<MeshRow>,
    /// The input mesh decimated to `compact_bytes`.
    #[serde(default)]
    pub mesh_at_compact: Option<MeshRow>,
    /// The input mesh decimated and coded by Draco within `compact_bytes`
    /// (where Draco is installed).
    #[serde(default)]
    pub draco_at_compact: Option<MeshRow>,
}

/// The input mesh decimated to a representation's bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshRow {
    /// Its bytes (12 per vertex + 13 per triangle).
    pub bytes: u64,
    /// Its triangles.
    pub triangles: usize,
    /// PSNR per view against the reference, dB.
    #[serde(deserialize_with = "lenient_vec")]
    pub psnr_views: Vec<f64>,
}

/// The worst of a row of per-view PSNRs (NaN when empty).
pub fn worst(v: &[f64]) -> f64 {
    v.iter().copied().reduce(f64::min).unwrap_or(f64::NAN)
}

/// Frame time of one representation at one picture size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResolutionRow {
    /// The representation's label.
    pub label: String,
    /// Square picture size.
    pub size: u32,
    /// CPU ms per frame.
    #[serde(deserialize_with = "lenient")]
    pub ms: f64,
}

/// Everything measured on one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelResult {
    /// Model name (file stem, made unique).
    pub name: String,
    /// The file.
    pub file: String,
    /// Input points.
    pub points: usize,
    /// Input faces.
    pub faces: usize,
    /// Points dropped for non-finite coordinates.
    pub dropped_points: usize,
    /// What the pictures were compared with.
    pub reference: String,
    /// Bounding-box diagonal of the input.
    pub bbox_diagonal: f64,
    /// Every representation.
    pub representations: Vec<RepRow>,
    /// Frame time against resolution.
    pub resolution: Vec<ResolutionRow>,
    /// The picture grids written (kind, file, and what each shows).
    pub grids: Vec<Value>,
    /// Bytes of Draco's coding of the input's points (clouds without
    /// faces, where Draco is installed).
    #[serde(default)]
    pub draco_points_bytes: Option<u64>,
    /// Plan, file and program this was measured with (results are kept
    /// while it matches).
    #[serde(default)]
    pub fingerprint: Value,
}

impl ModelResult {
    /// The representation of `kind`, `degree` and `param`, if measured.
    pub fn find(&self, kind: &str, degree: usize, param: f64) -> Option<&RepRow> {
        self.representations
            .iter()
            .find(|r| r.kind == kind && r.degree == degree && (r.param - param).abs() < 1e-9)
    }
}

/// The whole report's data (`results.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The plan (see `Plan::to_json`).
    pub plan: Value,
    /// The GPU the GPU timings used, if any.
    pub gpu_adapter: Option<String>,
    /// Worker threads of the CPU renderer.
    pub threads: usize,
    /// Every model.
    pub models: Vec<ModelResult>,
}
