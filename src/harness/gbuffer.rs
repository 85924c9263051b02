//! The engine stand-in's G-buffer: uploads a [`GBuffer`] (D32_SFLOAT depth, RGBA16F eye-space
//! normals), records the module frame by frame on the harness's queue and reads every image
//! back in the reference's representation.

use super::synthetic::normal_texels;
use super::{Harness, ValidationMessage};
use crate::gpu::{GpuImage, ImageAccess};
use crate::reference::{f16_to_f32, ChainLevel, GBuffer, LevelValue};
use crate::{
    Camera, Config, DeviceContext, Error, FrameInputs, InputImage, Mssao, Result, Settings,
};
use ash::vk;

/// A harness with an uploaded G-buffer: the smallest engine that drives the module.
pub struct TestEngine {
    /// The Vulkan context.
    pub h: Harness,
    /// The depth image (D32_SFLOAT).
    pub depth: GpuImage,
    /// The normal image (R16G16B16A16_SFLOAT, eye space).
    pub normal: GpuImage,
    depth_access: ImageAccess,
    normal_access: ImageAccess,
    /// The G-buffer uploaded; change it and call [`TestEngine::upload`].
    pub gbuffer: GBuffer,
}

/// How the engine stand-in reads the output: compute sampled reads (then copied back).
pub const OUTPUT_ACCESS: ImageAccess = ImageAccess::COMPUTE_SAMPLED;
/// Depth format of the stand-in.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Normal format of the stand-in.
pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

impl TestEngine {
    /// Creates the input images on `h` and uploads `gbuffer`.
    pub fn new(h: Harness, gbuffer: GBuffer) -> Result<Self> {
        let extent = vk::Extent2D {
            width: gbuffer.width,
            height: gbuffer.height,
        };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let depth = h.create_image(DEPTH_FORMAT, extent, usage)?;
        let normal = match h.create_image(NORMAL_FORMAT, extent, usage) {
            Ok(n) => n,
            Err(e) => {
                depth.destroy(&h.device);
                return Err(e);
            }
        };
        let mut engine = Self {
            h,
            depth,
            normal,
            depth_access: ImageAccess::UNDEFINED,
            normal_access: ImageAccess::UNDEFINED,
            gbuffer,
        };
        engine.upload()?;
        Ok(engine)
    }

    /// Uploads `self.gbuffer` (same extent as at creation).
    pub fn upload(&mut self) -> Result<()> {
        if (self.gbuffer.width, self.gbuffer.height)
            != (self.depth.extent.width, self.depth.extent.height)
        {
            return Err(Error::InvalidInput(
                "the G-buffer changed size; make a new TestEngine".into(),
            ));
        }
        let bytes: Vec<u8> = self
            .gbuffer
            .depth
            .iter()
            .flat_map(|d| d.to_le_bytes())
            .collect();
        self.h
            .upload_image(&self.depth, &bytes, ImageAccess::COMPUTE_SAMPLED)?;
        self.h.upload_image(
            &self.normal,
            &normal_texels(&self.gbuffer),
            ImageAccess::COMPUTE_SAMPLED,
        )?;
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
        Ok(())
    }

    /// The module configuration for this G-buffer.
    pub fn config(&self, settings: Settings, frames_in_flight: u32) -> Config {
        Config {
            extent: self.depth.extent,
            frames_in_flight,
            depth_format: DEPTH_FORMAT,
            normal_format: NORMAL_FORMAT,
            output_access: OUTPUT_ACCESS,
            settings,
        }
    }

    /// The device context of the harness.
    pub fn context(&self) -> DeviceContext<'_> {
        DeviceContext {
            instance: &self.h.instance,
            physical_device: self.h.physical_device,
            device: &self.h.device,
        }
    }

    /// A module for this G-buffer with two frames in flight.
    pub fn module(&self, settings: Settings) -> Result<Mssao> {
        Mssao::new(&self.context(), &self.config(settings, 2))
    }

    /// The frame inputs pointing at this G-buffer.
    pub fn inputs(
        &self,
        frame_index: usize,
        camera: Camera,
        previous: Option<Camera>,
    ) -> FrameInputs {
        FrameInputs {
            frame_index,
            depth: InputImage {
                image: self.depth.image,
                view: self.depth.view,
                format: DEPTH_FORMAT,
                last_access: self.depth_access,
            },
            normal: InputImage {
                image: self.normal.image,
                view: self.normal.view,
                format: NORMAL_FORMAT,
                last_access: self.normal_access,
            },
            camera,
            previous_camera: previous,
        }
    }

    /// Records one frame, submits it and waits.
    pub fn frame(
        &mut self,
        module: &mut Mssao,
        frame_index: usize,
        camera: Camera,
        previous: Option<Camera>,
    ) -> Result<()> {
        let inputs = self.inputs(frame_index, camera, previous);
        self.h.one_shot(|cmd| module.record(cmd, &inputs))??;
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
        Ok(())
    }

    /// The output image's values.
    pub fn read_output(&self, module: &Mssao) -> Result<Vec<f32>> {
        let out = module
            .output_image()
            .ok_or(Error::InvalidInput("the module has no output".into()))?;
        let bytes = self.h.read_image(out, 2, OUTPUT_ACCESS)?;
        Ok(bytes
            .chunks_exact(2)
            .map(|b| f16_to_f32(u16::from_le_bytes([b[0], b[1]])))
            .collect())
    }

    /// Chain level `level` (1..L-1).
    pub fn read_chain(&self, module: &Mssao, level: usize) -> Result<ChainLevel> {
        let image = &module.debug_images().chain[level - 1];
        let words = self.read_words(image, 8)?;
        Ok(ChainLevel {
            width: image.extent.width,
            height: image.extent.height,
            scale: 1 << level,
            depth: words
                .iter()
                .step_by(2)
                .map(|&b| f32::from_bits(b))
                .collect(),
            normal: words.iter().skip(1).step_by(2).copied().collect(),
        })
    }

    /// (max, average, count) of level `level` (1..L-1).
    pub fn read_level_ao(&self, module: &Mssao, level: usize) -> Result<Vec<LevelValue>> {
        let image = &module.debug_images().level_ao[level - 1];
        let bytes = self.h.read_image(image, 8, ImageAccess::COMPUTE_STORAGE)?;
        Ok(bytes
            .chunks_exact(8)
            .map(|t| {
                let v = |i: usize| f16_to_f32(u16::from_le_bytes([t[2 * i], t[2 * i + 1]]));
                [v(0), v(1), v(2)]
            })
            .collect())
    }

    /// The history written by the last frame.
    pub fn read_history(&self, module: &Mssao) -> Result<Vec<u32>> {
        self.read_words(module.debug_images().history, 4)
    }

    fn read_words(&self, image: &GpuImage, texel_bytes: usize) -> Result<Vec<u32>> {
        let bytes = self
            .h
            .read_image(image, texel_bytes, ImageAccess::COMPUTE_STORAGE)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect())
    }

    /// Destroys the input images and the harness; returns every validation message recorded.
    pub fn finish(self) -> Vec<ValidationMessage> {
        self.depth.destroy(&self.h.device);
        self.normal.destroy(&self.h.device);
        self.h.finish()
    }
}
