//! Ray-traced ground-truth AO on the CPU for exactly the texels of a G-buffer: the same
//! eye-space positions and normals the module reconstructs, the same definition
//! (AO = 1/pi * integral of rho(d) cos(theta) over the hemisphere, rho(d) = 1 - min(1, d^2/d_max^2)).
//! Cosine-weighted hemisphere rays limited to `d_max`, so each ray's estimate is just rho of its
//! hit distance (0 on a miss); the per-texel standard error comes with it. Triangles in a BVH
//! (`obvhs`), texels in parallel (`rayon`).
//!
//! [`HeightField`] traces the same rays (same texels, seeds and directions) against the depth
//! buffer instead of the scene: the best a screen-space method could do with what the screen
//! shows. Against it, a method's error is its estimator's; between it and the full trace lies
//! what the screen cannot show (hidden and off-screen geometry, thickness).

use super::raster::Mesh;
use crate::reference::CpuFrame;
use crate::reference::GBuffer;
use crate::Camera;
use glam::{Mat3, Mat4, Vec3};
use glam_bvh::Vec3A;
use obvhs::bvh2::Bvh2;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;

/// What the tracer needs to know.
#[derive(Clone, Copy, Debug)]
pub struct TraceSettings {
    /// d_max, scene units.
    pub radius: f32,
    /// Rays per texel.
    pub rays: u32,
    /// Seed of the sample sequence.
    pub seed: u64,
}

/// Per-texel ground truth.
#[derive(Clone, Debug)]
pub struct GroundTruth {
    /// Occlusion per texel (0 for sky).
    pub ao: Vec<f32>,
    /// Monte Carlo standard error of each texel's estimate.
    pub std_error: Vec<f32>,
    /// Rays per texel.
    pub rays: u32,
}

impl GroundTruth {
    /// Mean standard error over surface texels: the reference's own noise.
    pub fn mean_std_error(&self, surface: &[bool]) -> f64 {
        let (sum, n) = self
            .std_error
            .iter()
            .zip(surface)
            .filter(|(_, &s)| s)
            .fold((0.0f64, 0usize), |(s, n), (&e, _)| (s + f64::from(e), n + 1));
        if n == 0 {
            0.0
        } else {
            sum / n as f64
        }
    }
}

/// A mesh in a BVH, ready for rays.
pub struct Tracer {
    bvh: Bvh2,
    triangles: Vec<Triangle>,
    /// The scene's bounding-box diagonal, for the self-intersection offset.
    pub diagonal: f32,
}

fn to_bvh(v: Vec3) -> Vec3A {
    Vec3A::new(v.x, v.y, v.z)
}

