//! MuJoCo's messages, routed so that none reaches MuJoCo's default handler (which prints, writes
//! `MUJOCO_LOG.TXT` into the working directory and, on an error, exits): its warnings are
//! dropped (the simulator detects an unstable simulation itself, from the warning counters, and
//! returns an error for that particle), and its errors, after which MuJoCo's state is broken
//! and nothing may go on, go to the program's fatal-error hook ([`set_fatal_error_hook`]), which
//! cleans up, reports the error on one line and ends the process.

use std::ffi::{c_char, CStr};
use std::sync::OnceLock;

/// What the program does with a MuJoCo error; it must not return.
pub type FatalErrorHook = fn(&str) -> !;

static HOOK: OnceLock<FatalErrorHook> = OnceLock::new();

/// Makes MuJoCo's errors call `hook` with a one-line message (`MuJoCo: …`). Without a hook
/// the message is printed on stderr and the process exits with code 1.
pub fn set_fatal_error_hook(hook: FatalErrorHook) {
    let _ = HOOK.set(hook);
}

unsafe extern "C" fn ignore_warning(_: *const c_char) {}

unsafe extern "C" fn on_error(message: *const c_char) {
    let text = if message.is_null() {
        String::from("unknown error")
    } else {
        // SAFETY: MuJoCo passes a NUL-terminated message that lives for the call.
        unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned()
    };
    let line = format!("MuJoCo: {}", text.split_whitespace().collect::<Vec<_>>().join(" "));
    match HOOK.get() {
        Some(hook) => hook(&line),
        None => {
            eprintln!("error: {line}");
            std::process::exit(1)
        }
    }
}

/// Installs the routing, once, before MuJoCo is first used.
pub(crate) fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // SAFETY: written once, before any MuJoCo call on any thread (the Once orders it), with
        // handlers that stay valid for the whole program.
        unsafe {
            mujoco_rs::mujoco_c::mju_user_warning = Some(ignore_warning);
            mujoco_rs::mujoco_c::mju_user_error = Some(on_error);
        }
    });
}
