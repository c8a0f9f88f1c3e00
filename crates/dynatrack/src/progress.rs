//! Progress bars on stderr for long work.

/// A progress bar on stderr: shown on a terminal, hidden when stderr is piped or when `quiet`
/// (as with `--json`).
pub fn progress(total: u64, what: &str, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    // indicatif's own `{per_sec}` prints the rate unrounded (`33.6956/s`).
    let style = indicatif::ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} frames, {rate}, {eta} left")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .with_key("rate", |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.1}/s", state.per_sec());
        });
    bar.set_style(style);
    bar.set_message(what.to_string());
    bar
}
