//! The coarse-level pass (`glsl/ao_coarse.comp`): grid AO, blur, upsample of the coarser
//! level and combine, for levels L-1 down to 1.

use super::{storage, STORAGE, UNIFORM};
use crate::error::Result;
use crate::gpu::{self, ComputePipeline};
use ash::vk;

/// Workgroup side (the shader's tile).
pub const GROUP: u32 = 16;

pub(crate) fn pipeline(device: &ash::Device, specialization: &[u32]) -> Result<ComputePipeline> {
    ComputePipeline::new(
        device,
        crate::shaders::AO_COARSE_COMP,
        &[UNIFORM, STORAGE, STORAGE, STORAGE, STORAGE],
        std::mem::size_of::<crate::frame::LevelPush>() as u32,
        None,
        specialization,
    )
}

/// Binds the level's chain, the coarser level's chain and AO (dummies at the coarsest) and the
/// AO image written.
pub(crate) fn write_images(
    device: &ash::Device,
    set: vk::DescriptorSet,
    chain: vk::ImageView,
    coarser_chain: vk::ImageView,
    coarser_ao: vk::ImageView,
    level_ao: vk::ImageView,
) {
    gpu::write_image_descriptors(
        device,
        set,
        &[storage(1, chain), storage(2, coarser_chain), storage(3, coarser_ao), storage(4, level_ao)],
    );
}
