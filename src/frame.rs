//! What the engine hands in each frame, and the constants the shaders see (`glsl/common.glsl`).

use crate::error::{Error, Result};
use crate::gpu::ImageAccess;
use crate::settings::{DepthConvention, HistoryTaps, NormalSpace, OutputValue, Settings};
use ash::vk;
use glam::{DMat4, Mat4};

/// A camera: right-handed view matrix (world to eye, looking down -z) and a Vulkan perspective
/// projection (any depth range convention, finite or infinite far plane, off-centre allowed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World to eye space.
    pub view: Mat4,
    /// Eye to clip space; must be a perspective projection with `clip.w = -z_eye`.
    pub projection: Mat4,
}

/// One of the engine's input images for this frame.
#[derive(Clone, Copy, Debug)]
pub struct InputImage {
    /// The image (for the barrier).
    pub image: vk::Image,
    /// A view of its first mip and layer; the module samples it with its own nearest sampler.
    pub view: vk::ImageView,
    /// Its format (must match what the module was created for).
    pub format: vk::Format,
    /// Its extent (must be the module's [`crate::Config::extent`]: the module reads every
    /// texel of it and refuses a mismatch rather than read out of bounds).
    pub extent: vk::Extent2D,
    /// The state the engine last used it in; the module places the barrier from there.
    pub last_access: ImageAccess,
}

/// Everything the engine hands in for one frame.
#[derive(Clone, Copy, Debug)]
pub struct FrameInputs {
    /// Slot of the frame in flight, `0..frames_in_flight`. The GPU must be done with the last
    /// submission that used this slot (the engine's usual fence wait) before `record` is called.
    pub frame_index: usize,
    /// The depth buffer.
    pub depth: InputImage,
    /// The normal buffer; `None` when the engine has none: the module then reconstructs
    /// normals from depth (the module must have been created with `normal_format: None`).
    pub normal: Option<InputImage>,
    /// This frame's camera.
    pub camera: Camera,
    /// Last frame's camera; `None` discards the history (a camera cut).
    pub previous_camera: Option<Camera>,
}

/// The perspective terms the shaders reconstruct eye space from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// P\[0\]\[0\], P\[1\]\[1\], P\[2\]\[0\], P\[2\]\[1\] (column, row).
    pub scale_offset: [f32; 4],
    /// P\[2\]\[2\], P\[3\]\[2\].
    pub depth: [f32; 2],
}

impl Projection {
    /// Extracts the terms, refusing matrices that are not a right-handed perspective.
    pub fn from_matrix(p: &Mat4) -> Result<Self> {
        let c = p.to_cols_array_2d();
        let perspective = c[2][3] == -1.0
            && c[3][3] == 0.0
            && c[0][3] == 0.0
            && c[1][3] == 0.0
            && c[0][0] != 0.0
            && c[1][1] != 0.0
            && c[3][2] != 0.0
            && c.iter().flatten().all(|v| v.is_finite());
        if !perspective {
            return Err(Error::InvalidInput(
                "the projection must be a finite right-handed perspective matrix (P[2][3] = -1, P[3][3] = 0)".into(),
            ));
        }
        Ok(Self { scale_offset: [c[0][0], c[1][1], c[2][0], c[2][1]], depth: [c[2][2], c[3][2]] })
    }
}

