//! One module per subcommand.
pub mod figure;
