//! # mssao
//!
//! Multi-Resolution Screen-Space Ambient Occlusion (Hoang & Low, VRST 2010) as a Vulkan engine
//! module in raw `ash`.

pub mod error;
pub mod gpu;
pub mod harness;

pub use error::{Error, Result};

/// SPIR-V of every shader under `glsl/`, compiled by `build.rs`.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
