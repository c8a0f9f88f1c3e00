//! One-line error messages: an error and its causes joined on one line, with the command-line
//! option that supplies what it misses ([`option_hint`]; the library's messages name no
//! options), at most [`MAX_MESSAGE_CHARS`] characters (input quoted in them is already cut short
//! by [`body::quote::excerpt`]; this is the last guard).

use mocap::MocapError;
use track::TrackError;
use vision::VisionError;

/// Longest error message printed, characters.
pub const MAX_MESSAGE_CHARS: usize = 300;

/// An error and its causes on one line: `outer: inner: innermost`, a cause that repeats the
/// previous one left out, then `pass OPTION` where [`option_hint`] knows one, cut at
/// [`MAX_MESSAGE_CHARS`] with `…`.
pub fn one_line(error: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if !parts.last().is_some_and(|last| last.ends_with(&text)) {
            parts.push(text);
        }
    }
    if let Some(option) = option_hint(error) {
        parts.push(format!("pass {option}"));
    }
    let line: String = parts.join(": ").chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    if line.chars().count() <= MAX_MESSAGE_CHARS {
        return line;
    }
    let mut cut: String = line.chars().take(MAX_MESSAGE_CHARS - 1).collect();
    cut.push('…');
    cut
}

/// The command-line option that supplies what `error` (or a cause of it) says is missing.
pub fn option_hint(error: &anyhow::Error) -> Option<&'static str> {
    error.chain().find_map(|cause| {
        let tracking = tracking_error(cause);
        let mocap = match (cause.downcast_ref::<MocapError>(), tracking) {
            (Some(e), _) | (None, Some(TrackError::Mocap(e))) => Some(e),
            _ => None,
        };
        match (tracking, mocap) {
            (Some(TrackError::NeedsTraining { .. }), _) => Some("--train FILES"),
            (Some(TrackError::NoStart { .. } | TrackError::Keypoints { .. }), _) => Some("--init MOTION[:FRAME]"),
            (_, Some(MocapError::NoCompanion { .. })) => Some("--skeleton FILE"),
            (_, Some(MocapError::UnknownUnit { .. })) => Some("--units m|cm|mm|in|cmu"),
            (_, Some(MocapError::NoSourceJoint { .. })) => Some("--map FILE"),
            _ => match cause.downcast_ref::<VisionError>()? {
                VisionError::NoFrameRate { .. } => Some("--fps FPS"),
                VisionError::NoOffset { .. } => Some("--offsets A,B,…"),
                VisionError::FeetNotSeen => Some("--floor calibration"),
                _ => None,
            },
        }
    })
}

/// The tracking error `cause` is or wraps (`transparent`ly, so that it is not a cause of its own
/// in the chain).
fn tracking_error<'e>(cause: &'e (dyn std::error::Error + 'static)) -> Option<&'e TrackError> {
    let evaluation = cause.downcast_ref::<eval::EvalError>().or_else(|| match cause.downcast_ref::<experiments::ExperimentError>()? {
        experiments::ExperimentError::Eval(e) => Some(e),
        _ => None,
    });
    match evaluation {
        Some(eval::EvalError::Track(t)) => Some(t),
        _ => cause.downcast_ref::<TrackError>(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_one_short_line() {
        let error = anyhow::anyhow!("inner\nsecond line").context("outer");
        assert_eq!(one_line(&error), "outer: inner second line");
        let long = anyhow::anyhow!("{}", "x".repeat(10_000));
        assert_eq!(one_line(&long).chars().count(), MAX_MESSAGE_CHARS);
    }

    #[test]
    fn what_is_missing_is_followed_by_the_option_that_gives_it() {
        let missing = mocap::MocapError::NoCompanion { motion: "02_01.amc".into(), what: "skeleton", expected: "02.asf".into() };
        assert_eq!(one_line(&missing.into()), "02_01.amc: no skeleton given, and none at 02.asf: pass --skeleton FILE");
        let untrained = eval::EvalError::Track(TrackError::NeedsTraining { prior: track::Prior::Physics });
        let wrapped = anyhow::Error::from(experiments::ExperimentError::Eval(untrained)).context("benchmarking");
        assert_eq!(one_line(&wrapped), "benchmarking: the mocap and physics priors need training motions: pass --train FILES");
        let start = TrackError::Keypoints { sequence: "seq".into(), cause: "too few keypoints".into() };
        assert_eq!(one_line(&eval::EvalError::Track(start).into()), "seq: no start from the keypoints: too few keypoints: pass --init MOTION[:FRAME]");
        assert_eq!(one_line(&VisionError::NoFrameRate { recording: "frames".into() }.into()), "frames: a folder of frames has no frame rate: pass --fps FPS");
        assert_eq!(option_hint(&anyhow::anyhow!("other")), None);
    }
}
