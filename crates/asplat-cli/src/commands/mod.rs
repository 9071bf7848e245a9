//! One module per subcommand.
pub mod bench;
pub mod compare;
pub mod demo;
pub mod eval;
pub mod export;
pub mod fit;
pub mod info;
pub mod render;
pub mod view;