/// Mirrors `uniform Frame` of `glsl/common.glsl` (std140): the two matrices, then one scalar
/// per quantity in rows of four. `tests/interface.rs` fails when the two disagree in order,
/// offset or type: a new constant is a field here, its line there and its use. Only what a shader or the CPU reference reads at run time; the
/// options compiled into the pipelines are [`crate::passes::ShaderVariant`]'s.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameConstants {
    /// Current eye space to previous clip space (column-major); identity without history.
    pub reproject: [[f32; 4]; 4],
    /// The engine's normal space to eye space (column-major, upper 3x3 used).
    pub normal_to_view: [[f32; 4]; 4],
    /// Projection P\[0\]\[0\] (column, row): x scale.
    pub proj_00: f32,
    /// Projection P\[1\]\[1\]: y scale.
    pub proj_11: f32,
    /// Projection P\[2\]\[0\]: x offset (off-centre projections).
    pub proj_20: f32,
    /// Projection P\[2\]\[1\]: y offset.
    pub proj_21: f32,
    /// Projection P\[2\]\[2\]: eye depth is `proj_32 / (raw + proj_22)`.
    pub proj_22: f32,
    /// Projection P\[3\]\[2\].
    pub proj_32: f32,
    /// The depth-buffer value of sky (1 standard, 0 reverse).
    pub sky_depth: f32,
    /// Full-resolution height, pixels.
    pub height: f32,
    /// 1 / full-resolution width, per pixel.
    pub inv_width: f32,
    /// 1 / full-resolution height, per pixel.
    pub inv_height: f32,
    /// Radius of influence d_max, eye units ([`Settings::radius`]).
    pub radius: f32,
    /// Cap of the projected radius r_max, pixels of the level ([`Settings::r_max`]).
    pub max_radius_pixels: f32,
    /// Spread of the four children's depths up to which a downsample averages the middle two
    /// (above it, it keeps the second nearest), eye units ([`Settings::depth_threshold`] times
    /// the radius).
    pub depth_threshold: f32,
    /// Exponent t_z of the bilateral depth weight ([`Settings::depth_exponent`]).
    pub depth_exponent: f32,
    /// Exponent t_n of the bilateral normal weight ([`Settings::normal_exponent`]).
    pub normal_exponent: f32,
    /// Scale of depth differences in the bilateral weight, per eye unit
    /// ([`Settings::depth_difference_scale`] over the radius).
    pub depth_difference_scale: f32,
    /// Offset of the bilateral normal weight ([`Settings::normal_offset`]).
    pub normal_offset: f32,
    /// Weight of the reprojected history in [0, 1) ([`Settings::temporal_weight`]).
    pub history_weight: f32,
    /// 1 when last frame's history may be read, else 0.
    pub history_valid: u32,
    /// Relative eye-depth difference up to which a history texel is accepted
    /// ([`Settings::temporal_depth_tolerance`]).
    pub history_depth_tolerance: f32,
    /// 1 when the output is accessibility (1 - occlusion), 0 for occlusion.
    pub output_accessibility: u32,
    /// Which history texels the temporal filter reads: 0 the nearest, 1 the depth-aware
    /// bilinear footprint ([`Settings::history_taps`]).
    pub history_taps: u32,
    /// Cosine and sine of this frame's rotation of the finest Poisson disk
    /// ([`Settings::rotate_samples`]; 1, 0 otherwise).
    pub sample_rotation: [f32; 2],
    /// This frame's flip of the interleaved parities, x in bit 0, y in bit 1
    /// ([`Settings::rotate_samples`]; 0 otherwise).
    pub grid_phase: u32,
    /// Pads the last row to 16 bytes.
    pub padding: [u32; 3],
}

/// Where a frame stands in the module's sequence of frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSequence {
    /// Whether last frame's history may be used.
    pub history_valid: bool,
    /// Frames the module recorded before this one (wrapping): picks the sample rotation.
    pub number: u32,
}

impl FrameSequence {
    /// A module's first frame.
    #[cfg(feature = "harness")]
    pub const FIRST: Self = Self { history_valid: false, number: 0 };
}

/// The rotation of the finest Poisson disk in frame `number`, radians: multiples of the golden
/// angle, so that every run of consecutive frames spreads its rotations evenly over the circle
/// (the gaps between n of them take at most three lengths, the largest under 2.7 x 2 pi / n).
pub fn sample_rotation(number: u32) -> f64 {
    let golden_angle = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (f64::from(number) * golden_angle).rem_euclid(std::f64::consts::TAU)
}

