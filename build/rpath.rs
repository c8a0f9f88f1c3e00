//! Shared build script of every crate whose binaries, tests or benches link MuJoCo: it embeds
//! the folder of `libmujoco.so` (`MUJOCO_DYNAMIC_LINK_DIR`, set by `.cargo/config.toml` or the
//! user) as an rpath, so the programs run with no environment variable set.
/// Prints the rpath of MuJoCo's library for the linker.
pub fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
