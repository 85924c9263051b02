//! # mssao
//!
//! Multi-Resolution Screen-Space Ambient Occlusion (Hoang & Low, VRST 2010) as a Vulkan engine
//! module in raw `ash`.

pub mod error;
pub mod frame;
pub mod gpu;
#[cfg(feature = "harness")]
pub mod harness;
mod mssao;
pub mod passes;
pub mod reference;
pub mod settings;

pub use error::{Error, Result};
pub use frame::{Camera, FrameInputs, InputImage};
pub use gpu::ImageAccess;
pub use mssao::{
    Config, DebugImages, DeviceContext, Mssao, Output, PassTiming, CHAIN_FORMAT, DEPTH_FORMATS,
    HISTORY_FORMAT, LEVEL_AO_FORMAT, NORMAL_FORMATS, OUTPUT_FORMAT,
};
pub use settings::{
    DepthConvention, LevelChoice, Levels, NormalSpace, OutputValue, Preset, Settings,
};

/// SPIR-V of every shader under `glsl/`, compiled by `build.rs`.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
