//! Approximation error of a splat set against the input points (paper §2.4).
//!
//! For every input point p_i, the splats J whose disc covers it are those
//! with p_i inside their bounding cylinder: u² + v² ≤ R_j² and |w| ≤ R_j in
//! the splat's frame. For each, ε_ij is the first-order distance of p_i from
//! the patch. Then
//! * δ_i = Σ_{j∈J} ε_ij θ(‖o_j − p_i‖), θ with the splat's h_j (eq. 3), and
//!   Φ = Σ_i δ_i (eq. 4);
//! * the geometric error at p_i is min_{j∈J} ε_ij (the patch that represents
//!   it); RMS and max of it over the covered points, also relative to the
//!   bounding-box diagonal;
//! * points with J empty are *uncovered*: holes in the representation.
use crate::grid::BoxGrid;
use crate::mesh_distance::MeshDistance;
use crate::mls::patch_distance;
use crate::neighbors::{Neighbor, NeighborIndex};
use crate::splat::SplatSet;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Error figures of a representation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorReport {
    /// RMS geometric error over covered points (model units).
    pub rms: f64,
    /// Maximum geometric error over covered points (model units).
    pub max: f64,
    /// Mean geometric error over covered points (model units).
    pub mean: f64,
    /// `rms` divided by the bounding-box diagonal.
    pub rms_rel: f64,
    /// `max` divided by the bounding-box diagonal.
    pub max_rel: f64,
    /// Input points covered by no splat.
    pub uncovered: usize,
    /// Φ of eq. (4).
    pub phi: f64,
    /// Bounding-box diagonal of the input.
    pub diagonal: f64,
}

/// The splats grouped by radius class (radii within a factor of two), one
/// index each: a point's query in a class uses that class's largest radius,
/// so one giant disc (a stray point's) costs its own class a wide query but
/// leaves every other point's queries tight: O(n log m) in all.
struct RadiusClasses {
    /// (query radius, splat ids, index over their origins)
    classes: Vec<(f32, Vec<u32>, NeighborIndex)>,
}

impl RadiusClasses {
    fn new(set: &SplatSet, ids: impl Iterator<Item = u32>) -> Self {
        let mut by: std::collections::BTreeMap<i32, Vec<u32>> = Default::default();
        for j in ids {
            let c = set.splats[j as usize]
                .radius
                .max(f32::MIN_POSITIVE)
                .log2()
                .floor() as i32;
            by.entry(c).or_default().push(j);
        }
        let classes = by
            .into_values()
            .map(|ids| {
                let rmax = ids
                    .iter()
                    .map(|&j| set.splats[j as usize].radius)
                    .fold(0.0f32, f32::max);
                let origins: Vec<Vec3> =
                    ids.iter().map(|&j| set.splats[j as usize].origin).collect();
                // a point in a disc's bounding cylinder (u² + v² ≤ R², |w| ≤ R)
                // lies within √2 R of its origin
                (
                    rmax * std::f32::consts::SQRT_2 * 1.0001,
                    ids,
                    NeighborIndex::new(&origins),
                )
            })
            .collect();
        Self { classes }
    }
}

/// The discs whose bounding cylinder may hold a point: a grid over the
/// boxes of their bounding spheres (a point in the cylinder u² + v² ≤ R²,
/// |w| ≤ R lies within √2 R of the origin), which answers with one cell,
/// and [`RadiusClasses`] for the discs too large for the grid. The bunny's
/// default fit, whole process, went from 0.45 to 0.33 s with it and the
/// mesh grid (medians of 7, interleaved with the classes-only build).
struct DiscIndex<'a> {
    set: &'a SplatSet,
    grid: BoxGrid,
    large: RadiusClasses,
}

impl<'a> DiscIndex<'a> {
    fn new(set: &'a SplatSet) -> Self {
        let box_of = |j: usize| {
            let s = &set.splats[j];
            let o = s.origin.as_dvec3();
            let r = s.radius as f64 * std::f64::consts::SQRT_2 * 1.0001;
            (o - r, o + r)
        };
        let grid = BoxGrid::new(set.len(), box_of, 1.0);
        let large = (0..set.len() as u32).filter(|&j| !grid.holds(&box_of(j as usize)));
        let large = RadiusClasses::new(set, large);
        Self { set, grid, large }
    }

