//! Peer methods for the evaluation, fed the same G-buffer as the module and writing occlusion
//! in the same convention. Each has its GPU passes (timed by timestamps) and a CPU twin.
//!
//! - [`BlizzardSsao`] (Filion & McNaughton 2008): `glsl/peer_blizzard*.comp`.

use super::{Harness, HostBuffer};
use crate::error::{Result, VkContext};
use crate::frame::FrameConstants;
use crate::gpu::{self, ComputePipeline, GpuImage, ImageAccess, ImageDescriptor};
use crate::reference::{f16_round, GBuffer};
use ash::vk;
use glam::Vec3;

/// The kernel of `glsl/peer_blizzard.glsl`, parsed from it (the single source).
fn sphere_kernel() -> &'static [Vec3] {
    static KERNEL: std::sync::OnceLock<Vec<Vec3>> = std::sync::OnceLock::new();
    KERNEL.get_or_init(|| {
        let text = include_str!("../../glsl/peer_blizzard.glsl");
        let table = text.split("SPHERE[16] = vec3[](").nth(1).and_then(|t| t.split(");").next()).expect("kernel table");
        table
            .split("vec3(")
            .skip(1)
            .filter_map(|chunk| chunk.split(')').next())
            .map(|triple| {
                let v: Vec<f32> = triple.split(',').map(|x| x.trim().parse().expect("kernel number")).collect();
                Vec3::new(v[0], v[1], v[2])
            })
            .collect()
    })
}
const EPSILON: f32 = 0.02;

/// Most kernel points the shaders hold.
pub const BLIZZARD_MAX_SAMPLES: u32 = 16;

fn rotation_vector(p: [i32; 2]) -> Vec3 {
    let i = (p[1] & 3) * 4 + (p[0] & 3);
    let a = i as f32 * 2.399_963_2;
    let z = 1.0 - (i as f32 + 0.5) / 8.0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * a.cos(), r * a.sin(), z)
}

/// CPU twin of the two Blizzard passes: raw occlusion, then the 4x4 depth-aware box blur.
/// `fc` supplies the projection, d_max and the depth convention; normals are eye space.
pub fn blizzard_reference(fc: &FrameConstants, g: &GBuffer, samples: u32) -> Vec<f32> {
    let samples = samples.clamp(1, BLIZZARD_MAX_SAMPLES);
    let (w, h) = (g.width as i32, g.height as i32);
    let depth: Vec<f32> = g.depth.iter().map(|&z| fc.eye_depth(z)).collect();
    let at = |p: [i32; 2]| depth[(p[1] * w + p[0]) as usize];
    let dmax = fc.ao_params[0];
    let mut raw = vec![0.0f32; depth.len()];
    for y in 0..h {
        for x in 0..w {
            let p = [x, y];
            let d = at(p);
            if d == 0.0 {
                continue;
            }
            let pos = fc.eye_position(p, 1, d);
            let n = crate::reference::safe_normal(g.normal[(y * w + x) as usize], pos);
            let r = rotation_vector(p);
            let mut occluded = 0.0;
            for &k in &sphere_kernel()[..samples as usize] {
                let mut v = k - 2.0 * k.dot(r) * r;
                if v.dot(n) < 0.0 {
                    v = -v;
                }
                let s = pos + v * dmax;
                let ndc_x = (fc.proj[0] * s.x + fc.proj[2] * s.z) / -s.z;
                let ndc_y = (fc.proj[1] * s.y + fc.proj[3] * s.z) / -s.z;
                let t =
                    [((ndc_x * 0.5 + 0.5) * w as f32).floor() as i32, ((ndc_y * 0.5 + 0.5) * h as f32).floor() as i32];
                if s.z >= 0.0 || t[0] < 0 || t[1] < 0 || t[0] >= w || t[1] >= h {
                    continue;
                }
                let zb = at(t);
                let delta = -s.z - zb;
                if zb != 0.0 && delta > EPSILON * dmax && delta < dmax {
                    occluded += 1.0;
                }
            }
            raw[(y * w + x) as usize] = f16_round(occluded / samples as f32);
        }
    }
    let mut out = vec![0.0f32; depth.len()];
    for y in 0..h {
        for x in 0..w {
            let d = at([x, y]);
            if d == 0.0 {
                continue;
            }
            let (mut sum, mut count) = (0.0, 0.0);
            for oy in -2..=1 {
                for ox in -2..=1 {
                    let q = [(x + ox).clamp(0, w - 1), (y + oy).clamp(0, h - 1)];
                    let dq = at(q);
                    if dq != 0.0 && (dq - d).abs() < 0.1 * d {
                        sum += raw[(q[1] * w + q[0]) as usize];
                        count += 1.0;
                    }
                }
            }
            out[(y * w + x) as usize] = f16_round(if count > 0.0 { sum / count } else { 0.0 });
        }
    }
    out
}

#[repr(C)]
#[derive(Clone, Copy)]
struct PeerPush {
    extent: [u32; 2],
    samples: u32,
    pad: u32,
}

/// The Blizzard-style SSAO on the GPU: two passes, its images, descriptors and timestamps.
pub struct BlizzardSsao {
    raw_pass: ComputePipeline,
    blur_pass: ComputePipeline,
    sampler: vk::Sampler,
    pool: vk::DescriptorPool,
    raw_set: vk::DescriptorSet,
    blur_set: vk::DescriptorSet,
    uniforms: HostBuffer,
    raw: GpuImage,
    /// The result (R16F occlusion), in GENERAL after `run`.
    pub output: GpuImage,
    queries: vk::QueryPool,
}

