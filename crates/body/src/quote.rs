//! Quoting input in error messages, the one way every parser does it: at most
//! [`EXCERPT_CHARS`] characters of input, on one line, so that a message stays one short line
//! whatever the input (a 1 MB token or a whole file on one line).

/// Most characters of input quoted in an error message.
pub const EXCERPT_CHARS: usize = 40;

/// Longest message of a parser (JSON, TOML, images) quoted in an error, characters; such a
/// message can quote the input itself.
pub const PARSER_MESSAGE_CHARS: usize = 160;

/// Input text quoted for an error message: on one line (control characters shown as `?`), at
/// most [`EXCERPT_CHARS`] characters, `…` marking a cut.
pub fn excerpt(text: &str) -> String {
    cut(text, EXCERPT_CHARS)
}

/// A parser's own message: each word of it (a run without spaces, where it quotes the input)
/// cut to [`EXCERPT_CHARS`], the whole cut at [`PARSER_MESSAGE_CHARS`].
pub fn parser_message(text: &str) -> String {
    let words: Vec<String> = text.split(' ').map(excerpt).collect();
    cut(&words.join(" "), PARSER_MESSAGE_CHARS)
}

fn cut(text: &str, chars: usize) -> String {
    let mut out: String = text.chars().take(chars).map(|c| if c.is_control() { '?' } else { c }).collect();
    if text.chars().nth(chars).is_some() {
        out.push('…');
    }
    out
}

/// A number written short for a message: `1e308`, not its 309 digits.
pub fn number(value: f64) -> String {
    if value != 0.0 && value.is_finite() && !(1e-6..1e9).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

/// A JSON parser's error, its message cut short (it can quote a whole string of the input) and
/// its line and column kept: `invalid type: string "aaaa…", expected f64 at line 1 column 9`.
pub fn json_error(error: &serde_json::Error) -> String {
    let text = error.to_string();
    let message = match text.rfind(" at line ") {
        Some(at) if error.line() > 0 => &text[..at],
        _ => &text,
    };
    if error.line() > 0 {
        format!("{} at line {} column {}", parser_message(message), error.line(), error.column())
    } else {
        parser_message(message)
    }
}

/// A JSON deserialization error with the path of the field: ``field `views[0].masks`: …``.
pub fn field_error(error: &serde_path_to_error::Error<serde_json::Error>) -> String {
    format!("field `{}`: {}", excerpt(&error.path().to_string()), json_error(error.inner()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_and_on_one_line() {
        assert_eq!(excerpt("a\nb"), "a?b");
        let long = "x".repeat(1_000_000);
        assert_eq!(excerpt(&long).chars().count(), EXCERPT_CHARS + 1);
    }

    #[test]
    fn json_errors_keep_their_position() {
        let text = format!("{{\"a\": \"{}\"}}", "y".repeat(100_000));
        let error = serde_json::from_str::<std::collections::HashMap<String, f64>>(&text).unwrap_err();
        let message = json_error(&error);
        assert!(message.len() < 250 && message.ends_with(&format!("at line 1 column {}", error.column())), "{message}");
    }
}
