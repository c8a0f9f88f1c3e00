//! One-line error messages: an error and its causes joined on one line, at most
//! [`MAX_MESSAGE_CHARS`] characters (input quoted in them is already cut short by
//! [`body::bounds::excerpt`]; this is the last guard).

/// Longest error message printed, characters.
pub const MAX_MESSAGE_CHARS: usize = 300;

/// An error and its causes on one line: `outer: inner: innermost`, a cause that repeats the
/// previous one left out, cut at [`MAX_MESSAGE_CHARS`] with `…`.
pub fn one_line(error: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if !parts.last().is_some_and(|last| last.ends_with(&text)) {
            parts.push(text);
        }
    }
    let line: String = parts.join(": ").chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    if line.chars().count() <= MAX_MESSAGE_CHARS {
        return line;
    }
    let mut cut: String = line.chars().take(MAX_MESSAGE_CHARS - 1).collect();
    cut.push('…');
    cut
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
}