impl Tracer {
    /// Builds the BVH of `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        let triangles: Vec<Triangle> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| Triangle {
                v0: to_bvh(mesh.positions[t[0] as usize]),
                v1: to_bvh(mesh.positions[t[1] as usize]),
                v2: to_bvh(mesh.positions[t[2] as usize]),
            })
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2_from_tris(
            &triangles,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let (lo, hi) = mesh.bounds();
        Self { bvh, triangles, diagonal: (hi - lo).length() }
    }

    /// Distance to the nearest hit along `dir` (unit) from `origin` in `[min, max]`, if any.
    pub fn hit_distance(&self, origin: Vec3, dir: Vec3, min: f32, max: f32) -> Option<f32> {
        let ray = Ray::new(to_bvh(origin), to_bvh(dir), min, max);
        let mut hit = RayHit::none();
        let found = self.bvh.ray_traverse(ray, &mut hit, |ray, id| {
            self.triangles[self.bvh.primitive_indices[id] as usize].intersect(ray)
        });
        found.then_some(hit.t)
    }

    /// Traces every surface texel of `gbuffer` (as `fc` reconstructs it) seen by `camera`.
    /// `progress` is called with the number of rows done.
    pub fn trace(
        &self,
        fc: &CpuFrame,
        gbuffer: &GBuffer,
        camera: &Camera,
        settings: TraceSettings,
        progress: &(dyn Fn(usize) + Sync),
    ) -> GroundTruth {
        let to_world = camera.view.inverse();
        trace_texels(gbuffer.width, gbuffer.height, settings, progress, |x, y, seed| {
            let Some((position, normal, skip)) = self.ray_origin(fc, gbuffer, to_world, [x as i32, y as i32]) else {
                return (0.0, 0.0);
            };
            cosine_rays(normal, seed, settings, |dir| self.hit_distance(position, dir, skip, settings.radius))
        })
    }

    /// The hit distance of every ray [`Tracer::trace`] casts, `rays` per texel in row order
    /// (texel-major), `f32::INFINITY` for a miss within d_max and for every ray of a sky texel:
    /// the same seeds and directions, so rho summed over a texel's distances over `rays` is its
    /// ground truth. For splitting the truth by the distance of the occluders.
    pub fn trace_hit_distances(
        &self,
        fc: &CpuFrame,
        gbuffer: &GBuffer,
        camera: &Camera,
        settings: TraceSettings,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Vec<f32> {
        let to_world = camera.view.inverse();
        let texels = each_texel(gbuffer.width, gbuffer.height, settings, progress, |x, y, seed| {
            let mut distances = Vec::with_capacity(settings.rays as usize);
            match self.ray_origin(fc, gbuffer, to_world, [x as i32, y as i32]) {
                None => distances.resize(settings.rays as usize, f32::INFINITY),
                Some((position, normal, skip)) => cosine_directions(normal, seed, settings.rays, |dir| {
                    distances.push(self.hit_distance(position, dir, skip, settings.radius).unwrap_or(f32::INFINITY));
                }),
            }
            distances
        });
        texels.into_iter().flatten().collect()
    }

    /// Where texel `p`'s rays start (world position, unit world normal) and the distance below
    /// which their hits are ignored; `None` for sky.
    fn ray_origin(&self, fc: &CpuFrame, gbuffer: &GBuffer, to_world: Mat4, p: [i32; 2]) -> Option<(Vec3, Vec3, f32)> {
        let (d, n) = gbuffer.texel(fc, p);
        if d == 0.0 {
            return None;
        }
        let position = to_world.transform_point3(fc.constants.eye_position(p, 1, d));
        let normal = (Mat3::from_mat4(to_world) * n).normalize();
        Some((position, normal, self_hit_distance(d, self.diagonal)))
    }
}

/// Traces every texel of a `width` x `height` image ([`each_texel`]): `texel(x, y, seed)`
/// returns its (AO, standard error).
fn trace_texels(
    width: u32,
    height: u32,
    settings: TraceSettings,
    progress: &(dyn Fn(usize) + Sync),
    texel: impl Fn(usize, usize, u64) -> (f32, f32) + Sync,
) -> GroundTruth {
    let (ao, std_error) = each_texel(width, height, settings, progress, texel).into_iter().unzip();
    GroundTruth { ao, std_error, rays: settings.rays }
}

/// Runs `texel(x, y, seed)` on every texel of a `width` x `height` image in parallel, a row at
/// a time, each with the texel's own ray seed, and returns the results in row order. Seeds are
/// hashed, not just offset: SplitMix streams whose seeds differ by a multiple of its increment
/// are the same stream shifted, and neighbours would correlate. `progress` is called with the
/// rows done.
fn each_texel<T: Send>(
    width: u32,
    height: u32,
    settings: TraceSettings,
    progress: &(dyn Fn(usize) + Sync),
    texel: impl Fn(usize, usize, u64) -> T + Sync,
) -> Vec<T> {
    let (w, h) = (width as usize, height as usize);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let rows: Vec<Vec<T>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let row =
                (0..w).map(|x| texel(x, y, SplitMix::mix(settings.seed ^ SplitMix::mix((y * w + x) as u64)))).collect();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            row
        })
        .collect();
    rows.into_iter().flatten().collect()
}

/// Rays start at the surface point itself, so distances are measured from it, and ignore hits
/// closer than the depth buffer's reconstruction error (which grows with eye depth) and the
/// scene's float precision: that is what keeps them off their own surface.
fn self_hit_distance(eye_depth: f32, diagonal: f32) -> f32 {
    1e-3 * eye_depth + 1e-6 * diagonal
}