    /// Calls `f(j, d²)` for the discs whose bounding sphere may hold p (a
    /// superset: the caller tests the cylinder), d² the squared distance
    /// from p to disc j's origin, until `f` returns true; whether it did.
    fn any_near(
        &self,
        p: Vec3,
        buf: &mut Vec<Neighbor>,
        mut f: impl FnMut(usize, f32) -> bool,
    ) -> bool {
        let splats = &self.set.splats;
        let in_grid = self.grid.at(p.as_dvec3()).iter().any(|&j| {
            let j = j as usize;
            f(j, (splats[j].origin - p).length_squared())
        });
        in_grid
            || self.large.classes.iter().any(|(rq, ids, index)| {
                index.within_into(p, *rq, buf);
                buf.iter()
                    .any(|nb| f(ids[nb.index as usize] as usize, nb.dist2))
            })
    }
}

/// Which of `points` lie in some splat's bounding cylinder (u² + v² ≤ R²,
/// |w| ≤ R: the coverage [`evaluate`] counts): [`points_on_patches`] at
/// any distance from the patch.
pub fn covered_points(points: &[Vec3], set: &SplatSet) -> Vec<bool> {
    points_on_patches(points, set, |_| f64::INFINITY)
}

/// Which of `points` lie on some splat's patch: in its bounding cylinder
/// (u² + v² ≤ R², |w| ≤ R) and within `tol(i)` of the patch there (the
/// distance [`evaluate`] takes). A disc's cylinder can hold a point its
/// patch passes far from (a larger disc's, beside a thin part): counted
/// covered, such a point is a hole the repair never fills.
pub fn points_on_patches(
    points: &[Vec3],
    set: &SplatSet,
    tol: impl Fn(usize) -> f64 + Sync,
) -> Vec<bool> {
    if set.is_empty() {
        return vec![false; points.len()];
    }
    let discs = DiscIndex::new(set);
    let frames: Vec<_> = set.splats.iter().map(|s| s.frame()).collect();
    let coeffs: Vec<[f64; 15]> = set.splats.iter().map(|s| s.coeffs_f64()).collect();
    points
        .par_iter()
        .enumerate()
        .map_init(Vec::<Neighbor>::new, |buf, (i, p)| {
            let (pd, t) = (p.as_dvec3(), tol(i));
            discs.any_near(*p, buf, |j, _| {
                set.splats[j]
                    .in_cylinder(&frames[j], pd)
                    .is_some_and(|l| patch_distance(set.degree, &coeffs[j], l) <= t)
            })
        })
        .collect()
}

/// Radii between `trimmed` and each disc's own in `set` that keep covered
/// every one of `points` that `set` covers: a point the trimmed discs leave
/// outside every cylinder goes back to the disc of `set` that holds it with
/// the least growth over its trimmed radius (to max(√(u² + v²), |w|) in
/// its frame, plus `margin(point)`, never past the disc's own radius); a
/// point no disc of `set` holds stays uncovered. The overhang trim shrinks
/// each disc alone; this keeps what only a trimmed part covered (at scan
/// rims, where the repair would otherwise add a disc for every few such
/// points).
pub fn keep_coverage(
    points: &[Vec3],
    set: &SplatSet,
    trimmed: &[f32],
    margin: impl Fn(usize) -> f32 + Sync,
) -> Vec<f32> {
    let mut out = trimmed.to_vec();
    if set.is_empty() {
        return out;
    }
    let mut small = set.clone();
    for (s, &r) in small.splats.iter_mut().zip(trimmed) {
        s.radius = r;
    }
    let kept = covered_points(points, &small);
    let discs = DiscIndex::new(set);
    let frames: Vec<_> = set.splats.iter().map(|s| s.frame()).collect();
    // the discs at their own radii that hold a point the trimmed ones do
    // not: none, and `set` did not cover it either
    let claims: Vec<(usize, f32)> = points
        .par_iter()
        .enumerate()
        .zip(&kept)
        .filter(|(_, k)| !**k)
        .map_init(Vec::<Neighbor>::new, |buf, ((i, p), _)| {
            let pd = p.as_dvec3();
            let mut best: Option<(usize, f32, f32)> = None;
            discs.any_near(*p, buf, |j, _| {
                if let Some(l) = set.splats[j].in_cylinder(&frames[j], pd) {
                    let need = l.x.hypot(l.y).max(l.z.abs()) as f32;
                    let grow = need - trimmed[j];
                    if best.is_none_or(|b| grow < b.2) {
                        best = Some((j, need, grow));
                    }
                }
                false
            });
            best.map(|(j, need, _)| (j, need * 1.000_001 + margin(i)))
        })
        .flatten()
        .collect();
    for (j, need) in claims {
        out[j] = out[j].max(need.min(set.splats[j].radius));
    }
    out
}

