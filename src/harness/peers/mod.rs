//! Peer methods for the evaluation, fed the same G-buffer as the module and writing occlusion
//! in the same convention (R16F, 0 = open). Each is a raw pass (`glsl/harness/peer_<name>.comp`, CPU
//! twin in `peers/<name>.rs`) followed by the shared 4x4 depth-aware blur
//! (`glsl/harness/peer_blur.comp`, twin `tile_blur`) that removes the 4x4 noise tile every peer uses.
//!
//! - [`Peer::Blizzard`]: Filion & McNaughton 2008 (StarCraft II).
//! - [`Peer::Hbao`]: Bavoil, Sainz & Dimitrov 2008.
//! - [`Peer::Gtao`]: Jimenez, Wu, Pesce & Jarabo 2016, as in Intel's XeGTAO.
//! - [`Peer::Vao`]: Szirmay-Kalos, Umenhoffer, Toth, Szecsi & Sbert 2010 (shared blur).
//! - [`Peer::Sao`]: McGuire, Mara & Luebke 2012, as G3D's reference shaders: its own depth
//!   chain before the raw pass (`glsl/harness/peer_sao_depth.comp`, `peer_sao_minify.comp`) and its
//!   own separable bilateral blur (`glsl/harness/peer_sao_blur.glsl`) instead of the shared one.

mod blizzard;
mod gtao;
mod hbao;
mod sao;
mod vao;

use super::{Harness, HostBuffer};
use crate::error::{Error, Result, VkContext};
use crate::frame::FrameConstants;
use crate::gpu::{self, ComputePipeline, DescriptorPool, GpuImage, ImageAccess, ImageDescriptor};
use crate::reference::{f16_round, GBuffer};
use crate::Output;
use ash::vk;
use glam::{Vec2, Vec3};
use std::cell::Cell;

/// A peer method and its sample budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Peer {
    /// Blizzard-style SSAO: `samples` points of the 16-point sphere kernel.
    Blizzard {
        /// Kernel points, 1 to 16.
        samples: u32,
    },
    /// HBAO: `directions` screen directions, `steps` samples along each.
    Hbao {
        /// Directions, 1 to 32.
        directions: u32,
        /// Steps per direction, 1 to 32.
        steps: u32,
    },
    /// GTAO: `slices` slices through the view vector, `steps` samples on each side of each.
    Gtao {
        /// Slices, 1 to 32.
        slices: u32,
        /// Steps per side, 1 to 32.
        steps: u32,
    },
    /// Volumetric AO: `pairs` pairs of opposite line samples through the sphere.
    Vao {
        /// Line-sample pairs, 1 to 32.
        pairs: u32,
    },
    /// Scalable Ambient Obscurance: `taps` spiral taps into the depth MIP chain.
    Sao {
        /// Taps, 1 to 98 (the spiral-turns table's length).
        taps: u32,
    },
}

