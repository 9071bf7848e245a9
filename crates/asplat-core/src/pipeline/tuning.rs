//! The fit's tuning constants, each with its rule; `docs/method.md` says why each stage
//! is there and what it measured.

/// A patch point farther than this many local spacings (plus 3σ) from every
/// input point stands past the data (the ring trim, the clip lines): a
/// patch point lies within about 0.7 spacing of a sample, so 1.5 leaves
/// room to bridge between samples (`docs/method.md`, *Trim*).
pub const OVERHANG_SPACINGS: f64 = 1.5;

/// On a mesh, a patch point farther than this many local spacings (plus
/// 3σ) from the surface itself stands past it: a coarse mesh's vertices
/// lie a spacing apart, so the vertex test let patches bulge off its
/// facets (`docs/method.md`, *Trim*).
pub const MESH_OVERHANG_SPACINGS: f64 = 0.75;

/// After the surface trim a point counts as covered only where a patch
/// holding it in its cylinder passes within this many local spacings
/// (plus 3σ): twice the vertex test, so a trimmed thin part's points are
/// not "covered" by a far patch (`docs/method.md`, *Repair*).
pub const ON_PATCH_SPACINGS: f64 = 3.0;

/// At an open boundary a disc ends this many local spacings past the
/// farthest of its data across the boundary: about half the gap to the
/// next sample row (`docs/method.md`, *Inset*).
pub const INSET_MARGIN: f64 = 0.5;

/// A disc's data whose tangential centroid lies off centre by more than
/// this fraction of its radius mark an open boundary (a half disc: 0.42);
/// 0.05 sees a disc reaching 0.2 R past a straight rim (`docs/method.md`, *Inset*).
pub const INSET_CENTROID: f64 = 0.05;

/// The hole-free selection insets (and prunes) only at s of at least this:
/// the small overlapping discs of s < 1 hold too few points to tell a rim
/// from a sparse interior (`docs/method.md`, *Inset*).
pub const OVERHANG_MIN_QUALITY: f64 = 1.0;

/// Where the trim keeps a scan's coverage, a disc grown back for a point
/// only its trimmed part held reaches this many local spacings past it,
/// so it still overlaps the discs beyond (`docs/method.md`, *Trim*).
pub const KEEP_MARGIN: f64 = 2.0;

/// On a scan a repair disc reaches the points it was added for plus this
/// many local spacings: at its full hole-free radius it stood past the
/// rim again (`docs/method.md`, *Repair*).
pub const REPAIR_MARGIN: f64 = 0.5;

/// Discs narrower than this many local spacings are not inset: a few
/// samples cannot tell an open boundary from irregular sampling
/// (`docs/method.md`, *Inset*).
pub const INSET_MIN_SPACINGS: f64 = 2.0;

/// The global pass removes a disc only when every point on its patch stays
/// on this many other discs' patches: one leaves gaps between the points
/// that blending cannot close (`docs/method.md`, *Prune*).
pub const PRUNE_OTHERS: u32 = 2;

/// Rounds of the hole repair; the uncovered points fall about threefold a
/// round (`docs/method.md`, *Repair*).
pub const REPAIR_ROUNDS: usize = 5;

/// Rings (at R·k/6) of the samples that look for overhang.
pub const OVERHANG_RINGS: usize = 6;

/// Spokes of the samples that look for overhang (see [`OVERHANG_RINGS`]).
pub const OVERHANG_SPOKES: usize = 16;

/// Default neighbourhood size of a splat's fit: k fixes h, and the
/// hole-free set at s = 1 keeps about 4/k of the points, the paper's
/// 2.7–6.1 % at k = 100 (`docs/method.md`, *Neighbours*).
pub const DEFAULT_K: usize = 100;

/// A splat's support is halved where its weighted RMS residual exceeds
/// this fraction of h (and [`NOISE_RESIDUAL`] σ): detail finer than the
/// support (`docs/method.md`, *Adaptive support*).
pub const ADAPT_RESIDUAL: f64 = 0.05;

/// A residual under this multiple of the noise level σ is noise, not
/// detail: a fit that follows the surface leaves about σ (`docs/method.md`, *Adaptive support*).
pub const NOISE_RESIDUAL: f64 = 2.0;

/// A halving that takes less than this fraction off a residual within
/// [`NOISE_RESIDUAL`] local σ met noise, and the support above is kept:
/// resolved detail falls as h² or faster (`docs/method.md`, *Adaptive support*).
pub const HALVING_GAIN: f64 = 0.8;

/// A point cloud's point whose local noise exceeds this fraction of its
/// local spacing, with normals agreeing by less than
/// [`SCATTER_COHERENCE`], is scatter: the discard test waives its normal
/// (`docs/method.md`, *Scatter*).
pub const SCATTER_NOISE: f64 = 0.5;

/// See [`SCATTER_NOISE`]: the mean |n_i · n_j| over the neighbours below
/// which normals do not agree (a surface stays near 1, random directions
/// give ½).
pub const SCATTER_COHERENCE: f64 = 0.7;

/// A neighbourhood is interior when its tangential centroid lies within
/// this fraction of its radius of the point (an open edge: 0.42); only
/// interior splats keep the support above for noise (`docs/method.md`, *Adaptive support*).
pub const INTERIOR_CENTROID: f64 = 0.15;

/// The error-bound selection never halves below this many neighbours per
/// coefficient: a quartic over 16 neighbours nearly interpolates them and
/// swings past them (`docs/method.md`, *Selection*).
pub const SUPPORT_PER_COEFF: usize = 3;

/// Default neighbourhood size of the per-point normals (as PCL, CGAL and
/// Open3D use for normal estimation).
pub const DEFAULT_K_NORMAL: usize = 16;

/// Default polynomial degree: quartics, which beat quadrics at equal bytes
/// on every shared mesh; `--degree 2` draws faster (`docs/method.md`, *Degree*).
pub const DEFAULT_DEGREE: usize = 4;