impl FrameConstants {
    /// The constants for one frame at `sequence`.
    pub fn new(settings: &Settings, extent: vk::Extent2D, inputs: &FrameInputs, sequence: FrameSequence) -> Result<Self> {
        let projection = Projection::from_matrix(&inputs.camera.projection)?;
        check_view(&inputs.camera.view, "camera")?;
        let sky_depth = match settings.depth {
            DepthConvention::Standard => 1.0,
            DepthConvention::Reverse => 0.0,
        };
        let (w, h) = (extent.width as f32, extent.height as f32);
        let (reproject, temporal_on) = match (settings.temporal_weight, inputs.previous_camera) {
            (Some(_), Some(prev)) if sequence.history_valid => {
                Projection::from_matrix(&prev.projection)?;
                check_view(&prev.view, "previous camera")?;
                (reprojection(&inputs.camera, &prev), true)
            }
            _ => (Mat4::IDENTITY, false),
        };
        let normal_to_view = match settings.normals {
            NormalSpace::View => Mat4::IDENTITY,
            NormalSpace::World => {
                let r = glam::Mat3::from_mat4(inputs.camera.view);
                Mat4::from_mat3(r)
            }
        };
        let rotate = settings.rotate_samples && settings.temporal_weight.is_some();
        let (sample_rotation, grid_phase) = if rotate {
            let angle = sample_rotation(sequence.number);
            ([angle.cos() as f32, angle.sin() as f32], sequence.number % 4)
        } else {
            ([1.0, 0.0], 0)
        };
        let [proj_00, proj_11, proj_20, proj_21] = projection.scale_offset;
        let [proj_22, proj_32] = projection.depth;
        Ok(Self {
            reproject: reproject.to_cols_array_2d(),
            normal_to_view: normal_to_view.to_cols_array_2d(),
            proj_00,
            proj_11,
            proj_20,
            proj_21,
            proj_22,
            proj_32,
            sky_depth,
            height: h,
            inv_width: 1.0 / w,
            inv_height: 1.0 / h,
            radius: settings.radius,
            max_radius_pixels: settings.r_max,
            depth_threshold: settings.depth_threshold * settings.radius,
            depth_exponent: settings.depth_exponent,
            normal_exponent: settings.normal_exponent,
            depth_difference_scale: settings.depth_difference_scale / settings.radius,
            normal_offset: settings.normal_offset,
            history_weight: settings.temporal_weight.unwrap_or(0.0),
            history_valid: u32::from(temporal_on),
            history_depth_tolerance: settings.temporal_depth_tolerance,
            output_accessibility: u32::from(settings.output == OutputValue::Accessibility),
            history_taps: match settings.history_taps {
                HistoryTaps::Nearest => 0,
                HistoryTaps::DepthBilinear => 1,
            },
            sample_rotation,
            grid_phase,
            padding: [0; 3],
        })
    }

    /// Projected radius of influence in texels of a level of `scale` at eye depth `d`, capped
    /// at r_max (`projected_radius()` of `glsl/common.glsl`).
    pub fn projected_radius(&self, d: f32, scale: u32) -> f32 {
        let pixels_per_unit = 0.5 * self.height / scale as f32 * self.proj_11.abs() / d;
        self.max_radius_pixels.min(self.radius * pixels_per_unit)
    }

    /// The eye depth up to which the projected radius at a level of scale `scale` reaches
    /// `texels`, taken a thousandth short of it so that rounding leaves out no texel whose
    /// radius reaches `texels`; 0 where the cap keeps every radius below it.
    pub fn reach_depth(&self, scale: u32, texels: f32) -> f32 {
        let short = texels * (1.0 - 1e-3);
        if short > self.max_radius_pixels {
            return 0.0;
        }
        self.radius * 0.5 * self.height / scale as f32 * self.proj_11.abs() / short
    }

    #[cfg(feature = "harness")]
    /// Eye depth of a depth-buffer value (0 for sky); the reference of `eye_depth()`.
    pub fn eye_depth(&self, raw: f32) -> f32 {
        if raw == self.sky_depth {
            return 0.0;
        }
        let d = self.proj_32 / (raw + self.proj_22);
        if d > 0.0 && d < 3.0e38 {
            d
        } else {
            0.0
        }
    }

    #[cfg(feature = "harness")]
    /// Eye position of the centre of texel `p` of a level of `scale`; the reference of
    /// `eye_position()`.
    pub fn eye_position(&self, p: [i32; 2], scale: u32, d: f32) -> glam::Vec3 {
        let u = (p[0] as f32 + 0.5) * scale as f32 * self.inv_width;
        let v = (p[1] as f32 + 0.5) * scale as f32 * self.inv_height;
        let (nx, ny) = (u * 2.0 - 1.0, v * 2.0 - 1.0);
        glam::Vec3::new(d * (nx + self.proj_20) / self.proj_00, d * (ny + self.proj_21) / self.proj_11, -d)
    }
}

