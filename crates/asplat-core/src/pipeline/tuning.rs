//! The fit's tuning constants, each with its rule; `docs/method.md` says why each stage
//! is there and what it measured.

/// A point of a disc's patch farther than this many local spacings (the
/// mean nearest-neighbour distance around the nearest input point), plus
/// three times the noise level, from every input point stands past the
/// data (issue 11, "no overhang": an open boundary, a thin tip). On a
/// surface sampled at spacing d a patch point lies within about 0.7 d of
/// a sample, so 1.5 spacings leaves the patch room to bridge between
/// samples and still catches a disc reaching past the last sample row.
pub const OVERHANG_SPACINGS: f64 = 1.5;

/// On a mesh the ring trim measures a patch point's distance to the
/// surface itself (exact, [`crate::mesh_distance::MeshDistance`]), and a
/// point farther than this many local spacings (plus 3σ) stands past it:
/// past an open edge, beyond a thin tip, or bulging off a coarse mesh's
/// facets. The nearest-vertex test of [`OVERHANG_SPACINGS`] lets a patch
/// stand a spacing or more off a coarse mesh (its vertices are that far
/// apart). Chosen on the default fit's worst of three views over the six
/// shared meshes (session 21, one seed; bunny, horse, igea, dragon_res3,
/// armadillo, angel): 0.25 spacing +0.68 dB on average, 0.5 +0.87, 0.75
/// +0.98 (+0.94, +1.41, +0.45, +1.73, +0.70, +0.63; splats −4 to +2.4 %),
/// 1.0 +0.78.
pub const MESH_OVERHANG_SPACINGS: f64 = 0.75;

/// After the surface trim ([`MESH_OVERHANG_SPACINGS`]) the repair counts
/// a point covered only where a patch whose cylinder holds it passes
/// within this many local spacings (plus 3σ) of it
/// ([`crate::metrics::points_on_patches`]); the cylinder alone let a
/// trimmed thin part's points stay "covered" by a larger disc whose patch
/// passes far off (the angel's data side: max 0.31 → 3.81 % of the
/// diagonal with the trim). Twice the ring trim's vertex test
/// ([`OVERHANG_SPACINGS`]). Measured on the default fit (session 22; the
/// six shared meshes' worst of three views, summed, and the largest of the
/// two-sided maxima): 0.75 spacing 212.9 dB, 1.5 213.9, 2.5 214.8, 3
/// 214.1, 6 214.2 (where the angel is already fixed) and ∞ (the cylinder)
/// 214.2 with the angel's data side at 3.81 %; armadillo's patch side max
/// 0.96, 0.81, 0.40 % at 1.5, 2.5 and 3.
pub const ON_PATCH_SPACINGS: f64 = 3.0;

/// At an open boundary (the disc's data off centre by more than
/// [`INSET_CENTROID`] of its radius) a disc's edge stands at most this
/// many local spacings past the farthest of its data in that direction
/// (about half the gap to the next sample row, which no sample of the
/// data would have there). The disc is moved inward and narrowed to reach
/// it, its inner edge kept (see `Fit::inset`).
pub const INSET_MARGIN: f64 = 0.5;

/// A disc's data whose tangential centroid lies off its centre by more
/// than this fraction of its radius mark an open boundary to inset at
/// (`Fit::inset`; a half disc's centroid: 0.42). Lower than
/// [`INTERIOR_CENTROID`] (0.15), the support's test: at 0.15 only a disc
/// reaching 0.45 R past a straight rim is seen, at 0.05 one reaching 0.2 R.
pub const INSET_CENTROID: f64 = 0.05;

/// The hole-free selection insets its discs at open boundaries (and the
/// global pass may then drop the discs that touched) only at s at least
/// this; below it the discs get the ring trim alone, as the error-bound
/// selection's do. The small discs of s < 1 overlap by about one spacing
/// and hold few points: their centroid strays off centre in a sparse
/// interior as at an edge, and an inset or the pass after it leaves gaps
/// between points that the repair, which covers points, does not see.
/// Measured with `asplat eval` (six models, degrees 1–4, worst of three
/// views, at equal bytes against the fit before the inset): up to 3.3 dB
/// lost at s = 0.5 (angel), 2.6 dB at s = 0.25 (armadillo), 0.8 dB at
/// s = 0.75 (horse), while at s ≥ 1 the fit with the inset gained (horse
/// +2.3 dB). With the gate no cell of that grid is more than 0.3 dB below
/// the fit before the inset (754e155), in the mean or the worst view.
pub const OVERHANG_MIN_QUALITY: f64 = 1.0;

