//! Choosing the few points that become splats (paper §2.3.2–2.3.3).
//!
//! * [`holefree`]: greedy hole-free selection with quality factor s.
//! * [`lop`]: a fixed count M by the Locally Optimal Projection operator.
pub mod holefree;
pub mod lop;

pub use holefree::{select_hole_free, select_hole_free_from, HoleFreeConfig, Selected};
pub use lop::{lop_project, LopConfig, LopResult, Repulsion};
