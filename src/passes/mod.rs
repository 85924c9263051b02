//! One file per compute pass: its pipeline (descriptor bindings mirroring the shader's) and
//! the descriptor writes that bind the frame's images to it. The order the passes run in,
//! and the barriers between them, live in one place: `Mssao::record` in `src/mssao.rs`.
//!
//! | pass | shader | reads | writes |
//! |---|---|---|---|
//! | [`downsample`] | `glsl/downsample.comp` | engine depth + normal (level 1) or chain level i-1 | chain level i |
//! | [`coarse_level`] | `glsl/ao_coarse.comp` | chain level i, chain + AO of level i+1 | AO of level i |
//! | [`finest_level`] | `glsl/ao_finest.comp` | engine depth + normal, chain + AO of level 1, history | output, history |
//!
//! A new pass gets a file here, a shader in `glsl/`, a CPU twin in `src/reference/` and a
//! line in `Mssao::record`.

pub mod coarse_level;
pub mod downsample;
pub mod finest_level;

use ash::vk;

/// Binding 0 of every pass: the frame constants.
pub(crate) const UNIFORM: (vk::DescriptorType, u32) = (vk::DescriptorType::UNIFORM_BUFFER, 1);
/// A storage image binding.
pub(crate) const STORAGE: (vk::DescriptorType, u32) = (vk::DescriptorType::STORAGE_IMAGE, 1);
/// An engine input, fetched through the module's immutable nearest sampler.
pub(crate) const SAMPLED: (vk::DescriptorType, u32) = (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1);

/// A storage-image descriptor for an image in GENERAL.
pub(crate) fn storage(binding: u32, view: vk::ImageView) -> crate::gpu::ImageDescriptor {
    crate::gpu::ImageDescriptor {
        binding,
        array_element: 0,
        ty: vk::DescriptorType::STORAGE_IMAGE,
        view,
        layout: vk::ImageLayout::GENERAL,
    }
}

/// A sampled descriptor for an engine input in SHADER_READ_ONLY_OPTIMAL.
pub(crate) fn sampled(binding: u32, view: vk::ImageView) -> crate::gpu::ImageDescriptor {
    crate::gpu::ImageDescriptor {
        binding,
        array_element: 0,
        ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        view,
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    }
}

/// Binds the engine's depth and normal views to bindings 1 and 2, where every pass that reads
/// them has them.
pub(crate) fn write_engine_inputs(
    device: &ash::Device,
    set: vk::DescriptorSet,
    depth: vk::ImageView,
    normal: vk::ImageView,
) {
    crate::gpu::write_image_descriptors(device, set, &[sampled(1, depth), sampled(2, normal)]);
}
