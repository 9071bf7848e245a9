//! # asplat-core: the algebraic splat method, without IO or GPU
//!
//! Implements Bolla & Narayanan, *Algebraic Splats Representation for Point
//! Based Models* (ICVGIP 2008); `shared/paper/SPEC.md` restates it.
//!
//! | module | paper | what |
//! |---|---|---|
//! | [`poly`] | §2.2 | bivariate polynomials g(u, v) of degree 1–4, coefficient order |
//! | [`linalg`] | – | small dense f64 solvers (Cholesky, 3×3 symmetric eigen) |
//! | [`math`] | – | fast e^x for the Gaussian weights |
//! | [`neighbors`] | §2.1 | k-nearest and radius queries (kiddo) |
//! | [`mls`] | §2.1, §2.3.1 | weighted plane, local feature size h, polynomial fit |
//! | [`orient`] | – | consistent normal orientation over the neighbour graph |
//! | [`select`] | §2.3.2, §2.3.3 | hole-free selection (quality s) and LOP (count M) |
//! | [`mesh_distance`] | – | exact point-to-mesh distance (a grid of triangles) for the two-sided error |
//! | [`metrics`] | §2.4 | Φ (eq. 3–4), geometric RMS / max error, holes |
//! | [`pipeline`] | §2.3 | the whole fit: cloud in, [`SplatSet`] out |
//! | [`resample`] | – | the splat surface as a dense point cloud (export) |
//! | [`tessellate`] | – | the splat surface as triangles, a polar grid per disc (export) |
//! | [`synth`] | – | procedural test and demo shapes |
//! | [`testing`] | – | what every crate's tests share (data folder, seeded RNG, default fit) |

pub mod cloud;
pub mod error;
pub mod frame;
mod grid;
pub mod linalg;
pub mod math;
pub mod mesh_distance;
pub mod metrics;
pub mod mls;
pub mod neighbors;
pub mod orient;
pub mod pipeline;
pub mod poly;
pub mod resample;
pub mod select;
pub mod splat;
pub mod synth;
pub mod tessellate;
pub mod testing;

pub use cloud::PointCloud;
pub use error::CoreError;
pub use frame::Frame;
pub use pipeline::{fit_cloud, fit_cloud_on, BudgetLop, FitConfig, FitOutput, Selection};
pub use splat::{Clip, Splat, SplatSet};