/// Where the overhang trim keeps the coverage (a scan's hole-free discs at
/// s ≥ [`OVERHANG_MIN_QUALITY`]; see `stages::Fit::trim_kept`), a disc
/// grown back for a point that only its trimmed part held reaches this
/// many of the point's local spacings past it, so that it overlaps the
/// discs beyond as the selection's own do (R = s·h plus a spacing) and
/// the surface closes between the points, not only at them. Measured with
/// the coverage kept at every s (`asplat eval --quick`, worst of three
/// views, against the trim alone with its repair): at 0 spacings the
/// angel's quadrics at s = 0.5 fell 6.2 dB (holes between the points), at
/// 1 spacing 2.5 dB, at 2 0.9 dB, at 3 0.6 dB; autzen kept 8.8, 8.5 and
/// 8.4 % of its points at 1, 2 and 3, the simulated blob's max distance to
/// the truth was 2.1σ, 2.5σ and 2.5σ and its views' PSNR best at 2.
pub const KEEP_MARGIN: f64 = 2.0;

/// On a scan, a disc the hole repair adds is sized to the points it is
/// added for: it reaches each point that no other disc covers, plus this
/// many of the point's local spacings, and is never narrower than that
/// (see `stages::Fit::fit_to_claims`). The repair's points lie at rims,
/// where the first discs were trimmed and inset, a few to a disc; at its
/// full hole-free radius (the simulated blob's worst: 8.6 spacings, for
/// two points) the disc stood past the scan's edge again and its patch
/// bent away from the truth there. Measured with `asplat bench --only
/// synth-truth` against the ring trim with [`KEEP_MARGIN`] (before): blob
/// max 2.49σ → 1.90σ (at 1.5, 1 and 0.5 spacings: 2.30, 2.08 and 1.90σ),
/// every view 0.1–0.7 dB up (sphere 35.7 / 34.8 / 28.0 → 36.4 / 35.0 /
/// 28.4, blob 33.7 / 29.1 / 23.8 → 33.8 / 29.4 / 24.2); autzen 8731 →
/// 8739 splats, the mug 11001 → 11004, none uncovered. Not on a mesh's
/// vertices (keep off, as for the ring trim): there the angel's worst view
/// fell 2.2 dB (holes between its vertices that the points' coverage does
/// not see).
pub const REPAIR_MARGIN: f64 = 0.5;

/// Discs narrower than this many local spacings are not inset: a few
/// samples cannot tell an open boundary from the irregular sampling of an
/// interior (their centroid strays off centre either way), and such a
/// disc stands at most its radius past its data.
pub const INSET_MIN_SPACINGS: f64 = 2.0;

/// The hole-free selection's global pass removes a disc when every point
/// on its patch stays on the patches of this many other discs (and every
/// point it covers stays covered). One other disc is the set-cover bound
/// (Wu & Kobbelt 2004) and leaves gaps between the points that blending
/// cannot close: it took the igea's worst view from 41.65 to 37.27 dB.
/// With two (over the discs the trim, inset and repair touched), the
/// shared models' worst views moved by −0.02 to +0.03 dB with 0.3–8 %
/// fewer splats, autzen's 16 % fewer (`scripts/psnr-vs-mesh.sh`).
pub const PRUNE_OTHERS: u32 = 2;

/// Rounds of the hole repair after the trim and the clamp: every round but
/// the last insets its discs at open boundaries; the last fills what is
/// left, clamped only. On the simulated scans and the shared models the
/// uncovered points fall about threefold a round.
pub const REPAIR_ROUNDS: usize = 5;

/// Rings (at R·k/6) and spokes of the samples that look for overhang.
pub const OVERHANG_RINGS: usize = 6;
/// See [`OVERHANG_RINGS`].
pub const OVERHANG_SPOKES: usize = 16;

/// Default neighbourhood size of a splat's fit.
///
/// k fixes h (the mean projected distance of the k neighbours), and h fixes
/// how many input points one splat stands for: with R = s·h the hole-free
/// selection keeps about 3.5/k–4.5/k of the points at s = 1 on any model,
/// whatever its resolution or units (measured: 19 % at k = 16, 12 % at 32,
/// 6.3 % at 64, 4.3 % at 100 on the bunny, the same within a few tenths on
/// the other models). The paper reports 2.7–6.1 % kept at s = 1, i.e. one
/// splat for 16–37 input points; k = 100 is that operating point. Use a
/// smaller k (or s < 1) for more, smaller, more local splats.
pub const DEFAULT_K: usize = 100;

