//! # mssao
//!
//! Multi-Resolution Screen-Space Ambient Occlusion (Hoang & Low, VRST 2010) as a Vulkan engine
//! module in raw `ash`. The engine hands in its device, its depth and normal images and its
//! camera; [`Mssao::record`] records compute dispatches into the engine's command buffer and
//! returns the AO image with the state it is left in.
//!
//! ## Integration
//!
//! ```no_run
//! # fn frame(instance: &ash::Instance, physical_device: ash::vk::PhysicalDevice, device: &ash::Device,
//! #          cmd: ash::vk::CommandBuffer, depth: mssao::InputImage, normal: mssao::InputImage,
//! #          camera: mssao::Camera, previous: Option<mssao::Camera>, frame_index: usize) -> mssao::Result<()> {
//! use ash::vk;
//! use mssao::{Config, DeviceContext, FrameInputs, ImageAccess, Mssao, Preset, Settings};
//!
//! // Once (and again on resize: `ao.resize(extent)`):
//! let ctx = DeviceContext::new(instance, physical_device, device); // .with_debug_utils(&d): named objects
//! let mut config = Config::new(vk::Extent2D { width: 1920, height: 1080 }, vk::Format::D32_SFLOAT);
//! config.frames_in_flight = 2;
//! config.normal_format = Some(vk::Format::A2B10G10R10_UNORM_PACK32);
//! config.output_access = ImageAccess::FRAGMENT_SAMPLED; // how the engine will read the AO
//! config.settings = Settings::preset(Preset::Medium, 0.5); // d_max 0.5 scene units; or the paper's: Settings::default()
//! let mut ao = Mssao::new(&ctx, &config)?;
//!
//! // Each frame, after the G-buffer pass, in the engine's command buffer:
//! let output = ao.record(cmd, &FrameInputs { frame_index, depth, normal: Some(normal), camera, previous_camera: previous })?;
//! // `output.view` is R16_SFLOAT accessibility, in `output.access` (here: fragment-sampled,
//! // SHADER_READ_ONLY_OPTIMAL). Sample it in the lighting pass; no further barrier is needed.
//!
//! // At shutdown, once the GPU is idle:
//! ao.destroy();
//! # Ok(()) }
//! ```
//!
//! ## The contract
//!
//! - **Device**: Vulkan 1.3 with `synchronization2` enabled.
//! - **Queue**: the module records only compute work and places every barrier with
//!   `QUEUE_FAMILY_IGNORED`, so it runs on the queue family that wrote the inputs and reads
//!   the output: the engine's graphics queue (which Vulkan guarantees has compute). An
//!   async-compute queue of another family would need ownership transfers, which the module
//!   does not record.
//! - **Inputs**: depth (`D32_SFLOAT`, `D16_UNORM` or `X8_D24_UNORM_PACK32`, standard or
//!   reverse-Z as [`Settings::depth`] declares; sky is the far value) and normals
//!   ([`NORMAL_FORMATS`], view or world space as [`Settings::normals`] declares), each with its
//!   extent (which must be [`Config::extent`]) and the stage, access and layout it was last
//!   written in. After `record` both are in `SHADER_READ_ONLY_OPTIMAL`, last read by compute
//!   shaders ([`ImageAccess::COMPUTE_SAMPLED`]). `record` writes the input descriptors afresh
//!   each frame, so recreated images (even with reused handles) need no notice.
//! - **Camera**: right-handed view (finite, invertible), perspective projection with
//!   `clip.w = -z_eye` (any depth range, finite or infinite far plane, y flipped or not).
//!   Previous frame's camera for the temporal filter; `None` on a cut.
//! - **Frames in flight**: `frame_index` in `0..frames_in_flight`; the engine has waited for
//!   the last submission that used that slot (its usual fence wait), and records each slot at
//!   most once per submission. Several frames may go into one command buffer or into
//!   submissions with no wait between them: each frame's first barrier orders it after the
//!   last. Nothing inside `record` waits on the device.
//! - **Output**: [`OUTPUT_FORMAT`] (R16_SFLOAT), occlusion or accessibility as
//!   [`Settings::output`] says, left in [`Config::output_access`] (a read: sampled, storage or
//!   transfer, in a layout that read can use).
//! - **Units**: only [`Settings::radius`] is in scene units; the other distance-like settings
//!   are relative to it, so the same settings give the same AO in metres or centimetres.
//! - **Lifetime**: [`Mssao::destroy`] once the GPU is done with the module; dropping it
//!   without that leaks its Vulkan objects and logs an error. `resize` and `set_settings`
//!   need the same idle state and leave the module unchanged when they fail.
//! - **Errors**: every call returns [`Result`]; on error nothing is recorded and nothing leaks.
//!
//! ## Layout
//!
//! - [`Mssao`] (`src/mssao.rs`): the public types, the lifecycle and `record` with its
//!   barriers; beside it in `src/mssao/` one file per concern (frame slots, resources, frame
//!   state, timestamps, validation, debug names).
//! - `passes`: the pass table, one file per compute pass, named after its shader in `glsl/`,
//!   and `frame_order`, the order `record` dispatches them in.
//! - `reference`: the CPU twin of every pass, for tests.
//! - `settings`, `frame`: what the caller tunes and hands in.
//! - `harness`: the headless engine stand-in.
//!
//! With the `harness` feature (on for tests and examples) these modules, `gpu` and the
//! shaders' SPIR-V are public; without it the crate exposes only the integration surface.

#![warn(missing_docs)]

// The integration surface is what the crate root re-exports. The internals are public only
// with the `harness` feature, for the tests, examples and benchmarks that drive them.
macro_rules! internal_modules {
    ($($(#[$doc:meta])* mod $name:ident;)*) => {
        $(
            $(#[$doc])*
            #[cfg(feature = "harness")]
            pub mod $name;
            #[cfg(not(feature = "harness"))]
            mod $name;
        )*
    };
}

internal_modules! {
    mod frame;
    mod gpu;
    mod passes;
    mod settings;
}
mod error;
#[cfg(feature = "harness")]
pub mod harness;
mod mssao;
#[cfg(feature = "harness")]
pub mod reference;

pub use error::{Error, Result};
pub use frame::{Camera, FrameInputs, InputImage};
/// The glam the public API uses ([`Camera`]'s matrices).
pub use glam;
pub use gpu::ImageAccess;
#[cfg(feature = "harness")]
pub use mssao::DebugImages;
pub use mssao::{Config, DeviceContext, Mssao, Output, PassTiming, DEPTH_FORMATS, NORMAL_FORMATS, OUTPUT_FORMAT};
pub use settings::{
    CoarseGrid, DepthConvention, Estimator, HistoryTaps, LevelChoice, Levels, NormalSpace, OutputValue, Preset,
    Settings,
};

/// SPIR-V of every shader under `glsl/`, compiled by `build.rs`.
#[cfg(feature = "harness")]
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
#[cfg(not(feature = "harness"))]
mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
