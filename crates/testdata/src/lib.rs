//! Where tests and benchmarks find real data.
//!
//! - The fixtures (`fixtures/` at the repository's root): small excerpts of real motion capture
//!   and calibration committed with their licences, so every clone tests the real parsers and the
//!   tracker on real motion. Tests that use them always run.
//! - The shared data: the folder `$DYNATRACK_DATA`, or `../shared/data` beside the repository,
//!   never part of the repository. Tests that need it are marked
//!   `#[ignore = "needs the shared data"]` ([`NEEDS_SHARED_DATA`]); `make test` runs them when the
//!   data is there (or when `DYNATRACK_REQUIRE_DATA=1`, as in CI) and otherwise counts them in its
//!   summary line. Such a test run without the data fails: it never passes without testing.

use std::path::{Path, PathBuf};

/// The reason given by `#[ignore]` on every test that needs the shared data; `scripts/test.sh`
/// counts the tests skipped for it by this text.
pub const NEEDS_SHARED_DATA: &str = "needs the shared data";

/// The repository's fixtures folder (`fixtures/`; its README gives each file's source and licence).
pub fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A file or folder in the fixtures, e.g. `fixture("mocap/cmu-asfamc/02/02_01.amc")`; panics
/// when it is missing (a fixture is part of the repository).
pub fn fixture(path: &str) -> PathBuf {
    let full = fixtures_dir().join(path);
    assert!(full.exists(), "fixture {} is missing from the repository", full.display());
    full
}

/// The shared data folder, whether or not it exists.
pub fn shared_data_dir() -> PathBuf {
    std::env::var_os("DYNATRACK_DATA").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
}

/// The shared data folder, for a test that needs its sub-folder `part` (for example `mocap`);
/// panics when that is missing, so that a data test never passes without its data.
pub fn shared_data(part: &str) -> PathBuf {
    let dir = shared_data_dir();
    assert!(dir.join(part).is_dir(), "this test {NEEDS_SHARED_DATA}: no {part} at {} (set DYNATRACK_DATA)", dir.display());
    dir
}
