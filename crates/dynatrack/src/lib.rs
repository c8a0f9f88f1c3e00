//! The command line's library: every subcommand (`commands`), the one way outputs are written
//! (`output`), one-line error messages (`message`) and progress bars (`progress`). The
//! `dynatrack` binary parses the command line into these; the Python package
//! (`crates/python`) calls the same functions.

pub mod commands;
pub mod message;
pub mod output;
pub mod progress;
