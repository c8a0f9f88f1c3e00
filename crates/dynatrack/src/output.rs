//! Writing outputs without ever losing data: the one way every command writes its files and
//! folders.
//!
//! Each output (a single file or a folder) is first written into a staging file or folder of
//! its own beside the target, created exclusively under a name no other run uses
//! (`.NAME.dynatrack-PID-N.partial`), synced to disk, and renamed onto the target only when the
//! command has succeeded, all of a command's outputs together ([`Outputs::publish`]). Nothing the
//! command did not create is removed or replaced:
//!
//! - a target that exists must be of the output's kind: a regular file for a file output (not a
//!   symbolic link, FIFO, device or folder), a folder for a folder output;
//! - an existing folder is replaced only if it holds the marker file [`MARKER`], which lists
//!   what dynatrack wrote into it, and nothing else; the new folder is complete before the old
//!   one is moved aside and removed;
//! - a target equal to, inside or above an input of the command is an error.
//!
//! The targets are checked when they are declared, before the work starts, and again just
//! before publishing. Staging paths live in a process-wide registry: SIGINT and SIGTERM (and
//! MuJoCo's fatal errors, through [`abort`]) remove them before the process exits non-zero, and a
//! command that fails removes them when its [`Outputs`] is dropped.

use anyhow::{bail, Context, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The marker file of a folder written by dynatrack: JSON listing every file and folder in it.
pub const MARKER: &str = ".dynatrack-output";

/// Exit code of a command stopped by SIGINT or SIGTERM.
const INTERRUPTED_EXIT: i32 = 130;

/// Exit code of a command whose standard output was closed by its reader: a shell's code for a
/// process killed by SIGPIPE (128 + 13).
pub const CLOSED_STDOUT_EXIT: i32 = 141;

/// Tries at a fresh staging name before giving up (names taken by stale runs are skipped).
const STAGING_TRIES: usize = 1000;

/// Staging files and folders not yet published, removed on a signal or a fatal error.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The counter that makes staging names unique within this process.
static COUNTER: AtomicUsize = AtomicUsize::new(0);

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn remove_path(path: &Path) {
    let _ = if path.is_dir() { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) };
}

/// Removes every unpublished staging path.
fn remove_staging() {
    for path in live().iter() {
        remove_path(path);
    }
}

/// Removes every unpublished staging path, prints `error: MESSAGE` and exits with `code`.
fn remove_staging_and_exit(message: &str, code: i32) -> ! {
    remove_staging();
    eprintln!("error: {message}");
    std::process::exit(code)
}

/// Makes SIGINT and SIGTERM remove the staging files and exit non-zero, and a standard output
/// closed by its reader (`dynatrack … --json | head`) end the command quietly: Rust ignores
/// SIGPIPE, so the write fails and `println!` panics; the panic hook then removes the staging
/// files and exits with [`CLOSED_STDOUT_EXIT`] without a message, as a command killed by SIGPIPE
/// would (restoring SIGPIPE's default action instead would leave the staging files behind).
pub fn install_signal_handlers() -> Result<()> {
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if closed_stdout(info) {
            remove_staging();
            std::process::exit(CLOSED_STDOUT_EXIT);
        }
        report(info)
    }));
    ctrlc::set_handler(|| remove_staging_and_exit("interrupted: the partial outputs were removed and nothing was written", INTERRUPTED_EXIT))
        .context("cannot install the signal handlers")
}

/// The error number of a write to a pipe without a reader (Linux and macOS).
const EPIPE: i32 = 32;

/// Whether a panic is `println!`'s on a standard output whose reader has gone.
fn closed_stdout(info: &std::panic::PanicHookInfo) -> bool {
    let payload = info.payload();
    let text = payload.downcast_ref::<String>().map(String::as_str).or_else(|| payload.downcast_ref::<&str>().copied()).unwrap_or("");
    text.starts_with("failed printing to stdout") && text.contains(&std::io::Error::from_raw_os_error(EPIPE).to_string())
}

/// Ends the process after an error nothing can continue from (MuJoCo's fatal errors): the staging
/// files are removed and `message` printed as the one-line error.
pub fn abort(message: &str) -> ! {
    remove_staging_and_exit(message, 1)
}

/// What a command writes and the inputs its outputs must stay clear of.
pub struct Outputs {
    /// The inputs, made absolute.
    inputs: Vec<PathBuf>,
    staged: Vec<Staged>,
}

/// One declared output.
struct Staged {
    target: PathBuf,
    staging: PathBuf,
    folder: bool,
    /// Folders made for the target's parent, deepest first (removed again if it is not published).
    made_parents: Vec<PathBuf>,
}

