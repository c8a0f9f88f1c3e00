//! One module per subcommand.
pub mod figure;
pub mod simulate;