/// (mean, standard error) of rho over cosine-weighted rays about `normal` (world space), `hit`
/// giving each unit direction's hit distance within d_max.
fn cosine_rays(normal: Vec3, seed: u64, settings: TraceSettings, hit: impl Fn(Vec3) -> Option<f32>) -> (f32, f32) {
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    let dmax = settings.radius;
    cosine_directions(normal, seed, settings.rays, |dir| {
        let rho = hit(dir).map_or(0.0, |t| 1.0 - (t * t / (dmax * dmax)).min(1.0));
        sum += f64::from(rho);
        sum2 += f64::from(rho) * f64::from(rho);
    });
    let n = f64::from(settings.rays);
    let mean = sum / n;
    let variance = (sum2 / n - mean * mean).max(0.0);
    (mean as f32, (variance / n).sqrt() as f32)
}

/// Calls `ray` with each of `rays` cosine-weighted unit directions about `normal` from `seed`.
fn cosine_directions(normal: Vec3, seed: u64, rays: u32, mut ray: impl FnMut(Vec3)) {
    let (tangent, bitangent) = normal.any_orthonormal_pair();
    let mut rng = SplitMix(seed);
    for _ in 0..rays {
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let (r, phi) = (u1.sqrt(), std::f32::consts::TAU * u2);
        ray(tangent * (r * phi.cos()) + bitangent * (r * phi.sin()) + normal * (1.0 - u1).max(0.0).sqrt());
    }
}

/// The G-buffer as a height field: each texel a planar patch (its eye position and normal)
/// with `thickness` of solid behind it, nothing else anywhere. Rays march it in eye space.
pub struct HeightField<'a> {
    fc: &'a CpuFrame,
    /// Eye depth (0 = sky) and eye-space normal per texel.
    texels: Vec<(f32, Vec3)>,
    width: i32,
    height: i32,
    /// Solid depth behind every visible surface, scene units.
    pub thickness: f32,
    /// March steps per ray over d_max (each hit then refined by bisection).
    pub steps: u32,
}

/// Bisection steps refining a march's hit.
const REFINE_STEPS: u32 = 5;

impl<'a> HeightField<'a> {
    /// The height field of `gbuffer` as `fc` reconstructs it.
    pub fn new(fc: &'a CpuFrame, gbuffer: &GBuffer, thickness: f32, steps: u32) -> Self {
        let (w, h) = (gbuffer.width as i32, gbuffer.height as i32);
        let texels = (0..w * h).map(|i| gbuffer.texel(fc, [i % w, i / w])).collect();
        Self { fc, texels, width: w, height: h, thickness, steps: steps.max(1) }
    }

    /// Whether eye-space point `e` lies inside the solid behind the depth buffer.
    fn inside(&self, e: Vec3) -> bool {
        let depth = -e.z;
        if depth <= 0.0 {
            return false;
        }
        let fc = self.fc;
        let ndc_x = (fc.constants.proj_00 * e.x + fc.constants.proj_20 * e.z) / depth;
        let ndc_y = (fc.constants.proj_11 * e.y + fc.constants.proj_21 * e.z) / depth;
        let q = [
            ((ndc_x * 0.5 + 0.5) * self.width as f32).floor() as i32,
            ((ndc_y * 0.5 + 0.5) * self.height as f32).floor() as i32,
        ];
        if q[0] < 0 || q[1] < 0 || q[0] >= self.width || q[1] >= self.height {
            return false;
        }
        let (d, n) = self.texels[(q[1] * self.width + q[0]) as usize];
        if d == 0.0 {
            return false;
        }
        // The texel's plane along the eye ray through `e` (the texel's depth where the plane
        // is seen edge-on): a plane seen at a slant then does not stair-step in front of its
        // own rays, and a texel far away, spanning a long stretch of depth, is not taken for
        // a wall at its centre's depth.
        let centre = fc.constants.eye_position(q, 1, d);
        let ray = e / depth;
        let plane = n.dot(centre) / n.dot(ray);
        let surface = if plane.is_finite() && plane > 0.0 { plane } else { d };
        depth > surface * (1.0 + 1e-4) && depth < surface + self.thickness
    }

