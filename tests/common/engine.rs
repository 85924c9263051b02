//! A test engine: uploads a synthetic G-buffer, records the module frame by frame on the
//! harness's queue and reads every image back in the reference's representation.
#![allow(dead_code)]

use ash::vk;
use mssao::gpu::{GpuImage, ImageAccess};
use mssao::harness::Harness;
use mssao::reference::{f16_to_f32, ChainLevel, GBuffer, LevelValue};
use mssao::{Camera, Config, DeviceContext, FrameInputs, InputImage, Mssao, Settings};

pub struct TestEngine {
    pub h: Harness,
    pub depth: GpuImage,
    pub normal: GpuImage,
    depth_access: ImageAccess,
    normal_access: ImageAccess,
    pub gbuffer: GBuffer,
}

/// How the tests read the output: compute sampled reads (then copied back).
pub const OUTPUT_ACCESS: ImageAccess = ImageAccess::COMPUTE_SAMPLED;

impl TestEngine {
    pub fn new(gbuffer: GBuffer) -> Self {
        Self::with_harness(super::harness(), gbuffer)
    }

    pub fn with_harness(h: Harness, gbuffer: GBuffer) -> Self {
        let extent = vk::Extent2D {
            width: gbuffer.width,
            height: gbuffer.height,
        };
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let depth = h
            .create_image(vk::Format::D32_SFLOAT, extent, usage)
            .unwrap();
        let normal = h
            .create_image(vk::Format::R16G16B16A16_SFLOAT, extent, usage)
            .unwrap();
        let mut engine = Self {
            h,
            depth,
            normal,
            depth_access: ImageAccess::UNDEFINED,
            normal_access: ImageAccess::UNDEFINED,
            gbuffer,
        };
        engine.upload();
        engine
    }

    /// Uploads `self.gbuffer` (after a test changed it).
    pub fn upload(&mut self) {
        let bytes: Vec<u8> = self
            .gbuffer
            .depth
            .iter()
            .flat_map(|d| d.to_le_bytes())
            .collect();
        self.h
            .upload_image(&self.depth, &bytes, ImageAccess::COMPUTE_SAMPLED)
            .unwrap();
        self.h
            .upload_image(
                &self.normal,
                &super::scene::normal_texels(&self.gbuffer),
                ImageAccess::COMPUTE_SAMPLED,
            )
            .unwrap();
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
    }

    pub fn config(&self, settings: Settings, frames_in_flight: u32) -> Config {
        Config {
            extent: vk::Extent2D {
                width: self.gbuffer.width,
                height: self.gbuffer.height,
            },
            frames_in_flight,
            depth_format: vk::Format::D32_SFLOAT,
            normal_format: vk::Format::R16G16B16A16_SFLOAT,
            output_access: OUTPUT_ACCESS,
            settings,
        }
    }

    pub fn module(&self, settings: Settings) -> Mssao {
        let ctx = DeviceContext {
            instance: &self.h.instance,
            physical_device: self.h.physical_device,
            device: &self.h.device,
        };
        Mssao::new(&ctx, &self.config(settings, 2)).expect("module")
    }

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
                format: vk::Format::D32_SFLOAT,
                last_access: self.depth_access,
            },
            normal: InputImage {
                image: self.normal.image,
                view: self.normal.view,
                format: vk::Format::R16G16B16A16_SFLOAT,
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
    ) {
        let inputs = self.inputs(frame_index, camera, previous);
        self.h
            .one_shot(|cmd| module.record(cmd, &inputs).expect("record"))
            .unwrap();
        self.depth_access = ImageAccess::COMPUTE_SAMPLED;
        self.normal_access = ImageAccess::COMPUTE_SAMPLED;
    }

    pub fn read_output(&self, module: &Mssao) -> Vec<f32> {
        let out = module.output_image().expect("output");
        let bytes = self.h.read_image(out, 2, OUTPUT_ACCESS).unwrap();
        bytes
            .chunks_exact(2)
            .map(|b| f16_to_f32(u16::from_le_bytes([b[0], b[1]])))
            .collect()
    }

    pub fn read_chain(&self, module: &Mssao, level: usize) -> ChainLevel {
        let image = &module.debug_images().chain[level - 1];
        let bytes = self
            .h
            .read_image(image, 8, ImageAccess::COMPUTE_STORAGE)
            .unwrap();
        let words: Vec<u32> = bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        ChainLevel {
            width: image.extent.width,
            height: image.extent.height,
            scale: 1 << level,
            depth: words
                .iter()
                .step_by(2)
                .map(|&b| f32::from_bits(b))
                .collect(),
            normal: words.iter().skip(1).step_by(2).copied().collect(),
        }
    }

    pub fn read_level_ao(&self, module: &Mssao, level: usize) -> Vec<LevelValue> {
        let image = &module.debug_images().level_ao[level - 1];
        let bytes = self
            .h
            .read_image(image, 8, ImageAccess::COMPUTE_STORAGE)
            .unwrap();
        bytes
            .chunks_exact(8)
            .map(|t| {
                let v = |i: usize| f16_to_f32(u16::from_le_bytes([t[2 * i], t[2 * i + 1]]));
                [v(0), v(1), v(2)]
            })
            .collect()
    }

    pub fn read_history(&self, module: &Mssao) -> Vec<u32> {
        let bytes = self
            .h
            .read_image(
                module.debug_images().history,
                4,
                ImageAccess::COMPUTE_STORAGE,
            )
            .unwrap();
        bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }

    /// Destroys everything and applies the validation gate.
    pub fn finish(self, module: Mssao) {
        module.destroy();
        self.depth.destroy(&self.h.device);
        self.normal.destroy(&self.h.device);
        super::assert_clean(self.h);
    }
}
