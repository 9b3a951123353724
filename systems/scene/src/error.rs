//! What can go wrong loading a scene. Every message names the file, and the
//! element where there is one ("scene.gltf: mesh 3 primitive 0: mode LINES
//! is not supported").

use std::path::PathBuf;

/// A scene that could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The OS refused the file. The message includes `error`'s text and
    /// returns no `source()` (a message is whole; its cause is printed once).
    #[error("{file}: {error}")]
    Io {
        file: PathBuf,
        error: std::io::Error,
    },
    #[error("{file}: {size} bytes is more than the {limit} bytes a scene file may have")]
    TooLarge {
        file: PathBuf,
        size: u64,
        limit: u64,
    },
    #[error("{file}: not a valid glTF 2.0 file: {message}")]
    Parse { file: PathBuf, message: String },
    #[error("{file}: {element}: {what} is not supported")]
    Unsupported {
        file: PathBuf,
        element: String,
        what: String,
    },
    #[error("{file}: {element}: {what}")]
    Invalid {
        file: PathBuf,
        element: String,
        what: String,
    },
    #[error("{file}: the scene has no perspective camera (add a camera node, or give the scenario a camera path)")]
    NoCamera { file: PathBuf },
    #[error("{file}: the scene has no light (add a KHR_lights_punctual light to a node)")]
    NoLight { file: PathBuf },
}