    /// Distance to the first point inside the height field along `dir` from `origin` (eye
    /// space) in `[min, max]`, marched in `steps` jittered steps and refined by bisection.
    fn hit_distance(&self, origin: Vec3, dir: Vec3, min: f32, max: f32, jitter: f32) -> Option<f32> {
        let step = (max - min) / self.steps as f32;
        let mut before = min;
        for k in 0..self.steps {
            let t = min + (k as f32 + jitter) * step;
            if self.inside(origin + dir * t) {
                let (mut lo, mut hi) = (before, t);
                for _ in 0..REFINE_STEPS {
                    let mid = 0.5 * (lo + hi);
                    if self.inside(origin + dir * mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(hi);
            }
            before = t;
        }
        None
    }

    /// Traces every surface texel with the rays [`Tracer::trace`] casts for the same settings
    /// (same seeds and directions, so the two references' difference is not Monte Carlo
    /// noise), against the height field. `progress` is called with the number of rows done.
    pub fn trace(&self, camera: &Camera, settings: TraceSettings, progress: &(dyn Fn(usize) + Sync)) -> GroundTruth {
        let w = self.width as usize;
        let rotate = Mat3::from_mat4(camera.view.inverse());
        let to_eye = Mat3::from_mat4(camera.view);
        trace_texels(self.width as u32, self.height as u32, settings, progress, |x, y, seed| {
            let (d, n) = self.texels[y * w + x];
            if d == 0.0 {
                return (0.0, 0.0);
            }
            let eye = self.fc.constants.eye_position([x as i32, y as i32], 1, d);
            // The ray tracer's scene diagonal is not known here; its part of the offset is a
            // millionth of the scene, below the march's resolution.
            let skip = self_hit_distance(d, 0.0);
            let world_normal = (rotate * n).normalize();
            cosine_rays(world_normal, seed, settings, |dir| {
                let jitter = (SplitMix::mix(u64::from(dir.x.to_bits()) << 32 | u64::from(dir.y.to_bits())) >> 40)
                    as f32
                    / (1u64 << 24) as f32;
                self.hit_distance(eye, to_eye * dir, skip, settings.radius, jitter)
            })
        })
    }
}

/// A small, fast, deterministic generator (SplitMix64) for the sample sequence.
struct SplitMix(u64);

impl SplitMix {
    fn mix(mut z: u64) -> u64 {
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        (Self::mix(self.0) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The ground truth for `key` from `dir` if it was traced before, else `trace()`d and stored
/// there (`gt-<hash>.exr`, `gt-<hash>-error.exr` and the key in `gt-<hash>.txt`). The key must
/// name everything the result depends on: scene, camera, size, radius, rays. Returns whether
/// it came from the cache.
pub fn load_or_trace(
    dir: &std::path::Path,
    key: &str,
    width: u32,
    height: u32,
    rays: u32,
    trace: impl FnOnce() -> GroundTruth,
) -> Result<(GroundTruth, bool), super::output::OutputError> {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    key.hash(&mut hasher);
    let stem = format!("gt-{:016x}", hasher.finish());
    let (ao_path, se_path, key_path) =
        (dir.join(format!("{stem}.exr")), dir.join(format!("{stem}-error.exr")), dir.join(format!("{stem}.txt")));
    if std::fs::read_to_string(&key_path).is_ok_and(|k| k == key) {
        let (w, h, ao) = super::output::read_exr_gray(&ao_path)?;
        let (_, _, std_error) = super::output::read_exr_gray(&se_path)?;
        if (w, h) == (width, height) && std_error.len() == ao.len() {
            return Ok((GroundTruth { ao, std_error, rays }, true));
        }
    }
    let gt = trace();
    let io = |path: &std::path::Path| {
        let path = path.display().to_string();
        move |source| super::output::OutputError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    super::output::write_exr_gray(&ao_path, width, height, &gt.ao)?;
    super::output::write_exr_gray(&se_path, width, height, &gt.std_error)?;
    std::fs::write(&key_path, key).map_err(io(&key_path))?;
    Ok((gt, false))
}
