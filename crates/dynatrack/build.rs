//! The binary's build script: MuJoCo's rpath (`build/rpath.rs`, as every crate that links it),
//! and `DYNATRACK_GIT_DESCRIBE`, the source's `git describe --always --dirty` (`unknown` outside
//! a git checkout), which the version the reports record carries.

#[path = "../../build/rpath.rs"]
mod rpath;

fn main() {
    rpath::main();
    let describe = std::process::Command::new("git")
        .args(["describe", "--always", "--dirty"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or_else(|| "unknown".to_string(), |o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    println!("cargo::rustc-env=DYNATRACK_GIT_DESCRIBE={describe}");
    for file in ["../../.git/HEAD", "../../.git/index"] {
        if std::path::Path::new(file).exists() {
            println!("cargo::rerun-if-changed={file}");
        }
    }
}