impl Peer {
    /// The method's name.
    pub fn name(&self) -> &'static str {
        match self {
            Peer::Blizzard { .. } => "Blizzard",
            Peer::Hbao { .. } => "HBAO",
            Peer::Gtao { .. } => "GTAO",
            Peer::Vao { .. } => "VAO",
            Peer::Sao { .. } => "SAO",
        }
    }

    /// The sample budget in words.
    pub fn config(&self) -> String {
        match *self {
            Peer::Blizzard { samples } => format!("{samples} samples"),
            Peer::Hbao { directions, steps } => format!("{directions} directions x {steps} steps"),
            Peer::Gtao { slices, steps } => format!("{slices} slices x 2x{steps} steps"),
            Peer::Vao { pairs } => format!("{} line samples", 2 * pairs),
            Peer::Sao { taps } => format!("{taps} taps"),
        }
    }

    /// Depth-buffer samples per pixel (the blur's 16 not counted).
    pub fn samples_per_pixel(&self) -> u32 {
        match *self {
            Peer::Blizzard { samples } => samples,
            Peer::Hbao { directions, steps } => directions * steps,
            Peer::Gtao { slices, steps } => 2 * slices * steps,
            Peer::Vao { pairs } => 2 * pairs,
            Peer::Sao { taps } => taps,
        }
    }

    /// The filter that follows the raw pass, in words.
    pub fn filter(&self) -> &'static str {
        match self {
            Peer::Sao { .. } => "SAO's 2x9-tap bilateral blur",
            _ => "4x4 blur",
        }
    }

    /// GPU memory of the images the method needs, per pixel: raw and output (R16F each), for
    /// SAO also its depth chain (an R32F atlas 1.5 times the image) and the blur's scratch
    /// (R16F).
    pub fn bytes_per_pixel(&self) -> f64 {
        match self {
            Peer::Sao { .. } => 4.0 + 6.0 + 2.0,
            _ => 4.0,
        }
    }

    /// (count, steps) as the shaders take them, after checking the ranges.
    fn counts(&self) -> Result<[u32; 2]> {
        let (count, steps, max_count) = match *self {
            Peer::Blizzard { samples } => (samples, 1, blizzard::MAX_SAMPLES),
            Peer::Hbao { directions, steps } => (directions, steps, 32),
            Peer::Gtao { slices, steps } => (slices, steps, 32),
            Peer::Vao { pairs } => (pairs, 1, 32),
            Peer::Sao { taps } => (taps, 1, sao::MAX_TAPS),
        };
        if !(1..=max_count).contains(&count) || !(1..=32).contains(&steps) {
            return Err(Error::InvalidSetting {
                name: "peer sample budget",
                value: format!("{self:?}"),
                expected: "1 to 16 Blizzard samples; 1 to 32 directions, slices, steps and VAO pairs; 1 to 98 SAO taps",
            });
        }
        // SAO's shader takes the spiral's turns where the others take steps.
        Ok([count, if let Peer::Sao { taps } = self { sao::spiral_turns(*taps) } else { steps }])
    }
}

const BAYER_4X4: [u32; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];

/// `tile_noise()` of `glsl/harness/peer_common.glsl`: a rotation and a step jitter in [0, 1).
fn tile_noise(p: [i32; 2]) -> Vec2 {
    let i = ((p[1] & 3) * 4 + (p[0] & 3)) as usize;
    Vec2::new((BAYER_4X4[i] as f32 + 0.5) / 16.0, (i as f32 * 0.618_034 + 0.5).fract())
}

/// `peer_radius_pixels()`: d_max projected to pixels at eye depth `d`, capped at 0.1 x height.
fn radius_pixels(fc: &FrameConstants, d: f32) -> f32 {
    (0.1 * fc.height).min(fc.radius * 0.5 * fc.height * fc.proj_11.abs() / d)
}

/// `eye_direction()`: the eye-space direction of a screen direction at constant depth.
fn eye_direction(fc: &FrameConstants, screen: Vec2) -> Vec3 {
    Vec3::new(2.0 * fc.inv_width / fc.proj_00 * screen.x, 2.0 * fc.inv_height / fc.proj_11 * screen.y, 0.0)
}

/// A surface texel as the raw passes take it: where it is, its eye position and normal.
#[derive(Clone, Copy)]
struct Texel {
    p: [i32; 2],
    pos: Vec3,
    n: Vec3,
}

/// What a horizon march (HBAO, GTAO) starts from: the projected radius in pixels and the
/// texel's noise; `None` when the radius is under a pixel (no samples, no occlusion).
fn march_start(fc: &FrameConstants, t: &Texel) -> Option<(f32, Vec2)> {
    let radius = radius_pixels(fc, -t.pos.z);
    (radius >= 1.0).then(|| (radius, tile_noise(t.p)))
}

/// The texel a screen offset from the centre of `p` lands in.
fn offset_texel(p: [i32; 2], offset: Vec2) -> [i32; 2] {
    [(p[0] as f32 + 0.5 + offset.x).floor() as i32, (p[1] as f32 + 0.5 + offset.y).floor() as i32]
}

