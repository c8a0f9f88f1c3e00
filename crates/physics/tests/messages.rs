//! MuJoCo's messages never reach its default handler: a warning is silent, and an error ends the
//! process with one `error: MuJoCo: …` line and exit code 1, with no `MUJOCO_LOG.TXT` written.
//! The error is raised in a child process (this test binary run again), since it ends it.

use body::Figure;
use physics::{PhysicsConfig, PhysicsModel, Scene};
use std::process::Command;

/// Set in the child: raise the MuJoCo warning and error there.
const RAISE: &str = "DYNATRACK_RAISE_MUJOCO_ERROR";

#[test]
fn mujoco_errors_are_one_line_and_write_no_log() {
    if std::env::var_os(RAISE).is_some() {
        PhysicsModel::new(&Figure::default(), &Scene::flat(), &PhysicsConfig::default()).unwrap();
        mujoco_rs::wrappers::mj_logging::log_warning("a forced warning");
        mujoco_rs::wrappers::mj_logging::log_error("a forced error");
    }
    let dir = std::env::temp_dir().join(format!("dynatrack-mujoco-messages-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let output = Command::new(std::env::current_exe().unwrap())
        .args(["mujoco_errors_are_one_line_and_write_no_log", "--exact", "--nocapture", "--test-threads", "1"])
        .env(RAISE, "1")
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines, ["error: MuJoCo: a forced error"], "{stderr}");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "MuJoCo wrote into the working directory");
    std::fs::remove_dir_all(&dir).unwrap();
}
