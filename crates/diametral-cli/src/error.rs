//! The one error type the binary distinguishes: invalid input (exit code 2). Every other
//! failure is a plain [`anyhow::Error`] (exit code 1).

use std::fmt;

/// Exit code of a successful run.
pub const EXIT_OK: u8 = 0;
/// Exit code of a failure that is not the user's input (e.g. I/O while writing outputs).
pub const EXIT_FAILURE: u8 = 1;
/// Exit code of invalid input: bad config, unknown preset, unreadable config file, bad flag.
pub const EXIT_INVALID_INPUT: u8 = 2;

/// Invalid user input, reported as one line on stderr with exit code 2.
///
/// The message is complete on its own: it names the source (file or preset), the location
/// where known, the offending field as a dotted path, its value and the allowed range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    message: String,
}

impl InputError {
    /// Builds an input error from a complete, single-line message.
    pub fn new(message: impl Into<String>) -> Self {
        // One message, one line: multi-line texts from parsers are joined.
        let message: String = message.into();
        let message = message
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ");
        Self { message }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for InputError {}

/// The exit code for an error returned by a command: 2 if it is (or wraps) an
/// [`InputError`], 1 otherwise.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    if err
        .chain()
        .any(|e| e.downcast_ref::<InputError>().is_some())
    {
        EXIT_INVALID_INPUT
    } else {
        EXIT_FAILURE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_single_line() {
        let e = InputError::new("first\n  second\n\nthird");
        assert_eq!(e.message(), "first; second; third");
    }

    #[test]
    fn input_errors_map_to_2_and_others_to_1() {
        let input = anyhow::Error::new(InputError::new("bad"));
        assert_eq!(exit_code(&input), EXIT_INVALID_INPUT);
        let wrapped = input.context("while loading");
        assert_eq!(exit_code(&wrapped), EXIT_INVALID_INPUT);
        let io = anyhow::Error::new(std::io::Error::other("disk full"));
        assert_eq!(exit_code(&io), EXIT_FAILURE);
    }
}
