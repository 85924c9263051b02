//! The engine stand-in's G-buffer: uploads a [`GBuffer`] (D32_SFLOAT depth, RGBA16F eye-space
//! normals), records the module frame by frame on the harness's queue and reads every image
//! back in the reference's representation.

use super::{Harness, ValidationMessage};
use crate::frame::FrameSequence;
use crate::gpu::{GpuImage, ImageAccess};
use crate::reference::CpuFrame;
use crate::reference::{f16_to_f32, f32_to_f16, ChainLevel, GBuffer, LevelValue};
use crate::{Camera, Config, DeviceContext, Error, FrameInputs, InputImage, Mssao, Result, Settings};
use ash::vk;
use glam::Vec3;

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
    /// Whether the module is given the normal image (else it reconstructs normals from depth).
    pub normals_given: bool,
    depth_format: vk::Format,
    normal_format: vk::Format,
}

/// How the engine stand-in reads the output: compute sampled reads (then copied back).
pub const OUTPUT_ACCESS: ImageAccess = ImageAccess::COMPUTE_SAMPLED;
/// Default depth format of the stand-in.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Default normal format of the stand-in.
pub const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// Encodes depth values for `format`; returns the texel bytes and the values the GPU reads back.
fn encode_depth(format: vk::Format, depth: &[f32]) -> Result<(Vec<u8>, Vec<f32>)> {
    let unorm = |bits: u32, z: f32| {
        let max = ((1u64 << bits) - 1) as f64;
        let q = (f64::from(z.clamp(0.0, 1.0)) * max).round();
        (q as u32, (q / max) as f32)
    };
    let (mut bytes, mut values) = (Vec::new(), Vec::new());
    for &z in depth {
        let value = match format {
            vk::Format::D32_SFLOAT => {
                bytes.extend(z.to_le_bytes());
                z
            }
            vk::Format::D16_UNORM => {
                let (q, v) = unorm(16, z);
                bytes.extend((q as u16).to_le_bytes());
                v
            }
            vk::Format::X8_D24_UNORM_PACK32 => {
                let (q, _) = unorm(24, z);
                bytes.extend(q.to_le_bytes());
                // Samplers convert 24-bit unorm as q * (1 / (2^24 - 1)) in f32, not exactly.
                q as f32 * (1.0 / 16_777_215.0f32)
            }
            other => {
                return Err(Error::UnsupportedFormat { input: "depth", format: other, reason: "not a test format" })
            }
        };
        values.push(value);
    }
    Ok((bytes, values))
}

/// Encodes eye-space normals for `format`; returns the texel bytes and the decoded normals the
/// shaders see (unorm formats mapped back with `* 2 - 1`).
fn encode_normals(format: vk::Format, normals: &[Vec3]) -> Result<(Vec<u8>, Vec<Vec3>)> {
    let unorm = |v: f32, max: f32| ((v * 0.5 + 0.5).clamp(0.0, 1.0) * max).round();
    let (mut bytes, mut seen) = (Vec::new(), Vec::new());
    for n in normals {
        let c = n.to_array();
        let decoded = match format {
            vk::Format::R16G16B16A16_SFLOAT => {
                let h = [c[0], c[1], c[2], 1.0].map(f32_to_f16);
                h.iter().for_each(|v| bytes.extend(v.to_le_bytes()));
                Vec3::new(f16_to_f32(h[0]), f16_to_f32(h[1]), f16_to_f32(h[2]))
            }
            vk::Format::R8G8B8A8_UNORM => {
                let q = c.map(|v| unorm(v, 255.0));
                bytes.extend([q[0] as u8, q[1] as u8, q[2] as u8, 255]);
                Vec3::from_array(q.map(|v| v / 255.0 * 2.0 - 1.0))
            }
            vk::Format::R8G8B8A8_SNORM => {
                let q = c.map(|v| (v.clamp(-1.0, 1.0) * 127.0).round());
                bytes.extend([q[0] as i8 as u8, q[1] as i8 as u8, q[2] as i8 as u8, 127]);
                Vec3::from_array(q.map(|v| (v / 127.0).max(-1.0)))
            }
            vk::Format::A2B10G10R10_UNORM_PACK32 => {
                let q = c.map(|v| unorm(v, 1023.0));
                let packed = q[0] as u32 | (q[1] as u32) << 10 | (q[2] as u32) << 20 | 3 << 30;
                bytes.extend(packed.to_le_bytes());
                Vec3::from_array(q.map(|v| v / 1023.0 * 2.0 - 1.0))
            }
            other => {
                return Err(Error::UnsupportedFormat { input: "normal", format: other, reason: "not a test format" })
            }
        };
        seen.push(decoded);
    }
    Ok((bytes, seen))
}

impl TestEngine {
    /// Creates the input images on `h` (D32_SFLOAT, RGBA16F) and uploads `gbuffer`.
    pub fn new(h: Harness, gbuffer: GBuffer) -> Result<Self> {
        Self::with_formats(h, gbuffer, DEPTH_FORMAT, NORMAL_FORMAT)
    }