/// The eye depths of a G-buffer (0 = sky) with the lookup the shaders' `peer_depth()` makes.
struct EyeDepths {
    depth: Vec<f32>,
    width: i32,
    height: i32,
}

impl EyeDepths {
    fn new(fc: &FrameConstants, g: &GBuffer) -> Self {
        Self {
            depth: g.depth.iter().map(|&z| fc.eye_depth(z)).collect(),
            width: g.width as i32,
            height: g.height as i32,
        }
    }

    /// Eye depth at `q`, 0 outside the image.
    fn at(&self, q: [i32; 2]) -> f32 {
        if q[0] < 0 || q[1] < 0 || q[0] >= self.width || q[1] >= self.height {
            return 0.0;
        }
        self.depth[(q[1] * self.width + q[0]) as usize]
    }
}

/// CPU twin of a peer's raw pass and blur: occlusion per texel, as the GPU writes it.
pub fn peer_reference(fc: &FrameConstants, g: &GBuffer, peer: Peer) -> Result<Vec<f32>> {
    let [count, steps] = peer.counts()?;
    let depths = EyeDepths::new(fc, g);
    let chain = matches!(peer, Peer::Sao { .. }).then(|| sao::DepthChain::new(&depths));
    let mut raw = vec![0.0f32; depths.depth.len()];
    for y in 0..depths.height {
        for x in 0..depths.width {
            let i = (y * depths.width + x) as usize;
            let d = depths.depth[i];
            if d == 0.0 {
                continue;
            }
            let p = [x, y];
            let pos = fc.eye_position(p, 1, d);
            let texel = Texel { p, pos, n: crate::reference::safe_normal(g.normal[i], pos) };
            let ao = match peer {
                Peer::Blizzard { .. } => blizzard::raw_occlusion(fc, &depths, &texel, count),
                Peer::Hbao { .. } => hbao::raw_occlusion(fc, &depths, &texel, count, steps),
                Peer::Gtao { .. } => gtao::raw_occlusion(fc, &depths, &texel, count, steps),
                Peer::Vao { .. } => vao::raw_occlusion(fc, &depths, &texel, count),
                Peer::Sao { .. } => sao::raw_occlusion(fc, chain.as_ref().expect("SAO's chain"), &texel, count),
            };
            raw[i] = f16_round(ao);
        }
    }
    Ok(match peer {
        Peer::Sao { .. } => sao::separable_blur(fc, &depths, &raw),
        _ => tile_blur(&depths, &raw),
    })
}

/// What SAO's level choice does to its cost (CPU twin of the taps' placement).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TapStatistics {
    /// Depth fetches per surface pixel.
    pub taps_per_pixel: f64,
    /// Mean depth-chain level those fetches read (0 = full resolution).
    pub mean_level: f64,
}

/// Where `peer` (SAO) places its taps on `g` under `fc`: fetches per pixel and their mean level.
pub fn sao_tap_statistics(fc: &FrameConstants, g: &GBuffer, peer: Peer) -> Result<TapStatistics> {
    let [taps, _] = peer.counts()?;
    if !matches!(peer, Peer::Sao { .. }) {
        return Err(Error::InvalidSetting { name: "peer", value: format!("{peer:?}"), expected: "an SAO budget" });
    }
    let (taps_per_pixel, mean_level) = sao::tap_statistics(fc, &EyeDepths::new(fc, g), taps);
    Ok(TapStatistics { taps_per_pixel, mean_level })
}

