//! Scenes for eyelight: the scene model, glTF 2.0 loading, the project's
//! procedural scenes, and the scenario format with its animation curves.
//!
//! Pure API (plain structs and functions, no ECS, no GPU):
//! - [`Scene`] and its parts ([`Mesh`], [`Material`], [`Texture`],
//!   [`Light`], [`Camera`]): world-space triangles, diffuse materials with
//!   emission in cd/m², punctual lights in cd / lx, perspective cameras.
//! - [`load_gltf`]: a bounded, panic-free glTF loader returning the scene
//!   and the warnings for what it ignored.
//! - [`build`]: the procedural scenes, [`write::to_gltf`] their files.
//! - [`scenario`]: the RON scenario format ([`Scenario`]) and its sampling
//!   at integer-nanosecond times.
//!
//! Units: metres, seconds (as integer nanoseconds in time arithmetic),
//! cd, lx, cd/m²; colours linear Rec.709.

pub mod base64;
pub mod build;
pub mod error;
pub mod light_color;
pub mod load;
pub mod model;
pub mod scenario;
pub mod write;

pub use error::SceneError;
pub use light_color::LightColor;
pub use load::{load_gltf, load_gltf_bytes, LoadOptions, Loaded};
pub use model::{Aabb, Camera, Light, LightKind, Material, Mesh, Scene, Texture, SKY};
pub use scenario::{Scenario, ScenarioError};