    /// Like [`TestEngine::new`] with other input formats. `gbuffer` is quantised to them on
    /// upload, so the reference sees what the GPU reads.
    pub fn with_formats(
        h: Harness,
        gbuffer: GBuffer,
        depth_format: vk::Format,
        normal_format: vk::Format,
    ) -> Result<Self> {
        let extent = vk::Extent2D { width: gbuffer.width, height: gbuffer.height };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let depth = h.create_image(depth_format, extent, usage)?;
        let normal = match h.create_image(normal_format, extent, usage) {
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
            normals_given: true,
            depth_format,
            normal_format,
        };
        engine.upload()?;
        Ok(engine)
    }

    /// Uploads `self.gbuffer`; a new size replaces the input images (the harness waits for
    /// every submission, so nothing still uses the old ones).
    pub fn upload(&mut self) -> Result<()> {
        let extent = vk::Extent2D { width: self.gbuffer.width, height: self.gbuffer.height };
        if extent != self.depth.extent {
            let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
            let depth = self.h.create_image(self.depth_format, extent, usage)?;
            let normal = match self.h.create_image(self.normal_format, extent, usage) {
                Ok(n) => n,
                Err(e) => {
                    depth.destroy(&self.h.device);
                    return Err(e);
                }
            };
            std::mem::replace(&mut self.depth, depth).destroy(&self.h.device);
            std::mem::replace(&mut self.normal, normal).destroy(&self.h.device);
        }
        let (depth_bytes, depth) = encode_depth(self.depth_format, &self.gbuffer.depth)?;
        let (normal_bytes, normals) = encode_normals(self.normal_format, &self.gbuffer.normal)?;
        self.gbuffer.depth = depth;
        self.gbuffer.normal = normals;
        self.h.upload_image(&self.depth, &depth_bytes, ImageAccess::COMPUTE_SAMPLED)?;
        self.h.upload_image(&self.normal, &normal_bytes, ImageAccess::COMPUTE_SAMPLED)?;
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
        Ok(())
    }

    /// The module configuration for this G-buffer.
    pub fn config(&self, settings: Settings, frames_in_flight: u32) -> Config {
        Config {
            extent: self.depth.extent,
            frames_in_flight,
            depth_format: self.depth_format,
            normal_format: self.normals_given.then_some(self.normal_format),
            output_access: OUTPUT_ACCESS,
            settings,
        }
    }

    /// The device context of the harness.
    pub fn context(&self) -> DeviceContext<'_> {
        DeviceContext::new(&self.h.instance, self.h.physical_device, &self.h.device)
    }

    /// A module for this G-buffer with two frames in flight.
    pub fn module(&self, settings: Settings) -> Result<Mssao> {
        Mssao::new(&self.context(), &self.config(settings, 2))
    }

    /// The frame inputs pointing at this G-buffer.
    pub fn inputs(&self, frame_index: usize, camera: Camera, previous: Option<Camera>) -> FrameInputs {
        FrameInputs {
            frame_index,
            depth: InputImage {
                image: self.depth.image,
                view: self.depth.view,
                format: self.depth_format,
                extent: self.depth.extent,
                last_access: self.depth_access,
            },
            normal: self.normals_given.then_some(InputImage {
                image: self.normal.image,
                view: self.normal.view,
                format: self.normal_format,
                extent: self.normal.extent,
                last_access: self.normal_access,
            }),
            camera,
            previous_camera: previous,
        }
    }

    /// The frame `module` runs with `camera` and no history, as the CPU reference follows it.
    pub fn constants(&self, module: &Mssao, camera: Camera) -> Result<CpuFrame> {
        let inputs = self.inputs(0, camera, None);
        CpuFrame::new(module.settings(), module.extent(), &inputs, FrameSequence::FIRST)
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
        let out = module.output_image();
        let bytes = self.h.read_image(out, 2, OUTPUT_ACCESS)?;
        Ok(bytes.chunks_exact(2).map(|b| f16_to_f32(u16::from_le_bytes([b[0], b[1]]))).collect())
    }

    /// Chain level `level` (1..L-1).
    pub fn read_chain(&self, module: &Mssao, level: usize) -> Result<ChainLevel> {
        let image = &module.debug_images().chain[level - 1];
        let words = self.read_words(image, 8)?;
        Ok(ChainLevel {
            width: image.extent.width,
            height: image.extent.height,
            scale: 1 << level,
            depth: words.iter().step_by(2).map(|&b| f32::from_bits(b)).collect(),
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
        let bytes = self.h.read_image(image, texel_bytes, ImageAccess::COMPUTE_STORAGE)?;
        Ok(bytes.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
    }

    /// Destroys the input images and the harness; returns every validation message recorded.
    pub fn finish(self) -> Vec<ValidationMessage> {
        self.depth.destroy(&self.h.device);
        self.normal.destroy(&self.h.device);
        self.h.finish()
    }
}
