//! One module per subcommand.
pub mod cameras;
pub mod demo;
pub mod evaluate;
pub mod export;
pub mod figure;
pub mod import;
pub mod predict;
pub mod replay;
pub mod silhouettes;
pub mod simulate;
pub mod synth;
pub mod track;
