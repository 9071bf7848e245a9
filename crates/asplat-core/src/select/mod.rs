//! Choosing the few points that become splats (paper §2.3.2–2.3.3).
//!
//! * [`holefree`]: greedy hole-free selection with quality factor s.
//! * [`lop`]: a fixed count M by the Locally Optimal Projection operator.
//! * [`redundant`]: the global pass that removes splats others make
//!   redundant (after the error-bound selection).
pub mod holefree;
pub mod lop;
pub mod redundant;

pub use holefree::{
    select_grown_batched, select_grown_from, select_hole_free, select_hole_free_from,
    HoleFreeConfig, Represents, Selected,
};
pub(crate) use lop::same_side;
pub use lop::{lop_project, LopConfig, LopResult, Repulsion};
pub use redundant::{drop_redundant, prune_redundant};