/// The marker's content.
#[derive(serde::Serialize, serde::Deserialize)]
struct Marker {
    written_by: String,
    entries: BTreeSet<String>,
}

/// `path` made absolute with its links and `..` resolved as far as it exists (the rest, which
/// does not exist yet, appended as written).
fn absolute(path: &Path) -> Result<PathBuf> {
    let mut missing = Vec::new();
    let mut existing = path;
    loop {
        if let Ok(canonical) = existing.canonicalize() {
            return Ok(missing.iter().rev().fold(canonical, |p, name| p.join(name)));
        }
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                missing.push(name.to_os_string());
                existing = if parent.as_os_str().is_empty() { Path::new(".") } else { parent };
            }
            _ => bail!("cannot resolve {}", path.display()),
        }
    }
}

/// Every file and folder under `dir`, relative, `/`-separated, without following links.
fn entries(dir: &Path) -> Result<BTreeSet<String>> {
    let mut found = BTreeSet::new();
    let mut pending = vec![PathBuf::new()];
    while let Some(relative) = pending.pop() {
        let folder = dir.join(&relative);
        for entry in std::fs::read_dir(&folder).with_context(|| format!("cannot read {}", folder.display()))? {
            let entry = entry.with_context(|| format!("cannot read {}", folder.display()))?;
            let path = relative.join(entry.file_name());
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                pending.push(path.clone());
            }
            found.insert(path.to_string_lossy().replace('\\', "/"));
        }
    }
    Ok(found)
}

/// Whether `dir` is a folder dynatrack wrote and nothing else touched: its marker lists all of it.
fn is_own_folder(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join(MARKER)) else { return false };
    let Ok(marker) = serde_json::from_str::<Marker>(&text) else { return false };
    let Ok(mut found) = entries(dir) else { return false };
    found.remove(MARKER);
    marker.written_by == "dynatrack" && found.is_subset(&marker.entries)
}

/// Checks that `target` may receive an output of its kind (see the module's rules).
fn check_target(target: &Path, folder: bool) -> Result<()> {
    let shown = target.display();
    let metadata = match std::fs::symlink_metadata(target) {
        Ok(metadata) => metadata,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => bail!("{shown}: {e}"),
    };
    let kind = metadata.file_type();
    if kind.is_symlink() {
        bail!("{shown} is a symbolic link: outputs are never written through links; remove it or choose another path");
    }
    match (folder, kind.is_dir(), kind.is_file()) {
        (true, true, _) if is_own_folder(target) => Ok(()),
        (true, true, _) if std::fs::read_dir(target).is_ok_and(|mut d| d.next().is_none()) => {
            bail!("{shown} exists (empty) and was not written by dynatrack (it has no {MARKER}): choose a new folder or remove it")
        }
        (true, true, _) => bail!("{shown} exists and holds files dynatrack did not write (it has no {MARKER} listing them all): choose a new folder or remove it"),
        (true, false, _) => bail!("{shown} exists and is not a folder"),
        (false, _, true) => Ok(()),
        (false, true, _) => bail!("{shown} is a folder, not a file"),
        (false, _, false) => bail!("{shown} exists and is not a regular file (a device, FIFO or socket)"),
    }
}

/// The folders of `parent` that do not exist yet, deepest first.
fn missing_folders(parent: &Path) -> Vec<PathBuf> {
    parent.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).map(Path::to_path_buf).collect()
}

/// A fresh staging path beside `target`, created exclusively (a folder or an empty file).
fn create_staging(target: &Path, folder: bool) -> Result<PathBuf> {
    let name = target.file_name().with_context(|| format!("{}: not a file or folder name", target.display()))?.to_string_lossy().into_owned();
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).with_context(|| format!("cannot create folder {}", parent.display()))?;
    for _ in 0..STAGING_TRIES {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let staging = parent.join(format!(".{name}.dynatrack-{}-{n}.partial", std::process::id()));
        let mut registry = live();
        let created = if folder { std::fs::create_dir(&staging) } else { std::fs::OpenOptions::new().write(true).create_new(true).open(&staging).map(drop) };
        match created {
            Ok(()) => {
                registry.push(staging.clone());
                return Ok(staging);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => bail!("cannot write beside {}: {e}", target.display()),
        }
    }
    bail!("cannot find a free staging name beside {}", target.display())
}

/// Syncs a file, or a folder and everything in it, to disk.
fn sync(path: &Path) -> Result<()> {
    let sync_one = |p: &Path| std::fs::File::open(p).and_then(|f| f.sync_all()).with_context(|| format!("cannot sync {}", p.display()));
    if path.is_dir() {
        for entry in entries(path)? {
            sync_one(&path.join(entry))?;
        }
    }
    sync_one(path)
}

