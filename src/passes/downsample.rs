//! The downsample pass (`glsl/downsample.comp`): chain level i from level i-1 (level 1 from the
//! engine's depth and normal).

use super::{storage, SAMPLED, STORAGE, UNIFORM};
use crate::error::Result;
use crate::gpu::{self, ComputePipeline};
use ash::vk;

/// Workgroup side.
pub const GROUP: u32 = 8;

pub(crate) fn pipeline(device: &ash::Device, sampler: vk::Sampler, specialization: &[u32]) -> Result<ComputePipeline> {
    ComputePipeline::new(
        device,
        crate::shaders::DOWNSAMPLE_COMP,
        &[UNIFORM, SAMPLED, SAMPLED, STORAGE, STORAGE],
        std::mem::size_of::<crate::frame::LevelPush>() as u32,
        Some(sampler),
        specialization,
    )
}

/// Binds the module's images: `src` is the finer chain level (a dummy for level 1), `dst` the
/// level written.
pub(crate) fn write_images(device: &ash::Device, set: vk::DescriptorSet, src: vk::ImageView, dst: vk::ImageView) {
    gpu::write_image_descriptors(device, set, &[storage(3, src), storage(4, dst)]);
}