impl BlizzardSsao {
    /// Creates the passes reading `depth` and `normal` (eye-space normals, sampled, in
    /// SHADER_READ_ONLY_OPTIMAL when run).
    pub fn new(h: &Harness, depth: &GpuImage, normal: &GpuImage) -> Result<Self> {
        let device = &h.device;
        let sampler =
            unsafe { device.create_sampler(&vk::SamplerCreateInfo::default(), None) }.vk("vkCreateSampler")?;
        let bindings = [
            (vk::DescriptorType::UNIFORM_BUFFER, 1),
            (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1),
            (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1),
            (vk::DescriptorType::STORAGE_IMAGE, 1),
            (vk::DescriptorType::STORAGE_IMAGE, 1),
        ];
        let push = std::mem::size_of::<PeerPush>() as u32;
        let raw_pass =
            ComputePipeline::new(device, crate::shaders::PEER_BLIZZARD_COMP, &bindings, push, Some(sampler), &[])?;
        let blur_pass =
            ComputePipeline::new(device, crate::shaders::PEER_BLIZZARD_BLUR_COMP, &bindings, push, Some(sampler), &[])?;
        let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
        let raw = h.create_image(vk::Format::R16_SFLOAT, depth.extent, usage)?;
        let output = h.create_image(vk::Format::R16_SFLOAT, depth.extent, usage)?;
        let pool = gpu::create_descriptor_pool(
            device,
            2,
            &[
                (vk::DescriptorType::UNIFORM_BUFFER, 2),
                (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 4),
                (vk::DescriptorType::STORAGE_IMAGE, 4),
            ],
        )?;
        let raw_set = gpu::allocate_set(device, pool, raw_pass.set_layout)?;
        let blur_set = gpu::allocate_set(device, pool, blur_pass.set_layout)?;
        let size = std::mem::size_of::<FrameConstants>() as u64;
        let uniforms = HostBuffer::new(h, size, vk::BufferUsageFlags::UNIFORM_BUFFER)?;
        let image = |binding, ty, view, layout| ImageDescriptor { binding, array_element: 0, ty, view, layout };
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let storage = vk::DescriptorType::STORAGE_IMAGE;
        let read_only = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        for set in [raw_set, blur_set] {
            gpu::write_uniform_descriptor(device, set, 0, uniforms.buffer, 0, size);
            gpu::write_image_descriptors(
                device,
                set,
                &[
                    image(1, sampled, depth.view, read_only),
                    image(2, sampled, normal.view, read_only),
                    image(3, storage, raw.view, vk::ImageLayout::GENERAL),
                    image(4, storage, output.view, vk::ImageLayout::GENERAL),
                ],
            );
        }
        let query_info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2);
        let queries = unsafe { device.create_query_pool(&query_info, None) }.vk("vkCreateQueryPool")?;
        Ok(Self { raw_pass, blur_pass, sampler, pool, raw_set, blur_set, uniforms, raw, output, queries })
    }

    /// Runs both passes once with `samples` kernel points (1 to 16); returns their GPU time in
    /// ms. The inputs must be in SHADER_READ_ONLY_OPTIMAL after their last writes were made
    /// visible (as the module leaves them).
    pub fn run(&self, h: &Harness, fc: &FrameConstants, samples: u32) -> Result<f64> {
        let samples = samples.clamp(1, BLIZZARD_MAX_SAMPLES);
        self.uniforms.write(&h.device, gpu::as_bytes(fc));
        let device = &h.device;
        let extent = self.output.extent;
        let push = PeerPush { extent: [extent.width, extent.height], samples, pad: 0 };
        let previous = ImageAccess { stage: vk::PipelineStageFlags2::ALL_COMMANDS, ..ImageAccess::UNDEFINED };
        h.one_shot(|cmd| unsafe {
            device.cmd_reset_query_pool(cmd, self.queries, 0, 2);
            let color = vk::ImageAspectFlags::COLOR;
            gpu::cmd_barriers(
                device,
                cmd,
                &[
                    gpu::image_barrier(self.raw.image, color, previous, ImageAccess::COMPUTE_STORAGE),
                    gpu::image_barrier(self.output.image, color, previous, ImageAccess::COMPUTE_STORAGE),
                ],
            );
            device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::COMPUTE_SHADER, self.queries, 0);
            self.raw_pass.dispatch(device, cmd, self.raw_set, gpu::as_bytes(&push), extent, 8);
            gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
            self.blur_pass.dispatch(device, cmd, self.blur_set, gpu::as_bytes(&push), extent, 8);
            device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::COMPUTE_SHADER, self.queries, 1);
        })?;
        h.elapsed_ms(self.queries)
    }

    /// The last result's values.
    pub fn read_output(&self, h: &Harness) -> Result<Vec<f32>> {
        let bytes = h.read_image(&self.output, 2, ImageAccess::COMPUTE_STORAGE)?;
        Ok(bytes.chunks_exact(2).map(|b| crate::reference::f16_to_f32(u16::from_le_bytes([b[0], b[1]]))).collect())
    }

    /// Destroys everything it made.
    pub fn destroy(&self, device: &ash::Device) {
        unsafe {
            device.destroy_query_pool(self.queries, None);
            device.destroy_descriptor_pool(self.pool, None);
            device.destroy_sampler(self.sampler, None);
        }
        self.uniforms.destroy(device);
        self.raw.destroy(device);
        self.output.destroy(device);
        self.raw_pass.destroy(device);
        self.blur_pass.destroy(device);
    }
}