/// Refuses a view matrix that is not finite or not invertible: the module rotates normals and
/// reprojects the history with it.
fn check_view(view: &Mat4, which: &str) -> Result<()> {
    let det = view.determinant();
    if view.is_finite() && det.is_finite() && det.abs() > 1e-30 {
        Ok(())
    } else {
        Err(Error::InvalidInput(format!("the {which}'s view matrix is not finite and invertible (determinant {det})")))
    }
}

/// Current eye space to previous clip space, composed in double precision so that cameras far
/// from the origin (large translations that cancel) keep their precision.
pub fn reprojection(current: &Camera, previous: &Camera) -> Mat4 {
    let cur_view = DMat4::from_cols_array(&current.view.to_cols_array().map(f64::from));
    let prev_view = DMat4::from_cols_array(&previous.view.to_cols_array().map(f64::from));
    let prev_proj = DMat4::from_cols_array(&previous.projection.to_cols_array().map(f64::from));
    let m = prev_proj * (prev_view * cur_view.inverse());
    Mat4::from_cols_array(&m.to_cols_array().map(|v| v as f32))
}

/// Mirrors `uniform Level` of `glsl/level_push.glsl`: per-dispatch push constants.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LevelPush {
    /// Extent of the level written.
    pub dst_extent: [u32; 2],
    /// Extent of the level read (the finer one for the downsample, the coarser one otherwise).
    pub src_extent: [u32; 2],
    /// 2^level.
    pub scale: u32,
    /// 1 when a coarser level is upsampled.
    pub coarser: u32,
    /// Eye depth up to which a texel of the level can take a sample that adds to its AO (0:
    /// none; [`FrameConstants::reach_depth`]), for the downsample's tile list and the blur.
    pub reach_depth: f32,
}

impl LevelPush {
    /// The downsample writing `level` (extent `dst`) from the finer level (extent `src`).
    pub fn downsample(level: usize, dst: (u32, u32), src: (u32, u32)) -> Self {
        Self {
            dst_extent: [dst.0, dst.1],
            src_extent: [src.0, src.1],
            scale: 1 << level,
            coarser: 0,
            reach_depth: 0.0,
        }
    }

    /// The AO pass of `level` (extent `dst`), upsampling the coarser level if there is one.
    pub fn ao(level: usize, dst: (u32, u32), coarser: Option<(u32, u32)>) -> Self {
        let src = coarser.unwrap_or((1, 1));
        Self {
            dst_extent: [dst.0, dst.1],
            src_extent: [src.0, src.1],
            scale: 1 << level,
            coarser: u32::from(coarser.is_some()),
            reach_depth: 0.0,
        }
    }

    /// This push with the level's reach depth.
    pub fn reaching(self, reach_depth: f32) -> Self {
        Self { reach_depth, ..self }
    }
}

const _: () = assert!(std::mem::size_of::<FrameConstants>() == 2 * 64 + 7 * 16);
const _: () = assert!(std::mem::size_of::<LevelPush>() == 28);

/// The eye-space reconstruction, the projected radius and the reprojection against their
/// written definitions: each expected value comes from projecting points with the camera's own
/// glam matrices (or from hand arithmetic), never from the function under test.
#[cfg(all(test, feature = "harness"))]
mod tests {
    use super::*;
    use crate::reference::settings_with;
    use glam::{Vec3, Vec4};

    fn image(format: vk::Format, w: u32, h: u32) -> InputImage {
        InputImage {
            image: vk::Image::null(),
            view: vk::ImageView::null(),
            format,
            extent: vk::Extent2D { width: w, height: h },
            last_access: ImageAccess::UNDEFINED,
        }
    }

    /// The constants of a frame of `w` x `h` with `camera` (and `previous`, history valid).
    fn constants(settings: &Settings, camera: Camera, previous: Option<Camera>, w: u32, h: u32) -> FrameConstants {
        let inputs = FrameInputs {
            frame_index: 0,
            depth: image(vk::Format::D32_SFLOAT, w, h),
            normal: Some(image(vk::Format::R16G16B16A16_SFLOAT, w, h)),
            camera,
            previous_camera: previous,
        };
        let sequence = FrameSequence { history_valid: previous.is_some(), number: 0 };
        FrameConstants::new(settings, vk::Extent2D { width: w, height: h }, &inputs, sequence).unwrap()
    }

