//! Errors of image I/O: one line each, naming the file and the problem.
//!
//! A message is whole: it includes its cause's text, and the error returns
//! no `source()`, so a printer walking the chain prints the cause once.

use std::path::{Path, PathBuf};

/// Default pixel budget: 2²⁶ pixels (an 8192 × 8192 frame, 768 MiB as f32
/// RGB). A header declaring more is refused before anything is allocated;
/// [`crate::ReadOptions::max_pixels`] overrides it.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 26;

/// Bytes of decoded samples an image may declare per pixel of the budget:
/// four f32 channels. An OpenEXR header declaring more samples than
/// `16 × max_pixels` bytes (many channels, resolution levels) is refused
/// like a too-large image, so the budget bounds memory, not only pixels.
pub const BYTES_PER_BUDGET_PIXEL: u64 = 16;

/// What is wrong with an input, independent of where it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// The bytes are not a valid file of the format (truncated, corrupt).
    #[error("{0}")]
    Malformed(String),
    /// A valid file using a feature this reader declines.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// The header declares more pixels than the budget allows.
    #[error("image of {width}×{height} pixels exceeds the pixel budget of {budget} (raise it with --max-pixels)")]
    TooLarge {
        width: u64,
        height: u64,
        budget: u64,
    },
    /// The file is none of the formats read here.
    #[error("unrecognised format: not OpenEXR, Radiance HDR, PNG or JPEG")]
    UnknownFormat,
}

/// An I/O or decoding failure of one file.
#[derive(Debug, thiserror::Error)]
pub enum HdrError {
    /// The OS refused the file; `error` is its reason, part of the message
    /// (the message is whole: this error returns no `source()`).
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{}: {problem}", path.display())]
    Decode { path: PathBuf, problem: Problem },
    #[error("{}: cannot write: {reason}", path.display())]
    Encode { path: PathBuf, reason: String },
}

impl HdrError {
    pub(crate) fn io(path: &Path, error: std::io::Error) -> HdrError {
        HdrError::Io {
            path: path.to_owned(),
            error,
        }
    }

    pub(crate) fn decode(path: &Path, problem: Problem) -> HdrError {
        HdrError::Decode {
            path: path.to_owned(),
            problem,
        }
    }

    pub(crate) fn encode(path: &Path, reason: impl Into<String>) -> HdrError {
        HdrError::Encode {
            path: path.to_owned(),
            reason: reason.into(),
        }
    }

    /// The problem, when the file was read but could not be decoded.
    pub fn problem(&self) -> Option<&Problem> {
        match self {
            HdrError::Decode { problem, .. } => Some(problem),
            _ => None,
        }
    }
}

/// A dependency's message as one line: trimmed, inner line breaks replaced
/// by "; " (the `image` crate's JPEG errors end in a newline).
pub(crate) fn one_line(s: &str) -> String {
    s.trim()
        .split(['\n', '\r'])
        .filter(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Refuse `width × height` beyond `budget` before allocating.
pub(crate) fn check_budget(width: u64, height: u64, budget: u64) -> Result<(), Problem> {
    match width.checked_mul(height) {
        Some(n) if n <= budget => Ok(()),
        _ => Err(Problem::TooLarge {
            width,
            height,
            budget,
        }),
    }
}
