//! eyelight: a walkthrough of a dynamic HDR scene as a human eye would see it.
//!
//! This crate assembles the subsystems under `systems/` (colour science, HDR
//! images, and — as they land — tone mapping, adaptation, white balance, the
//! scene and its light propagation) and holds the command line.

pub mod cli;
pub mod partial;
pub mod plot;
pub mod preview;
pub mod report;
pub mod tiles;

pub use eyelight_world as world;
pub use eyelight_world::{lpv_auto, reference, renderer};

pub use eyelight_adapt as adapt;
pub use eyelight_color as color;
pub use eyelight_gpu as gpu;
pub use eyelight_gpu_core as gpu_core;
pub use eyelight_gpu_visual as gpu_visual;
pub use eyelight_hdr as hdr;
pub use eyelight_scene as scene;
pub use eyelight_tonemap as tonemap;
pub use eyelight_whitebalance as whitebalance;