    /// A TAA-style jitter: the projection followed by a shift of (jx, jy) pixels of a `w` x `h`
    /// image in normalised device coordinates.
    fn jittered(projection: Mat4, jx: f32, jy: f32, w: u32, h: u32) -> Mat4 {
        Mat4::from_translation(Vec3::new(2.0 * jx / w as f32, 2.0 * jy / h as f32, 0.0)) * projection
    }

    fn reverse_finite(fov: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
        let f = 1.0 / (0.5 * fov).tan();
        Mat4::from_cols(
            Vec4::new(f / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, f, 0.0, 0.0),
            Vec4::new(0.0, 0.0, near / (far - near), -1.0),
            Vec4::new(0.0, 0.0, near * far / (far - near), 0.0),
        )
    }

    /// Projections of every kind the contract allows, for a `w` x `h` image, with their depth
    /// convention.
    fn projections(w: u32, h: u32) -> Vec<(&'static str, Mat4, DepthConvention)> {
        let aspect = w as f32 / h as f32;
        let standard = Mat4::perspective_rh(1.0, aspect, 0.1, 100.0);
        vec![
            ("standard", standard, DepthConvention::Standard),
            ("standard, jittered", jittered(standard, 0.37, -0.21, w, h), DepthConvention::Standard),
            ("reverse finite", reverse_finite(0.8, aspect, 0.05, 500.0), DepthConvention::Reverse),
            (
                "reverse infinite, jittered",
                jittered(Mat4::perspective_infinite_reverse_rh(1.2, aspect, 0.1), -0.45, 0.3, w, h),
                DepthConvention::Reverse,
            ),
        ]
    }

    const EXTENTS: [(u32, u32); 3] = [(64, 64), (96, 64), (40, 72)];

    #[test]
    fn eye_position_and_depth_invert_the_projection_at_every_texel_centre() {
        for (w, h) in EXTENTS {
            for (name, projection, depth) in projections(w, h) {
                let s = settings_with(|s| s.depth = depth);
                let camera = Camera { view: Mat4::IDENTITY, projection };
                let fc = constants(&s, camera, None, w, h);
                for scale in [1u32, 2, 8] {
                    for (p, d) in [([0, 0], 0.7f32), ([3, 5], 2.5), ([w as i32 / scale as i32 - 1, 1], 11.0)] {
                        let pos = fc.eye_position(p, scale, d);
                        assert!((pos.z + d).abs() <= 1e-6 * d, "{name}: z {} at depth {d}", pos.z);
                        // The point projects onto the centre of texel p of the level of `scale`,
                        // in Vulkan's viewport mapping ((ndc + 1) / 2 * extent, y down).
                        let clip = projection * pos.extend(1.0);
                        let ndc = clip.truncate() / clip.w;
                        let px = (ndc.x + 1.0) * 0.5 * w as f32 / scale as f32;
                        let py = (ndc.y + 1.0) * 0.5 * h as f32 / scale as f32;
                        let (ex, ey) = (p[0] as f32 + 0.5, p[1] as f32 + 0.5);
                        assert!(
                            (px - ex).abs() < 1e-3 && (py - ey).abs() < 1e-3,
                            "{name} {w}x{h}, scale {scale}, texel {p:?}: projects to ({px}, {py})"
                        );
                        // The depth-buffer value the projection writes there reads back as d.
                        let back = fc.eye_depth(ndc.z);
                        assert!((back - d).abs() <= 2e-4 * d, "{name}: depth {d} reads back as {back}");
                    }
                }
                let sky = if depth == DepthConvention::Standard { 1.0 } else { 0.0 };
                assert_eq!(fc.eye_depth(sky), 0.0, "{name}: sky");
            }
        }
    }