impl Outputs {
    /// Outputs that must stay clear of `inputs` (files or folders; those that do not exist are
    /// left to the command to report).
    pub fn new<P: AsRef<Path>>(inputs: impl IntoIterator<Item = P>) -> Self {
        Outputs { inputs: inputs.into_iter().filter_map(|p| p.as_ref().canonicalize().ok()).collect(), staged: Vec::new() }
    }

    fn declare(&mut self, target: &Path, folder: bool) -> Result<PathBuf> {
        let resolved = absolute(target)?;
        for input in &self.inputs {
            let relation = if resolved == *input {
                "the same as"
            } else if resolved.starts_with(input) {
                "inside"
            } else if input.starts_with(&resolved) {
                "a folder above"
            } else {
                continue;
            };
            bail!("output {} is {relation} the input {}: choose an output apart from the inputs", target.display(), input.display());
        }
        if let Some(other) = self.staged.iter().find(|s| absolute(&s.target).is_ok_and(|t| t == resolved)) {
            bail!("{} is given as two outputs", other.target.display());
        }
        check_target(target, folder)?;
        let made_parents = missing_folders(target.parent().unwrap_or(Path::new("")));
        let staging = create_staging(target, folder)?;
        self.staged.push(Staged { target: target.to_path_buf(), staging: staging.clone(), folder, made_parents });
        Ok(staging)
    }

    /// Declares a single-file output at `target`; returns the staging file to write instead.
    pub fn file(&mut self, target: &Path) -> Result<PathBuf> {
        self.declare(target, false)
    }

    /// Declares a folder output at `target`; returns the (empty) staging folder to write into.
    pub fn folder(&mut self, target: &Path) -> Result<PathBuf> {
        self.declare(target, true)
    }

    /// Syncs every staged output and renames each onto its target (a replaced folder of
    /// dynatrack's is moved aside first and removed after).
    pub fn publish(mut self) -> Result<()> {
        for staged in &self.staged {
            if staged.folder {
                let marker = Marker { written_by: "dynatrack".into(), entries: entries(&staged.staging)? };
                write(&staged.staging.join(MARKER), serde_json::to_string_pretty(&marker)?.as_bytes())?;
            }
            sync(&staged.staging)?;
            check_target(&staged.target, staged.folder)?;
        }
        // Published one by one from the front: on an error, what is left is removed by `drop`.
        while let Some(staged) = self.staged.first() {
            let shown = staged.target.display();
            // A folder of dynatrack's being replaced goes aside under a fresh name of its own.
            let aside = if staged.folder && staged.target.is_dir() {
                let aside = create_staging(&staged.target, true)?;
                live().retain(|p| *p != aside);
                std::fs::remove_dir(&aside).with_context(|| format!("cannot replace {shown}"))?;
                Some(aside)
            } else {
                None
            };
            // The registry stays locked over the renames, so a signal cannot remove what is
            // being published.
            let mut registry = live();
            if let Some(aside) = &aside {
                std::fs::rename(&staged.target, aside).with_context(|| format!("cannot replace {shown}"))?;
            }
            if let Err(e) = std::fs::rename(&staged.staging, &staged.target) {
                if let Some(aside) = &aside {
                    let _ = std::fs::rename(aside, &staged.target);
                }
                bail!("cannot write {shown}: {e}");
            }
            registry.retain(|p| *p != staged.staging);
            drop(registry);
            self.staged.remove(0);
            if let Some(aside) = aside {
                std::fs::remove_dir_all(&aside).with_context(|| format!("cannot remove the replaced {}", aside.display()))?;
            }
        }
        Ok(())
    }
}

impl Drop for Outputs {
    /// Removes what was staged and not published, and the folders made for it (when empty).
    fn drop(&mut self) {
        let mut registry = live();
        for staged in &self.staged {
            remove_path(&staged.staging);
            registry.retain(|p| *p != staged.staging);
            for folder in &staged.made_parents {
                let _ = std::fs::remove_dir(folder);
            }
        }
    }
}

/// Writes `contents` to `path` (a file inside a staging folder, or a staging file).
pub fn write(path: &Path, contents: &[u8]) -> Result<()> {
    if let Some(folder) = path.parent() {
        std::fs::create_dir_all(folder).with_context(|| format!("cannot create folder {}", folder.display()))?;
    }
    std::fs::write(path, contents).with_context(|| format!("cannot write {}", path.display()))
}