/// Per point: (squared error, error, uncovered, δ_i, error for the sum).
type PointError = (f64, f64, usize, f64, f64);

/// Measures `set` against `points`. The sums are taken in a fixed order
/// (fixed chunks, summed in sequence), so the figures are the same to the
/// last digit on every run and thread count.
pub fn evaluate(points: &[Vec3], set: &SplatSet) -> ErrorReport {
    let (lo, hi) = crate::cloud::bbox(points);
    let diagonal = (hi - lo).length() as f64;
    if set.is_empty() || points.is_empty() {
        return ErrorReport {
            uncovered: points.len(),
            diagonal,
            ..Default::default()
        };
    }
    let discs = DiscIndex::new(set);
    let frames: Vec<_> = set.splats.iter().map(|s| s.frame()).collect();
    let coeffs: Vec<[f64; 15]> = set.splats.iter().map(|s| s.coeffs_f64()).collect();
    let m = set.degree;
    let point_error = |buf: &mut Vec<Neighbor>, p: &Vec3| -> PointError {
        let pd = p.as_dvec3();
        let mut best = f64::INFINITY;
        let mut delta = 0.0;
        discs.any_near(*p, buf, |j, dist2| {
            let s = &set.splats[j];
            if let Some(l) = s.in_cylinder(&frames[j], pd) {
                let e = patch_distance(m, &coeffs[j], l);
                best = best.min(e);
                let h = s.h as f64;
                delta += e * (-(dist2 as f64) / (h * h)).exp();
            }
            false
        });
        if best.is_finite() {
            (best * best, best, 0, delta, best)
        } else {
            (0.0, 0.0, 1, 0.0, 0.0)
        }
    };
    let add =
        |a: PointError, b: PointError| (a.0 + b.0, a.1.max(b.1), a.2 + b.2, a.3 + b.3, a.4 + b.4);
    let chunks: Vec<PointError> = points
        .par_chunks(4096)
        .map_init(Vec::<Neighbor>::new, |buf, chunk| {
            chunk
                .iter()
                .map(|p| point_error(buf, p))
                .fold((0.0, 0.0, 0, 0.0, 0.0), add)
        })
        .collect();
    let (sum2, max, uncovered, phi, sum) = chunks.into_iter().fold((0.0, 0.0, 0, 0.0, 0.0), add);
    let covered = points.len() - uncovered;
    let rms = if covered > 0 {
        (sum2 / covered as f64).sqrt()
    } else {
        0.0
    };
    let rel = |x: f64| if diagonal > 0.0 { x / diagonal } else { 0.0 };
    ErrorReport {
        rms,
        max,
        mean: if covered > 0 {
            sum / covered as f64
        } else {
            0.0
        },
        rms_rel: rel(rms),
        max_rel: rel(max),
        uncovered,
        phi,
        diagonal,
    }
}

/// The other side of the error (issue 11): every patch sampled inside its
/// disc ([`surface_samples`], 4 rings of 16), each sample's distance to the
/// data — to the input mesh where it has faces, else to the nearest input
/// point — and, with [`ErrorReport`]'s side, the symmetric figures.
///
/// Two weightings: per sample (every disc 65 samples, whatever its size),
/// and per area (a sample weighs the part of its disc it stands for:
/// [`sample_area`]), as Metro (Cignoni et al. 1998) and MeshLab's
/// Hausdorff filter sample a surface uniformly per area. Per sample, a
/// disc a tenth of a spacing wide (the repair's last discs at a rim, a
/// trimmed tip) counts as much as one ten spacings wide; per area, a
/// hundredth as much, and the rims of every disc (where the patch is
/// farthest from its data) count by the area they cover rather than by
/// their 16 of 65 samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SurfaceError {
    /// Samples measured.
    pub samples: usize,
    /// Whether the distances are to the mesh (else to the points).
    pub to_mesh: bool,
    /// Mean, RMS, 99th percentile and maximum of the sample distances,
    /// relative to the diagonal.
    pub mean_rel: f64,
    /// RMS, relative.
    pub rms_rel: f64,
    /// 99th percentile, relative.
    pub p99_rel: f64,
    /// Maximum, relative.
    pub max_rel: f64,
    /// RMS per area ([`sample_area`]), relative.
    pub rms_area_rel: f64,
    /// 99th percentile per area: 1 % of the patches' area lies farther.
    pub p99_area_rel: f64,
    /// Symmetric Chamfer distance, relative: the mean of the two sides'
    /// mean distances (data → patches over the covered points, patches →
    /// data over the samples).
    pub chamfer_rel: f64,
    /// Hausdorff distance, relative: the larger of the two sides' maxima.
    pub hausdorff_rel: f64,
    /// The splat whose patch holds the farthest sample (its index in the
    /// set), and that sample: where to look first.
    pub max_at: Option<(usize, [f64; 3])>,
}

