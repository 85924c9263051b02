//! Everything the module refuses, checked before anything is created or recorded: the device
//! (version, features, limits, formats), the extent, the output access and each frame's inputs.

use super::{Config, DeviceContext, Mssao, DEPTH_FORMATS, NORMAL_FORMATS};
use super::{CHAIN_FORMAT, HISTORY_FORMAT, LEVEL_AO_FORMAT, OUTPUT_FORMAT};
use crate::error::{Error, Result};
use crate::frame::FrameInputs;
use crate::gpu::ImageAccess;
use ash::vk;

impl Mssao {
    pub(super) fn check_inputs(&self, inputs: &FrameInputs) -> Result<()> {
        if inputs.frame_index >= self.resources.slots.len() {
            return Err(Error::InvalidInput(format!(
                "frame_index {} but the module was created for {} frames in flight",
                inputs.frame_index,
                self.resources.slots.len()
            )));
        }
        let normal_format = inputs.normal.map(|n| n.format);
        if inputs.depth.format != self.config.depth_format || normal_format != self.config.normal_format {
            return Err(Error::InvalidInput(format!(
                "input formats {:?}/{:?} differ from the configured {:?}/{:?}",
                inputs.depth.format, normal_format, self.config.depth_format, self.config.normal_format
            )));
        }
        for (name, input) in [("depth", Some(&inputs.depth)), ("normal", inputs.normal.as_ref())] {
            let Some(input) = input else { continue };
            if input.view == vk::ImageView::null() || input.image == vk::Image::null() {
                return Err(Error::InvalidInput(format!("null {name} image or view")));
            }
            let e = self.config.extent;
            if input.extent != e {
                return Err(Error::InvalidInput(format!(
                    "the {name} image is {}x{} but the module is configured for {}x{} (resize it first)",
                    input.extent.width, input.extent.height, e.width, e.height
                )));
            }
        }
        Ok(())
    }
}

/// The engine's read of the output must be a read, in a layout a sampled, storage or transfer
/// read can use.
pub(super) fn check_output_access(access: ImageAccess) -> Result<()> {
    let readable_layouts = [
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::ImageLayout::READ_ONLY_OPTIMAL,
        vk::ImageLayout::GENERAL,
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
    ];
    let writes = vk::AccessFlags2::SHADER_WRITE
        | vk::AccessFlags2::SHADER_STORAGE_WRITE
        | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
        | vk::AccessFlags2::TRANSFER_WRITE
        | vk::AccessFlags2::HOST_WRITE
        | vk::AccessFlags2::MEMORY_WRITE;
    let problem = if !readable_layouts.contains(&access.layout) {
        Some("its layout must be SHADER_READ_ONLY_OPTIMAL, READ_ONLY_OPTIMAL, GENERAL or TRANSFER_SRC_OPTIMAL")
    } else if access.stage.is_empty() || access.access.is_empty() {
        Some("it must name the stage and access that read the output")
    } else if access.access.intersects(writes) {
        Some("the engine only reads the output: no write access")
    } else {
        None
    };
    match problem {
        None => Ok(()),
        Some(expected) => Err(Error::InvalidSetting { name: "output_access", value: format!("{access:?}"), expected }),
    }
}

pub(super) fn check_extent(extent: vk::Extent2D, limits: &vk::PhysicalDeviceLimits) -> Result<()> {
    if extent.width == 0 || extent.height == 0 {
        return Err(Error::InvalidExtent {
            width: extent.width,
            height: extent.height,
            reason: "both sides must be at least 1",
        });
    }
    if extent.width > limits.max_image_dimension2_d || extent.height > limits.max_image_dimension2_d {
        return Err(Error::InvalidExtent {
            width: extent.width,
            height: extent.height,
            reason: "larger than the device's maxImageDimension2D",
        });
    }
    Ok(())
}

pub(super) fn check_device(ctx: &DeviceContext, config: &Config) -> Result<()> {
    let instance = ctx.instance;
    let pd = ctx.physical_device;
    let props = unsafe { instance.get_physical_device_properties(pd) };
    if props.api_version < vk::API_VERSION_1_3 {
        return Err(Error::MissingFeature("Vulkan 1.3 (synchronization2)"));
    }
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
    unsafe { instance.get_physical_device_features2(pd, &mut f2) };
    if f13.synchronization2 == vk::FALSE {
        return Err(Error::MissingFeature("the synchronization2 feature"));
    }
    let limits = &props.limits;
    if limits.max_compute_work_group_invocations < 256
        || limits.max_compute_work_group_size[0] < 16
        || limits.max_compute_work_group_size[1] < 16
    {
        return Err(Error::MissingFeature("16x16 compute workgroups (256 invocations)"));
    }
    if limits.max_compute_shared_memory_size < 16 * 1024 {
        return Err(Error::MissingFeature("16 KiB of compute shared memory"));
    }
    if config.settings.timestamps && limits.timestamp_compute_and_graphics == vk::FALSE {
        return Err(Error::MissingFeature("timestamps on compute queues (timestampComputeAndGraphics)"));
    }
    let features =
        |format| unsafe { instance.get_physical_device_format_properties(pd, format) }.optimal_tiling_features;
    if !DEPTH_FORMATS.contains(&config.depth_format) {
        return Err(Error::UnsupportedFormat {
            input: "depth",
            format: config.depth_format,
            reason: "the module takes D32_SFLOAT, D16_UNORM or X8_D24_UNORM_PACK32",
        });
    }
    if !features(config.depth_format).contains(vk::FormatFeatureFlags::SAMPLED_IMAGE) {
        return Err(Error::UnsupportedFormat {
            input: "depth",
            format: config.depth_format,
            reason: "the device cannot sample it",
        });
    }
    if let Some(normal_format) = config.normal_format {
        if !NORMAL_FORMATS.contains(&normal_format) {
            return Err(Error::UnsupportedFormat {
                input: "normal",
                format: normal_format,
                reason:
                    "the module takes R16G16B16A16_SFLOAT, A2B10G10R10_UNORM_PACK32, R8G8B8A8_UNORM or R8G8B8A8_SNORM",
            });
        }
        if !features(normal_format).contains(vk::FormatFeatureFlags::SAMPLED_IMAGE) {
            return Err(Error::UnsupportedFormat {
                input: "normal",
                format: normal_format,
                reason: "the device cannot sample it",
            });
        }
    }
    for (format, what) in [
        (OUTPUT_FORMAT, "storage images of R16_SFLOAT (the output)"),
        (CHAIN_FORMAT, "storage images of R32G32_UINT"),
        (LEVEL_AO_FORMAT, "storage images of R16G16B16A16_SFLOAT"),
        (HISTORY_FORMAT, "storage images of R32_UINT"),
    ] {
        if !features(format).contains(vk::FormatFeatureFlags::STORAGE_IMAGE) {
            return Err(Error::MissingFeature(what));
        }
    }
    Ok(())
}
