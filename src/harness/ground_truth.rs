//! Ray-traced ground-truth AO on the CPU for exactly the texels of a G-buffer: the same
//! eye-space positions and normals the module reconstructs, the same definition
//! (AO = 1/pi * integral of rho(d) cos(theta) over the hemisphere, rho(d) = 1 - min(1, d^2/d_max^2)).
//! Cosine-weighted hemisphere rays limited to `d_max`, so each ray's estimate is just rho of its
//! hit distance (0 on a miss); the per-texel standard error comes with it. Triangles in a BVH
//! (`obvhs`), texels in parallel (`rayon`).

use super::raster::Mesh;
use crate::frame::FrameConstants;
use crate::reference::GBuffer;
use crate::Camera;
use glam::{Mat3, Vec3};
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
        fc: &FrameConstants,
        gbuffer: &GBuffer,
        camera: &Camera,
        settings: TraceSettings,
        progress: &(dyn Fn(usize) + Sync),
    ) -> GroundTruth {
        let (w, h) = (gbuffer.width as usize, gbuffer.height as usize);
        let to_world = camera.view.inverse();
        let rotate = Mat3::from_mat4(to_world);
        let done = std::sync::atomic::AtomicUsize::new(0);
        let rows: Vec<Vec<(f32, f32)>> = (0..h)
            .into_par_iter()
            .map(|y| {
                let row = (0..w)
                    .map(|x| {
                        let p = [x as i32, y as i32];
                        let (d, n) = gbuffer.texel(fc, p);
                        if d == 0.0 {
                            return (0.0, 0.0);
                        }
                        let position = to_world.transform_point3(fc.eye_position(p, 1, d));
                        let normal = (rotate * n).normalize();
                        // Hashed, not just offset: SplitMix streams whose seeds differ by a multiple
                        // of its increment are the same stream shifted, and neighbours would correlate.
                        let seed = SplitMix::mix(settings.seed ^ SplitMix::mix((y * w + x) as u64));
                        self.texel(position, normal, d, seed, settings)
                    })
                    .collect();
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                row
            })
            .collect();
        let (ao, std_error) = rows.into_iter().flatten().unzip();
        GroundTruth { ao, std_error, rays: settings.rays }
    }

    /// (mean, standard error) of rho over cosine-weighted rays from one surface point.
    fn texel(&self, position: Vec3, normal: Vec3, eye_depth: f32, seed: u64, settings: TraceSettings) -> (f32, f32) {
        // Rays start at the surface point itself, so distances are measured from it, and ignore
        // hits closer than the depth buffer's reconstruction error (which grows with eye depth)
        // and the scene's float precision: that is what keeps them off their own surface.
        let skip = 1e-3 * eye_depth + 1e-6 * self.diagonal;
        let (tangent, bitangent) = normal.any_orthonormal_pair();
        let mut rng = SplitMix(seed);
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        let dmax = settings.radius;
        for _ in 0..settings.rays {
            let (u1, u2) = (rng.next_f32(), rng.next_f32());
            let (r, phi) = (u1.sqrt(), std::f32::consts::TAU * u2);
            let dir = tangent * (r * phi.cos()) + bitangent * (r * phi.sin()) + normal * (1.0 - u1).max(0.0).sqrt();
            let rho =
                self.hit_distance(position, dir, skip, dmax).map_or(0.0, |t| 1.0 - (t * t / (dmax * dmax)).min(1.0));
            sum += f64::from(rho);
            sum2 += f64::from(rho) * f64::from(rho);
        }
        let n = f64::from(settings.rays);
        let mean = sum / n;
        let variance = (sum2 / n - mean * mean).max(0.0);
        (mean as f32, (variance / n).sqrt() as f32)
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