    #[test]
    fn eye_position_matches_hand_arithmetic_off_centre() {
        // P00 = 2, P11 = 3, P20 = 0.5, P21 = -0.25 on a 4 x 2 image. Texel (3, 1) at depth 2:
        // u = 3.5 / 4, v = 1.5 / 2, ndc (0.75, 0.5); x = 2 (0.75 + 0.5) / 2, y = 2 (0.5 - 0.25) / 3.
        let projection = Mat4::from_cols(
            Vec4::new(2.0, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 3.0, 0.0, 0.0),
            Vec4::new(0.5, -0.25, -1.0, -1.0),
            Vec4::new(0.0, 0.0, -0.2, 0.0),
        );
        let fc = constants(&Settings::default(), Camera { view: Mat4::IDENTITY, projection }, None, 4, 2);
        let pos = fc.eye_position([3, 1], 1, 2.0);
        assert!((pos - Vec3::new(1.25, 1.0 / 6.0, -2.0)).length() < 1e-6, "{pos}");
        // Depth: d = P32 / (raw + P22) = -0.2 / (raw - 1): raw 0.9 is depth 2.
        assert!((fc.eye_depth(0.9) - 2.0).abs() < 1e-5, "{}", fc.eye_depth(0.9));
        // Level of scale 2: texel (1, 0) is centred on the full-resolution point (3, 1), the
        // corner its four children share: ndc (0.5, 0), x = 2 (0.5 + 0.5) / 2, y = 2 (0 - 0.25) / 3.
        let coarse = fc.eye_position([1, 0], 2, 2.0);
        assert!((coarse - Vec3::new(1.0, -1.0 / 6.0, -2.0)).length() < 1e-6, "{coarse}");
    }

    /// The radius d_max projected at eye depth d: the pixels between two points d_max apart
    /// across the view at that depth, measured by projecting them, in texels of the level.
    fn measured_radius(projection: Mat4, h: u32, d: f32, d_max: f32, scale: u32) -> f32 {
        let pixel_y = |p: Vec3| {
            let clip = projection * p.extend(1.0);
            (clip.y / clip.w + 1.0) * 0.5 * h as f32
        };
        (pixel_y(Vec3::new(0.2, 0.1 + d_max, -d)) - pixel_y(Vec3::new(0.2, 0.1, -d))).abs() / scale as f32
    }

    /// Frame constants over every extent, projection and depth convention, each with three radii
    /// and caps, for the tests of the projected radius: (label, height, projection, d_max,
    /// r_max, constants).
    fn radius_cases() -> Vec<(String, u32, Mat4, f32, f32, FrameConstants)> {
        let mut cases = Vec::new();
        for (w, h) in EXTENTS {
            for (name, projection, depth) in projections(w, h) {
                for (radius, r_max) in [(1.0, 8.0), (0.3, 5.0), (2.5, 3.0)] {
                    let s = settings_with(|s| {
                        s.depth = depth;
                        s.radius = radius;
                        s.r_max = r_max;
                    });
                    let fc = constants(&s, Camera { view: Mat4::IDENTITY, projection }, None, w, h);
                    cases.push((format!("{name} {w}x{h}, d_max {radius}, r_max {r_max}"), h, projection, radius, r_max, fc));
                }
            }
        }
        cases
    }

    /// Every depth whose radius on screen reaches `texels` lies within the reach depth, and a
    /// little beyond it the radius falls short of them (which is what lets the samples pass
    /// skip those texels); 0 where the cap keeps every radius below them.
    #[test]
    fn the_reach_depth_is_where_the_measured_radius_falls_to_the_given_texels() {
        for (case, h, projection, radius, r_max, fc) in radius_cases() {
            for scale in [2u32, 4, 16] {
                for texels in [1.0f32, 2f32.sqrt(), 10f32.sqrt(), 18f32.sqrt()] {
                    let reach = fc.reach_depth(scale, texels);
                    let label = format!("{case}, scale {scale}, {texels} texels");
                    if texels > r_max {
                        assert_eq!(reach, 0.0, "{label}: the cap is below the texels");
                        continue;
                    }
                    // The radius on screen falls as 1 / depth: it is `texels` at this depth.
                    let exact = measured_radius(projection, h, 1.0, radius, scale) / texels;
                    assert!(exact <= reach && reach <= 1.0011 * exact, "{label}: reach {reach}, exact {exact}");
                    let beyond = fc.projected_radius(1.0001 * reach, scale);
                    assert!(beyond < texels, "{label}: the radius {beyond} beyond the reach depth");
                }
            }
        }
    }