/// Measures the patches against the data: `points`, and `faces` over them
/// when the input is a mesh. `data_side` is [`evaluate`]'s report of the
/// same set, for the symmetric figures (its mean comes from its RMS's
/// companion, `mean`). The distance to a mesh is exact
/// ([`MeshDistance`]).
pub fn surface_error(
    points: &[Vec3],
    faces: &[[u32; 3]],
    set: &SplatSet,
    data_side: &ErrorReport,
) -> SurfaceError {
    surface_error_on(points, &MeshDistance::new(points, faces), set, data_side)
}

/// [`surface_error`] against a mesh already indexed (`mesh`, over
/// `points`; one without faces measures to the nearest point).
pub fn surface_error_on(
    points: &[Vec3],
    mesh: &MeshDistance,
    set: &SplatSet,
    data_side: &ErrorReport,
) -> SurfaceError {
    let diag = data_side.diagonal;
    if set.is_empty() || points.is_empty() || !(diag > 0.0) {
        return SurfaceError::default();
    }
    // distances per sample, as f32, without holding the samples (a sample
    // is 24 bytes, and 65 of them a splat were the fit's peak memory)
    let (rings, spokes) = (4, 16);
    let to_mesh = !mesh.is_empty();
    let index = (!to_mesh).then(|| NeighborIndex::new(points));
    let to_data = |buf: &mut Vec<Neighbor>, q: DVec3| -> f32 {
        match &index {
            Some(index) => index.nearest(q.as_vec3()).map_or(0.0, |nb| {
                (points[nb.index as usize].as_dvec3() - q).length() as f32
            }),
            None => mesh.distance(q, buf) as f32,
        }
    };
    // each thread's distances in one vector (as f32: a sample is 24 bytes,
    // and 65 of them a splat were the fit's peak memory; the figures below
    // do not depend on the order), and its farthest sample: (distance,
    // splat, sample), the lowest splat index among equals
    type Far = Option<(f32, usize, DVec3)>;
    let farther = |a: Far, b: Far| match (a, b) {
        (Some(x), Some(y)) if y.0 > x.0 || (y.0 == x.0 && y.1 < x.1) => b,
        (Some(_), _) => a,
        _ => b,
    };
    // (distance, area) per sample
    let chunks: Vec<(Vec<(f32, f32)>, Far)> = set
        .splats
        .par_iter()
        .enumerate()
        .fold(
            || (Vec::<Neighbor>::new(), Vec::<(f32, f32)>::new(), None),
            |(mut buf, mut out, mut far), (i, s)| {
                for (q, a) in splat_samples(s, set.degree, rings, spokes) {
                    let d = to_data(&mut buf, q);
                    far = farther(far, Some((d, i, q)));
                    out.push((d, a));
                }
                (buf, out, far)
            },
        )
        .map(|(_, out, far)| (out, far))
        .collect();
    let worst = chunks.iter().fold(None, |w, c| farther(w, c.1));
    let mut dist: Vec<(f32, f32)> = chunks.into_iter().flat_map(|(d, _)| d).collect();
    let n = dist.len();
    let mean = dist.iter().map(|d| d.0 as f64).sum::<f64>() / n as f64;
    let rms = (dist.iter().map(|d| (d.0 as f64).powi(2)).sum::<f64>() / n as f64).sqrt();
    let area: f64 = dist.iter().map(|d| d.1 as f64).sum();
    let rms_area = (dist
        .iter()
        .map(|d| (d.0 as f64).powi(2) * d.1 as f64)
        .sum::<f64>()
        / area.max(f64::MIN_POSITIVE))
    .sqrt();
    let max = dist.iter().map(|d| d.0).fold(0.0, f32::max) as f64;
    let p99_at = ((n as f64 * 0.99).ceil() as usize).clamp(1, n) - 1;
    let p99 = dist
        .select_nth_unstable_by(p99_at, |a, b| a.0.total_cmp(&b.0))
        .1
         .0 as f64;
    let p99_area = weighted_quantile(&mut dist, 0.99) as f64;
    SurfaceError {
        samples: n,
        to_mesh,
        mean_rel: mean / diag,
        rms_rel: rms / diag,
        p99_rel: p99 / diag,
        max_rel: max / diag,
        rms_area_rel: rms_area / diag,
        p99_area_rel: p99_area / diag,
        chamfer_rel: 0.5 * (data_side.mean / diag + mean / diag),
        hausdorff_rel: data_side.max.max(max) / diag,
        max_at: worst.map(|(_, i, at)| (i, at.to_array())),
    }
}