/// Largest weighted RMS residual of a splat's fit, as a fraction of its h,
/// before its neighbourhood is halved (see the pipeline's splat fit).
pub const ADAPT_RESIDUAL: f64 = 0.05;

/// A residual below this multiple of the cloud's noise level is noise, not
/// detail: the support is not halved for it (see [`stages::Fit`]'s noise
/// estimate). 2σ: the residual of a fit that follows the surface exactly
/// is about σ, so halving the support for anything under 2σ would chase
/// noise.
pub const NOISE_RESIDUAL: f64 = 2.0;

/// Adaptive support: a halving that takes less than this fraction off the
/// residual, from a residual within [`NOISE_RESIDUAL`] times the local
/// noise, met noise, not detail, and the support above is kept (see
/// `stages::Fit::noise_like`). Detail the support resolves leaves a
/// residual falling as h² or faster, half or less per halving; scatter
/// leaves about the same. Measured on the real scans: splats 12.8 → 11.0 %
/// (autzen_trim.las) and 9.9 → 5.5 % (the PCD mug scene), the six clean
/// models within 0.3 dB (README).
pub const HALVING_GAIN: f64 = 0.8;

/// Scatter (issue 10: foliage, a stereo camera's grain): a point of a
/// point cloud whose local noise (the median quadric residual over its
/// neighbour row) exceeds this fraction of its local spacing, and whose
/// neighbours' normals agree with its own by less than
/// [`SCATTER_COHERENCE`] (mean |n_i · n_j| over the row; a surface, noisy
/// or a thin sheet's two sides, stays near 1, random directions give ½),
/// has no normal to speak of: the hole-free discard test waives its normal
/// condition there ([`crate::select::Represents::test`] with a zero
/// normal), so a patch through a tree discards the scatter it passes
/// within τ of instead of leaving each point with a disc of its own; so
/// does the global pass's test of which points lie on a patch.
/// Not on a mesh's vertices (a surface by construction). Measured:
/// autzen_trim.las 8.50 → 7.94 % splats (7.97 with the discard test
/// alone), the PCD mug scene 5.27 → 5.26 %,
/// the simulated scans (σ = 0.5 spacing: noise, not scatter) 14 of 60 k
/// points affected; waiving it on the noise alone (0.5 spacing) touched
/// 8 k of those 60 k.
pub const SCATTER_NOISE: f64 = 0.5;

/// See [`SCATTER_NOISE`].
pub const SCATTER_COHERENCE: f64 = 0.7;

/// A neighbourhood is interior when its tangential centroid lies within
/// this fraction of its radius of the point (an open edge's half disc:
/// 0.42); only interior splats keep the support above for noise.
pub const INTERIOR_CENTROID: f64 = 0.15;

/// In the error-bound selection the adaptive support never halves below
/// this many neighbours per coefficient of the polynomial (nor below
/// k_normal): a quartic's 15 coefficients over 16 neighbours nearly
/// interpolate them and swing past them, and a disc that fails its
/// tolerance there falls back to the smallest one anyway. `--error 0.001`
/// with the floor at k_normal alone: bunny 4,510 splats at 34.43 dB
/// (worst of three views, compact file), horse 2,323 at 33.83; with this
/// floor 3,104 at 35.22 and 2,022 at 34.38. The other selections keep
/// k_normal: there the floor cost every shared model 0.2–3.4 dB at s = 1.
pub const SUPPORT_PER_COEFF: usize = 3;

/// Default neighbourhood size of the per-point normals (as PCL, CGAL and
/// Open3D use for normal estimation).
pub const DEFAULT_K_NORMAL: usize = 16;

/// Default polynomial degree: quartics. At equal bytes they beat quadrics
/// on every shared mesh model (`fit --bytes 170000`, worst of three views:
/// bunny 36.0 against 33.6 dB, horse 32.3 / 30.6, igea 35.9 / 34.1,
/// armadillo 30.3 / 24.8, angel 36.2 / 35.8, dragon 24.5 / 24.4): a quartic
/// patch follows a larger piece of surface, so fewer, larger splats carry
/// the same detail. They cost more to ray-trace (the CPU renderer: about
/// 9× a quadric set's time on the bunny at 1024²); `--degree 2` is the
/// fast choice.
pub const DEFAULT_DEGREE: usize = 4;