/// CPU twin of `glsl/harness/peer_blur.comp`: the 4x4 box over the noise tile, taking neighbours within
/// 10% of the texel's eye depth.
fn tile_blur(depths: &EyeDepths, raw: &[f32]) -> Vec<f32> {
    let (w, h) = (depths.width, depths.height);
    let mut out = vec![0.0f32; raw.len()];
    for y in 0..h {
        for x in 0..w {
            let d = depths.at([x, y]);
            if d == 0.0 {
                continue;
            }
            let (mut sum, mut count) = (0.0, 0.0);
            for oy in -2..=1 {
                for ox in -2..=1 {
                    let q = [(x + ox).clamp(0, w - 1), (y + oy).clamp(0, h - 1)];
                    let dq = depths.at(q);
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

/// GPU times of one run of a peer, ms.
#[derive(Clone, Copy, Debug)]
pub struct PeerTimes {
    /// The method's own pass.
    pub raw: f64,
    /// The shared 4x4 blur.
    pub blur: f64,
}

#[repr(C)]
#[derive(Clone, Copy)]
struct PeerPush {
    extent: [u32; 2],
    count: u32,
    steps: u32,
}

/// Frames in flight [`PeerSsao::record`] keeps apart: each slot has its own uniforms,
/// descriptor sets and timestamps, so the host never writes what a running frame reads.
pub const FRAME_SLOTS: usize = 3;

/// Timestamps per frame slot: before the raw pass, between it and the blur, after the blur.
const QUERIES_PER_SLOT: u32 = 3;

/// One frame slot's share of the peers' state: its constants and the sets that bind them.
struct FrameSlot {
    uniforms: HostBuffer,
    raw_sets: [vk::DescriptorSet; 5],
    blur_set: vk::DescriptorSet,
    sao_chain_sets: [vk::DescriptorSet; 2],
    sao_blur_sets: [vk::DescriptorSet; 2],
    /// A record wrote its timestamps: they can be asked for.
    timed: Cell<bool>,
}

/// One frame of a peer for [`PeerSsao::record`].
#[derive(Clone, Copy, Debug)]
pub struct PeerFrame<'a> {
    /// 0 to [`FRAME_SLOTS`] - 1; the slot's last submission must have finished (fence waited).
    pub frame_index: usize,
    /// This frame's constants (`d_max`, projection, extent, depth convention).
    pub constants: &'a FrameConstants,
    /// The method and its sample budget.
    pub peer: Peer,
    /// The depth image's last access (as the module's [`crate::InputImage::last_access`]).
    pub depth_access: ImageAccess,
    /// The normal image's last access.
    pub normal_access: ImageAccess,
    /// Where to leave the output for its reader.
    pub output_access: ImageAccess,
}

/// The peers on the GPU: a raw pass per method, the shared blur, their images, descriptors and
/// timestamps.
pub struct PeerSsao {
    /// Raw passes, in the order of [`Peer`]'s variants.
    raw_passes: [ComputePipeline; 5],
    blur_pass: ComputePipeline,
    sampler: vk::Sampler,
    pool: DescriptorPool,
    slots: Vec<FrameSlot>,
    /// The depth and normal images the passes read, with their aspects (for the entry barriers).
    inputs: [(vk::Image, vk::ImageAspectFlags); 2],
    /// SAO's depth chain passes (level 0, then each coarser level) and its blur's two axes.
    sao_chain_passes: [ComputePipeline; 2],
    sao_blur_passes: [ComputePipeline; 2],
    /// SAO's depth chain (R32F atlas, see `glsl/harness/peer_sao.glsl`) and its blur's scratch (R16F).
    sao_depth: GpuImage,
    sao_scratch: GpuImage,
    raw: GpuImage,
    /// The result (R16F occlusion), in GENERAL after `run`.
    pub output: GpuImage,
    /// Where the last record left `output` (UNDEFINED before the first: the other images are
    /// fresh too).
    output_access: Cell<ImageAccess>,
    queries: vk::QueryPool,
    /// Milliseconds per timestamp tick.
    timestamp_ms: f64,
}

impl PeerSsao {
    /// Creates the passes reading `depth` and `normal` (eye-space normals, sampled, in
    /// SHADER_READ_ONLY_OPTIMAL when run).
    pub fn new(h: &Harness, depth: &GpuImage, normal: &GpuImage) -> Result<Self> {
        // Every handle starts null (destroying a null handle does nothing) and `fill` stores each
        // object as it is made, so that a failure half-way destroys what exists and nothing else.
        let mut peers = Self {
            raw_passes: std::array::from_fn(|_| ComputePipeline::null()),
            blur_pass: ComputePipeline::null(),
            sampler: vk::Sampler::null(),
            pool: DescriptorPool::null(),
            slots: Vec::with_capacity(FRAME_SLOTS),
            inputs: [(depth.image, gpu::aspect_of(depth.format)), (normal.image, vk::ImageAspectFlags::COLOR)],
            sao_chain_passes: [ComputePipeline::null(), ComputePipeline::null()],
            sao_blur_passes: [ComputePipeline::null(), ComputePipeline::null()],
            sao_depth: GpuImage::null(vk::Format::R32_SFLOAT),
            sao_scratch: GpuImage::null(vk::Format::R16_SFLOAT),
            raw: GpuImage::null(vk::Format::R16_SFLOAT),
            output: GpuImage::null(vk::Format::R16_SFLOAT),
            output_access: Cell::new(ImageAccess::UNDEFINED),
            queries: vk::QueryPool::null(),
            timestamp_ms: f64::from(h.properties.limits.timestamp_period) * 1e-6,
        };
        match peers.fill(h, depth, normal) {
            Ok(()) => Ok(peers),
            Err(e) => {
                peers.destroy(&h.device);
                Err(e)
            }
        }
    }

    fn fill(&mut self, h: &Harness, depth: &GpuImage, normal: &GpuImage) -> Result<()> {
        let device = &h.device;
        self.sampler =
            unsafe { device.create_sampler(&vk::SamplerCreateInfo::default(), None) }.vk("vkCreateSampler")?;
        let bindings = [
            (vk::DescriptorType::UNIFORM_BUFFER, 1),
            (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1),
            (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1),
            (vk::DescriptorType::STORAGE_IMAGE, 1),
            (vk::DescriptorType::STORAGE_IMAGE, 1),
            // SAO's depth chain and blur scratch.
            (vk::DescriptorType::STORAGE_IMAGE, 1),
            (vk::DescriptorType::STORAGE_IMAGE, 1),
        ];
        let push = std::mem::size_of::<PeerPush>() as u32;
        let sampler = self.sampler;
        let pipeline = |spirv| ComputePipeline::new(device, spirv, &bindings, push, Some(sampler), &[]);
        let raw_shaders = [
            crate::shaders::PEER_BLIZZARD_COMP,
            crate::shaders::PEER_HBAO_COMP,
            crate::shaders::PEER_GTAO_COMP,
            crate::shaders::PEER_VAO_COMP,
            crate::shaders::PEER_SAO_COMP,
        ];
        for (pass, spirv) in self.raw_passes.iter_mut().zip(raw_shaders) {
            *pass = pipeline(spirv)?;
        }
        self.blur_pass = pipeline(crate::shaders::PEER_BLUR_COMP)?;
        self.sao_chain_passes[0] = pipeline(crate::shaders::PEER_SAO_DEPTH_COMP)?;
        self.sao_chain_passes[1] = pipeline(crate::shaders::PEER_SAO_MINIFY_COMP)?;
        self.sao_blur_passes[0] = pipeline(crate::shaders::PEER_SAO_BLUR_X_COMP)?;
        self.sao_blur_passes[1] = pipeline(crate::shaders::PEER_SAO_BLUR_Y_COMP)?;
        let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
        self.raw = h.create_image(vk::Format::R16_SFLOAT, depth.extent, usage)?;
        // Sampled too: a lit pass reads it (`record` with a FRAGMENT_SAMPLED output).
        self.output = h.create_image(vk::Format::R16_SFLOAT, depth.extent, usage | vk::ImageUsageFlags::SAMPLED)?;
        let atlas =
            vk::Extent2D { width: depth.extent.width + (depth.extent.width / 2).max(1), height: depth.extent.height };
        self.sao_depth = h.create_image(vk::Format::R32_SFLOAT, atlas, vk::ImageUsageFlags::STORAGE)?;
        self.sao_scratch = h.create_image(vk::Format::R16_SFLOAT, depth.extent, vk::ImageUsageFlags::STORAGE)?;
        // Per frame slot one set of each pass (the raw passes, the shared blur, SAO's chain and
        // blur passes): the pool's size follows from their own binding lists.
        let passes: Vec<&ComputePipeline> = (self.raw_passes.iter().chain([&self.blur_pass]))
            .chain(&self.sao_chain_passes)
            .chain(&self.sao_blur_passes)
            .collect();
        let per_pass: Vec<_> = passes.iter().map(|&p| (p, FRAME_SLOTS as u32)).collect();
        let mut pool = DescriptorPool::for_sets(device, &per_pass)?;
        let size = std::mem::size_of::<FrameConstants>() as u64;
        let image = |binding, ty, view, layout| ImageDescriptor { binding, array_element: 0, ty, view, layout };
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let storage = vk::DescriptorType::STORAGE_IMAGE;
        let read_only = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        let mut slots = Vec::with_capacity(FRAME_SLOTS);
        let made = (|| {
            for _ in 0..FRAME_SLOTS {
                let uniforms = HostBuffer::new(h, size, vk::BufferUsageFlags::UNIFORM_BUFFER)?;
                let null = vk::DescriptorSet::null();
                slots.push(FrameSlot {
                    uniforms,
                    raw_sets: [null; 5],
                    blur_set: null,
                    sao_chain_sets: [null; 2],
                    sao_blur_sets: [null; 2],
                    timed: Cell::new(false),
                });
                let slot = slots.last_mut().unwrap();
                let mut sets = [vk::DescriptorSet::null(); 10];
                for (set, pass) in sets.iter_mut().zip(&passes) {
                    *set = pool.allocate(device, pass)?;
                }
                for set in sets {
                    gpu::write_buffer_descriptor(
                        device,
                        set,
                        0,
                        vk::DescriptorType::UNIFORM_BUFFER,
                        slot.uniforms.buffer,
                        0,
                        size,
                    );
                    gpu::write_image_descriptors(
                        device,
                        set,
                        &[
                            image(1, sampled, depth.view, read_only),
                            image(2, sampled, normal.view, read_only),
                            image(3, storage, self.raw.view, vk::ImageLayout::GENERAL),
                            image(4, storage, self.output.view, vk::ImageLayout::GENERAL),
                            image(5, storage, self.sao_depth.view, vk::ImageLayout::GENERAL),
                            image(6, storage, self.sao_scratch.view, vk::ImageLayout::GENERAL),
                        ],
                    );
                }
                let [a, b, c, d, e, blur_set, chain_0, chain_1, blur_x, blur_y] = sets;
                (slot.raw_sets, slot.blur_set) = ([a, b, c, d, e], blur_set);
                (slot.sao_chain_sets, slot.sao_blur_sets) = ([chain_0, chain_1], [blur_x, blur_y]);
            }
            Ok::<(), Error>(())
        })();
        self.pool = pool;
        self.slots = slots;
        made?;
        let query_info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(QUERIES_PER_SLOT * FRAME_SLOTS as u32);
        self.queries = unsafe { device.create_query_pool(&query_info, None) }.vk("vkCreateQueryPool")?;
        Ok(())
    }

    /// Runs `peer`'s raw pass and the blur once (in frame slot 0, in a submission of its own);
    /// returns their GPU times in ms. The inputs must be in SHADER_READ_ONLY_OPTIMAL after their
    /// last writes were made visible (as the module leaves them); the output is left in GENERAL
    /// for [`PeerSsao::read_output`].
    pub fn run(&self, h: &Harness, fc: &FrameConstants, peer: Peer) -> Result<PeerTimes> {
        let frame = PeerFrame {
            frame_index: 0,
            constants: fc,
            peer,
            depth_access: ImageAccess::COMPUTE_SAMPLED,
            normal_access: ImageAccess::COMPUTE_SAMPLED,
            output_access: ImageAccess::COMPUTE_STORAGE,
        };
        h.one_shot(|cmd| self.record(&h.device, cmd, &frame))??;
        let ms = h.intervals_ms(self.queries, QUERIES_PER_SLOT as usize)?;
        Ok(PeerTimes { raw: ms[0], blur: ms[1] })
    }

    /// Records `frame.peer`'s passes into `cmd`, as the module records its own: the inputs go
    /// from their last access to compute sampled reads (where they are left), the output from
    /// its last reader to the passes and then to `frame.output_access`, and the frame's
    /// constants and timestamps go to its own slot. Records nothing on an error (a sample
    /// budget out of range, a frame index past [`FRAME_SLOTS`]).
    pub fn record(&self, device: &ash::Device, cmd: vk::CommandBuffer, frame: &PeerFrame) -> Result<Output> {
        let peer = frame.peer;
        let [count, steps] = peer.counts()?;
        let slot = self.slot(frame.frame_index)?;
        let method = match peer {
            Peer::Blizzard { .. } => 0,
            Peer::Hbao { .. } => 1,
            Peer::Gtao { .. } => 2,
            Peer::Vao { .. } => 3,
            Peer::Sao { .. } => 4,
        };
        slot.uniforms.write(device, gpu::as_bytes(frame.constants));
        let extent = self.output.extent;
        let push = PeerPush { extent: [extent.width, extent.height], count, steps };
        let first_query = frame.frame_index as u32 * QUERIES_PER_SLOT;
        let color = vk::ImageAspectFlags::COLOR;
        // Old contents are never read: discard them, after the last frame's passes and reader.
        let last_output = self.output_access.get();
        let last_pass = if last_output == ImageAccess::UNDEFINED { last_output } else { ImageAccess::COMPUTE_STORAGE };
        let discard = |access: ImageAccess| ImageAccess { layout: vk::ImageLayout::UNDEFINED, ..access };
        let to_storage = |image, from| gpu::image_barrier(image, color, discard(from), ImageAccess::COMPUTE_STORAGE);
        let [(depth, depth_aspect), (normal, normal_aspect)] = self.inputs;
        let stage = vk::PipelineStageFlags2::COMPUTE_SHADER;
        unsafe {
            device.cmd_reset_query_pool(cmd, self.queries, first_query, QUERIES_PER_SLOT);
            gpu::cmd_barriers(
                device,
                cmd,
                &[
                    gpu::image_barrier(depth, depth_aspect, frame.depth_access, ImageAccess::COMPUTE_SAMPLED),
                    gpu::image_barrier(normal, normal_aspect, frame.normal_access, ImageAccess::COMPUTE_SAMPLED),
                    to_storage(self.raw.image, last_pass),
                    to_storage(self.output.image, last_output),
                    to_storage(self.sao_depth.image, last_pass),
                    to_storage(self.sao_scratch.image, last_pass),
                ],
            );
            device.cmd_write_timestamp2(cmd, stage, self.queries, first_query);
            if let Peer::Sao { .. } = peer {
                self.record_sao_chain(device, cmd, slot, extent);
            }
            let raw_pass = &self.raw_passes[method];
            raw_pass.dispatch(device, cmd, slot.raw_sets[method], gpu::as_bytes(&push), extent, 8);
            device.cmd_write_timestamp2(cmd, stage, self.queries, first_query + 1);
            gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
            match peer {
                Peer::Sao { .. } => self.record_sao_blur(device, cmd, slot, &push, extent),
                _ => self.blur_pass.dispatch(device, cmd, slot.blur_set, gpu::as_bytes(&push), extent, 8),
            }
            device.cmd_write_timestamp2(cmd, stage, self.queries, first_query + 2);
            gpu::cmd_barriers(
                device,
                cmd,
                &[gpu::image_barrier(self.output.image, color, ImageAccess::COMPUTE_STORAGE, frame.output_access)],
            );
        }
        self.output_access.set(frame.output_access);
        slot.timed.set(true);
        Ok(Output { image: self.output.image, view: self.output.view, access: frame.output_access })
    }

    /// GPU times of the last record in `frame_index`, once its submission has finished; `None`
    /// before any record there or while it runs. Never waits.
    pub fn timings(&self, device: &ash::Device, frame_index: usize) -> Result<Option<PeerTimes>> {
        if !self.slot(frame_index)?.timed.get() {
            return Ok(None);
        }
        let mut stamps = [0u64; QUERIES_PER_SLOT as usize];
        let first = frame_index as u32 * QUERIES_PER_SLOT;
        match unsafe { device.get_query_pool_results(self.queries, first, &mut stamps, vk::QueryResultFlags::TYPE_64) }
        {
            Ok(()) => {}
            Err(vk::Result::NOT_READY) => return Ok(None),
            Err(result) => return Err(Error::Vulkan { call: "vkGetQueryPoolResults", result }),
        }
        let ms = |i: usize| stamps[i + 1].wrapping_sub(stamps[i]) as f64 * self.timestamp_ms;
        Ok(Some(PeerTimes { raw: ms(0), blur: ms(1) }))
    }

    fn slot(&self, frame_index: usize) -> Result<&FrameSlot> {
        self.slots
            .get(frame_index)
            .ok_or_else(|| Error::InvalidInput(format!("peer frame index {frame_index} >= {FRAME_SLOTS} frame slots")))
    }

    /// SAO's depth chain: level 0, then each coarser level from the one above, each pass's
    /// writes visible to the next (and to the raw pass after).
    fn record_sao_chain(&self, device: &ash::Device, cmd: vk::CommandBuffer, slot: &FrameSlot, extent: vk::Extent2D) {
        let storage = ImageAccess::COMPUTE_STORAGE;
        let [depth_pass, minify_pass] = &self.sao_chain_passes;
        let full = [extent.width, extent.height];
        let level_0 = PeerPush { extent: full, count: 0, steps: 0 };
        depth_pass.dispatch(device, cmd, slot.sao_chain_sets[0], gpu::as_bytes(&level_0), extent, 8);
        for level in 1..=sao::MAX_LEVEL as u32 {
            gpu::cmd_memory_barrier(device, cmd, storage, storage);
            let size = vk::Extent2D { width: (extent.width >> level).max(1), height: (extent.height >> level).max(1) };
            let push = PeerPush { extent: full, count: level, steps: 0 };
            minify_pass.dispatch(device, cmd, slot.sao_chain_sets[1], gpu::as_bytes(&push), size, 8);
        }
        gpu::cmd_memory_barrier(device, cmd, storage, storage);
    }

    /// SAO's separable blur: raw to scratch along x, scratch to output along y.
    fn record_sao_blur(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        slot: &FrameSlot,
        push: &PeerPush,
        extent: vk::Extent2D,
    ) {
        let [along_x, along_y] = &self.sao_blur_passes;
        along_x.dispatch(device, cmd, slot.sao_blur_sets[0], gpu::as_bytes(push), extent, 8);
        gpu::cmd_memory_barrier(device, cmd, ImageAccess::COMPUTE_STORAGE, ImageAccess::COMPUTE_STORAGE);
        along_y.dispatch(device, cmd, slot.sao_blur_sets[1], gpu::as_bytes(push), extent, 8);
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
            device.destroy_sampler(self.sampler, None);
        }
        self.pool.destroy(device);
        for slot in &self.slots {
            slot.uniforms.destroy(device);
        }
        self.raw.destroy(device);
        self.output.destroy(device);
        self.sao_depth.destroy(device);
        self.sao_scratch.destroy(device);
        let sao_passes = self.sao_chain_passes.iter().chain(&self.sao_blur_passes);
        for pass in self.raw_passes.iter().chain([&self.blur_pass]).chain(sao_passes) {
            pass.destroy(device);
        }
    }
}