/// Points on every patch inside its disc: the centre, then `rings` rings
/// of `spokes` points at radii R·k/rings, those beyond a clip line left out
/// (the other side of the error: surface → data, where [`evaluate`]
/// measures data → surface).
pub fn surface_samples(set: &SplatSet, rings: usize, spokes: usize) -> Vec<glam::DVec3> {
    let mut out = Vec::with_capacity(set.len() * (1 + rings * spokes));
    for s in &set.splats {
        out.extend(splat_samples(s, set.degree, rings, spokes).map(|(q, _)| q));
    }
    out
}

/// [`surface_samples`] of one splat, each with [`sample_area`].
fn splat_samples(
    s: &crate::splat::Splat,
    degree: usize,
    rings: usize,
    spokes: usize,
) -> impl Iterator<Item = (glam::DVec3, f32)> + '_ {
    let r = s.radius as f64;
    let ring = crate::splat::ring_points(r, rings, spokes)
        .filter(move |&(_, u, v)| s.clip.keeps_unit(u / r, v / r))
        .map(move |(k, u, v)| {
            let a = sample_area(r, k, rings, spokes);
            (s.surface_point(degree, u, v), a as f32)
        });
    let centre = sample_area(r, 0, rings, spokes) as f32;
    std::iter::once((s.surface_point(degree, 0.0, 0.0), centre)).chain(ring)
}

/// The part of a disc of radius `r` (in the plane) that a sample of ring
/// `k` of [`crate::splat::ring_points`] stands for: the annulus halfway to
/// the rings on either side (the last one out to the rim), over the
/// ring's spokes; ring 0 is the centre, the disc out to half the first
/// ring. A whole disc's samples sum to π r².
pub fn sample_area(r: f64, k: usize, rings: usize, spokes: usize) -> f64 {
    let n = rings as f64;
    let (inner, outer) = (k as f64 - 0.5, (k as f64 + 0.5).min(n));
    let pi_r2 = std::f64::consts::PI * r * r;
    if k == 0 {
        return pi_r2 * 0.25 / (n * n);
    }
    pi_r2 * (outer * outer - inner * inner) / (n * n * spokes as f64)
}

/// The distance below which the fraction `q` of the weight of
/// `(distance, weight)` lies: the smallest distance whose own and
/// smaller distances' weights reach q of the total (a selection, O(n):
/// each step keeps the side where the quantile lies). Zero for no
/// samples; reorders `v`.
fn weighted_quantile(v: &mut [(f32, f32)], q: f64) -> f32 {
    let total: f64 = v.iter().map(|x| x.1 as f64).sum();
    let target = q * total;
    let (mut lo, mut hi, mut below) = (0, v.len(), 0.0);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        v[lo..hi].select_nth_unstable_by(mid - lo, |a, b| a.0.total_cmp(&b.0));
        let left: f64 = v[lo..mid].iter().map(|x| x.1 as f64).sum();
        if below + left >= target && mid > lo {
            hi = mid;
        } else if below + left + v[mid].1 as f64 >= target {
            return v[mid].0;
        } else {
            below += left + v[mid].1 as f64;
            lo = mid + 1;
        }
    }
    v.get(lo.min(v.len().saturating_sub(1)))
        .map_or(0.0, |x| x.0)
}