    #[test]
    fn projected_radius_is_the_radius_measured_on_screen_capped_at_r_max() {
        for (case, h, projection, radius, r_max, fc) in radius_cases() {
            for scale in [1u32, 2, 4, 16] {
                for d in [0.5f32, 3.0, 40.0] {
                    let want = measured_radius(projection, h, d, radius, scale).min(r_max);
                    let got = fc.projected_radius(d, scale);
                    assert!((got - want).abs() <= 1e-4 * want.max(1.0), "{case}, scale {scale}, depth {d}: {got} != {want}");
                }
            }
        }
        // By hand: 64 texels high, P11 = 2, d_max 1 at depth 4: 0.5 * 64 * 2 / 4 = 16 texels at
        // full resolution, 4 at scale 4; capped at 8.
        let s = settings_with(|s| s.r_max = 8.0);
        let projection = Mat4::from_cols(
            Vec4::new(1.0, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 2.0, 0.0, 0.0),
            Vec4::new(0.0, 0.0, -1.0, -1.0),
            Vec4::new(0.0, 0.0, -0.2, 0.0),
        );
        let fc = constants(&s, Camera { view: Mat4::IDENTITY, projection }, None, 128, 64);
        assert_eq!(fc.projected_radius(4.0, 4), 4.0);
        assert_eq!(fc.projected_radius(4.0, 1), 8.0);
    }

    #[test]
    fn the_reprojection_maps_current_eye_space_to_the_previous_cameras_clip_space() {
        let (w, h) = (96, 64);
        let aspect = w as f32 / h as f32;
        let current = Camera {
            view: Mat4::look_at_rh(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, Vec3::Y),
            projection: jittered(Mat4::perspective_rh(1.0, aspect, 0.1, 100.0), 0.3, -0.4, w, h),
        };
        let previous = Camera {
            view: Mat4::look_at_rh(Vec3::new(1.4, 1.9, 4.6), Vec3::new(0.2, 0.1, -0.1), Vec3::Y),
            projection: jittered(Mat4::perspective_rh(1.0, aspect, 0.1, 100.0), -0.2, 0.45, w, h),
        };
        let m = reprojection(&current, &previous);
        let fc = constants(&Settings::default(), current, Some(previous), w, h);
        assert_eq!(fc.reproject, m.to_cols_array_2d(), "the frame's constants carry the reprojection");
        assert_eq!(fc.history_valid, 1);
        for world in [Vec3::ZERO, Vec3::new(1.0, 0.5, -2.0), Vec3::new(-1.5, 0.0, 1.0), Vec3::new(0.3, 1.2, 2.0)] {
            let eye = current.view.transform_point3(world);
            let want = previous.projection * previous.view * world.extend(1.0);
            let got = m * eye.extend(1.0);
            let (want_ndc, got_ndc) = (want.truncate() / want.w, got.truncate() / got.w);
            assert!((got.w - want.w).abs() <= 1e-5 * want.w, "{world}: w {} != {}", got.w, want.w);
            assert!((got_ndc - want_ndc).length() < 1e-5, "{world}: ndc {got_ndc} != {want_ndc}");
        }
        // A static camera reprojects onto itself; without history (or temporal filter) the
        // matrix is the identity and history is off.
        let m = reprojection(&current, &current);
        let eye = Vec3::new(0.4, -0.3, -3.0);
        let clip = m * eye.extend(1.0);
        let want = current.projection * eye.extend(1.0);
        assert!((clip - want).length() < 1e-5, "{clip} != {want}");
        let fc = constants(&Settings::default(), current, None, w, h);
        assert_eq!((fc.reproject, fc.history_valid), (Mat4::IDENTITY.to_cols_array_2d(), 0));
        let off = settings_with(|s| s.temporal_weight = None);
        let fc = constants(&off, current, Some(previous), w, h);
        assert_eq!((fc.reproject, fc.history_valid), (Mat4::IDENTITY.to_cols_array_2d(), 0));
    }
}
