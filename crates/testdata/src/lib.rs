//! Where tests and benchmarks find the shared real data: the folder `$DYNATRACK_DATA`, or
//! `../shared/data` beside the repository. The data is never part of the repository, so a test
//! that needs it says that it was skipped and passes when it is absent.

use std::path::{Path, PathBuf};

/// The shared data folder, whether or not it exists.
pub fn shared_data_dir() -> PathBuf {
    std::env::var_os("DYNATRACK_DATA").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
}

/// The shared data folder when its sub-folder `part` (for example `mocap`) exists; otherwise
/// prints that the caller is skipped and returns None.
pub fn shared_data(part: &str) -> Option<PathBuf> {
    let dir = shared_data_dir();
    if dir.join(part).is_dir() {
        Some(dir)
    } else {
        eprintln!("SKIPPED: no {part} in the shared data at {} (set DYNATRACK_DATA)", dir.display());
        None
    }
}
