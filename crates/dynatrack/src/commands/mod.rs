//! One module per subcommand.
pub mod export;
pub mod figure;
pub mod import;
pub mod simulate;