/// Per splat, the median radius of its 8 nearest splats (by origin); the
/// radius clamp and `max_radius_ratio` compare each disc with it.
pub fn neighbour_median_radius(splats: &[crate::splat::Splat]) -> Vec<f32> {
    let origins: Vec<Vec3> = splats.iter().map(|s| s.origin).collect();
    if origins.len() < 2 {
        return splats.iter().map(|s| s.radius).collect();
    }
    // one bulk grid query for every splat's row, not a tree query each
    let index = NeighborIndex::new(&origins);
    let k = 9.min(origins.len());
    let rows = crate::neighbors::all_knn(&origins, &index, k);
    (0..splats.len())
        .into_par_iter()
        .map(|i| {
            let mut r = [0.0f32; 9];
            let mut len = 0;
            for &j in &rows[i * k..(i + 1) * k] {
                if j != u32::MAX && j as usize != i {
                    r[len] = splats[j as usize].radius;
                    len += 1;
                }
            }
            let r = &mut r[..len];
            r.sort_by(f32::total_cmp);
            r.get(len / 2).copied().unwrap_or(splats[i].radius)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::splat::Splat;

    /// The weighted quantile against a sort: with equal weights it is the
    /// sample at ⌈q n⌉ (the per-sample p99's rank), and with weights the
    /// first distance, in order, whose cumulative weight reaches q.
    #[test]
    fn weighted_quantile_matches_a_sort() {
        let mut rng = crate::synth::SplitMix::new(7);
        for n in [1usize, 2, 3, 10, 101, 1000] {
            let v: Vec<(f32, f32)> = (0..n)
                .map(|_| (rng.next_f64() as f32, 0.1 + rng.next_f64() as f32))
                .collect();
            for q in [0.0, 0.5, 0.99, 1.0] {
                let mut equal: Vec<(f32, f32)> = v.iter().map(|x| (x.0, 1.0)).collect();
                let mut sorted = equal.clone();
                sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
                let rank = ((n as f64 * q).ceil() as usize).clamp(1, n) - 1;
                assert_eq!(
                    weighted_quantile(&mut equal, q),
                    sorted[rank].0,
                    "n {n} q {q}"
                );
                let mut sorted = v.clone();
                sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
                let total: f64 = v.iter().map(|x| x.1 as f64).sum();
                let mut acc = 0.0;
                let want = sorted
                    .iter()
                    .find(|x| {
                        acc += x.1 as f64;
                        acc >= q * total
                    })
                    .map_or(sorted[n - 1].0, |x| x.0);
                assert_eq!(weighted_quantile(&mut v.clone(), q), want, "n {n} q {q}");
            }
        }
    }

    /// A planar disc (h = R) at `origin` facing `n`.
    fn flat_disc(origin: Vec3, n: glam::DVec3, radius: f32) -> Splat {
        Splat {
            origin,
            normal: n.as_vec3(),
            u: n.any_orthonormal_vector().as_vec3(),
            radius,
            h: radius,
            coeffs: [0.0; 15],
            color: [0; 3],
            clip: crate::Clip::NONE,
        }
    }

    /// The grid and the radius classes find every disc whose cylinder holds
    /// a point: small discs of many sizes, tilted, and two giant ones (the
    /// grid leaves those to the classes), against the brute-force test.
    #[test]
    fn covered_points_is_the_brute_force_cylinder_test() {
        let mut rng = crate::testing::Rng::new(3);
        let mut splats = Vec::new();
        for k in 0..600 {
            let n = glam::DVec3::new(rng.sym(), rng.sym(), rng.sym() + 2.0).normalize();
            let radius = if k < 2 {
                3.0
            } else {
                0.01 + 0.05 * rng.next_f64() as f32
            };
            let o = Vec3::new(rng.sym() as f32, rng.sym() as f32, 0.1 * rng.sym() as f32);
            splats.push(flat_disc(o, n, radius));
        }
        let set = SplatSet {
            degree: 1,
            splats,
            ..Default::default()
        };
        let points: Vec<Vec3> = (0..5000)
            .map(|k| {
                let spread = if k % 2 == 0 { 1.1 } else { 4.0 };
                Vec3::new(
                    (spread * rng.sym()) as f32,
                    (spread * rng.sym()) as f32,
                    (0.3 * spread * rng.sym()) as f32,
                )
            })
            .collect();
        assert_eq!(DiscIndex::new(&set).large.classes.len(), 1, "the giants");
        let got = covered_points(&points, &set);
        let frames: Vec<_> = set.splats.iter().map(|s| s.frame()).collect();
        for (p, got) in points.iter().zip(&got) {
            let brute = set
                .splats
                .iter()
                .zip(&frames)
                .any(|(s, f)| s.cylinder_holds(f, p.as_dvec3()));
            assert_eq!(*got, brute, "{p}");
        }
        assert!(got.iter().filter(|c| **c).count() > 1000);
        assert!(got.iter().any(|c| !*c));
    }

    /// On a patch is stricter than in a cylinder: a point a large disc's
    /// cylinder holds 0.3 above its plane is covered but on no patch at a
    /// tolerance of 0.1, until a small disc whose plane passes 0.05 from it
    /// joins; one 0.05 off the large plane is on it; one outside every
    /// cylinder is on none.
    #[test]
    fn points_on_patches_asks_for_a_patch_near_the_point() {
        let large = flat_disc(Vec3::ZERO, glam::DVec3::Z, 1.0);
        let small = flat_disc(Vec3::new(0.5, 0.0, 0.25), glam::DVec3::Z, 0.2);
        let points = [
            Vec3::new(0.5, 0.0, 0.3),
            Vec3::new(-0.5, 0.2, 0.05),
            Vec3::new(3.0, 0.0, 0.0),
        ];
        let set = |splats: Vec<Splat>| SplatSet {
            degree: 1,
            splats,
            ..Default::default()
        };
        let alone = set(vec![large]);
        assert_eq!(covered_points(&points, &alone), [true, true, false]);
        assert_eq!(
            points_on_patches(&points, &alone, |_| 0.1),
            [false, true, false]
        );
        assert_eq!(
            points_on_patches(&points, &alone, |_| 0.35),
            [true, true, false],
            "a looser tolerance takes it"
        );
        assert_eq!(
            points_on_patches(&points, &set(vec![large, small]), |_| 0.1),
            [true, true, false]
        );
    }

    /// Trimmed discs get back only what keeps every point covered that they
    /// covered before: each radius between the trimmed one and its own,
    /// every point covered before covered after, some discs grown and some
    /// not, and a disc with no point near it stays trimmed.
    #[test]
    fn keep_coverage_keeps_every_point_and_no_more() {
        let mut rng = crate::testing::Rng::new(11);
        let disc = |rng: &mut crate::testing::Rng| {
            let n = glam::DVec3::new(0.2 * rng.sym(), 0.2 * rng.sym(), 1.0).normalize();
            let radius = 0.05 + 0.1 * rng.next_f64() as f32;
            let o = Vec3::new(rng.sym() as f32, rng.sym() as f32, 0.02 * rng.sym() as f32);
            flat_disc(o, n, radius)
        };
        let before = SplatSet {
            degree: 1,
            splats: (0..300).map(|_| disc(&mut rng)).collect(),
            ..Default::default()
        };
        let points: Vec<Vec3> = (0..4000)
            .map(|_| {
                Vec3::new(
                    1.1 * rng.sym() as f32,
                    1.1 * rng.sym() as f32,
                    0.03 * rng.sym() as f32,
                )
            })
            .collect();
        // one far disc with no point near it: shrunk, it must stay so
        let mut before = before;
        let mut far = disc(&mut rng);
        far.origin = Vec3::new(9.0, 9.0, 0.0);
        before.splats.push(far);
        let trimmed: Vec<f32> = before
            .splats
            .iter()
            .map(|s| s.radius * (0.3 + 0.5 * rng.next_f64() as f32))
            .collect();
        let radii = keep_coverage(&points, &before, &trimmed, |_| 0.0);
        let with = |radii: &[f32]| {
            let mut set = before.clone();
            for (s, &r) in set.splats.iter_mut().zip(radii) {
                s.radius = r;
            }
            covered_points(&points, &set)
        };
        let held = covered_points(&points, &before);
        let covered = with(&radii);
        assert!(held.iter().zip(&covered).all(|(h, c)| !h || *c));
        let mut grown = 0;
        for ((r, t), b) in radii.iter().zip(&trimmed).zip(&before.splats) {
            assert!(*r >= *t && *r <= b.radius, "{r}");
            grown += (*r > *t) as usize;
        }
        assert!(
            grown > 0 && grown < before.len(),
            "{grown} of {}",
            before.len()
        );
        assert_eq!(radii.last(), trimmed.last());
        // the trim alone lost points that the regrowth gave back
        let lost = with(&trimmed);
        assert!(held.iter().zip(&lost).any(|(h, l)| *h && !*l));
    }
}
