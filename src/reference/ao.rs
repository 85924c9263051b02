//! Twin of `glsl/level_ao.glsl` and of the blur in `glsl/coarse_level.comp`.

use super::upsample::bilateral_weight;
use super::CpuFrame;
use super::{decode_normal, ChainLevel, GBuffer};
use glam::{Vec2, Vec3};
use std::sync::OnceLock;

/// The finest level's Poisson disk, parsed from `glsl/poisson.glsl` (the single source).
pub fn poisson_disk() -> &'static [Vec2] {
    static DISK: OnceLock<Vec<Vec2>> = OnceLock::new();
    DISK.get_or_init(|| {
        include_str!("../../glsl/poisson.glsl")
            .lines()
            .filter_map(|l| l.trim().strip_prefix("vec2(")?.split(')').next().map(str::to_owned))
            .map(|pair| {
                let v: Vec<f32> = pair.split(',').map(|s| s.trim().parse().expect("poisson number")).collect();
                Vec2::new(v[0], v[1])
            })
            .collect()
    })
}

/// The falloff rho(d) = max(0, 1 - d^2 / d_max^2) at squared distance `dist2`, as a product
/// with 1 / d_max^2 (twin of `falloff` in glsl/common.glsl): its one definition here.
pub fn falloff(fc: &CpuFrame, dist2: f32) -> f32 {
    let radius = fc.constants.radius;
    (1.0 - dist2 * (1.0 / (radius * radius))).max(0.0)
}

/// Projected radius of influence in texels of a level of `scale` at eye depth `d`, capped.
pub fn projected_radius(fc: &CpuFrame, d: f32, scale: u32) -> f32 {
    fc.constants.projected_radius(d, scale)
}

/// Whether the frame uses the horizon estimator (`ESTIMATOR`).
pub fn horizon(fc: &CpuFrame) -> bool {
    fc.variant.estimator == crate::Estimator::Horizon
}

/// Azimuth sectors of the horizon estimator: the eight octants of `Horizon` in
/// `glsl/level_ao.glsl` (there two `vec4`s per quantity, 0..3 and the `*_steep` 4..7).
pub const HORIZON_SECTORS: usize = 8;

/// A receiver's horizons per azimuth sector of its tangent plane (twin of `Horizon` in
/// `glsl/level_ao.glsl`, where the estimator is derived): over the level's ring the max of
/// rho(t) u (-1 while no ring sample landed in the sector) and of u (u = sin^2 of the elevation
/// above the tangent plane), inside the ring the max of u (-1 while no inner sample landed).
#[derive(Clone, Copy, Debug)]
pub struct Horizon {
    e1: Vec3,
    e2: Vec3,
    occlusion: [f32; HORIZON_SECTORS],
    top: [f32; HORIZON_SECTORS],
    inner: [f32; HORIZON_SECTORS],
}

impl Horizon {
    /// Empty horizons, with the tangent frame of `horizon_start` (Duff et al. 2017).
    pub fn new(n: Vec3) -> Self {
        let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
        let a = -1.0 / (s + n.z);
        let b = n.x * n.y * a;
        Self {
            e1: Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
            e2: Vec3::new(b, s + n.y * n.y * a, -n.y),
            occlusion: [-1.0; HORIZON_SECTORS],
            top: [0.0; HORIZON_SECTORS],
            inner: [-1.0; HORIZON_SECTORS],
        }
    }

    /// The sector of a tangent-plane direction (a, b) (the octant index of `horizon_sample`):
    /// the quadrant from the signs of a and b, plus 4 when |a| < |b|.
    fn sector(a: f32, b: f32) -> usize {
        let quadrant = usize::from(a < 0.0) + 2 * usize::from(b < 0.0);
        quadrant + 4 * usize::from(a.abs() < b.abs())
    }

    /// Adds the sample at offset `v` (twin of `horizon_sample`): `surface` false for sky,
    /// `ring` false for a sample inside the ring.
    pub fn add(&mut self, fc: &CpuFrame, n: Vec3, v: Vec3, surface: bool, ring: bool) {
        let dist2 = v.dot(v).max(1e-30);
        let elevation = n.dot(v).max(0.0);
        let rho = falloff(fc, dist2);
        let u = if surface && rho > 0.0 { elevation * elevation / dist2 } else { 0.0 };
        let k = Self::sector(v.dot(self.e1), v.dot(self.e2));
        if ring {
            self.occlusion[k] = self.occlusion[k].max(rho * u);
            self.top[k] = self.top[k].max(u);
        } else {
            self.inner[k] = self.inner[k].max(u);
        }
    }

    /// The level's AO (twin of `horizon_result`): per sector S max(0, 1 - U_in / U), the mean
    /// over the sectors a ring sample landed in; a sector no inner sample landed in takes the
    /// mean U_in of those one did.
    pub fn result(&self) -> f32 {
        let (mut visible, mut sectors) = (0.0, 0.0);
        // An octant where no inner sample landed takes the mean inner horizon of those where
        // one did (0 when none did), as the octants without a ring sample are taken to be like
        // the others.
        let (mut in_sum, mut in_n) = (0.0, 0.0);
        for k in 0..HORIZON_SECTORS {
            if self.inner[k] >= 0.0 {
                in_sum += self.inner[k];
                in_n += 1.0;
            }
        }
        for k in 0..HORIZON_SECTORS {
            if self.occlusion[k] >= 0.0 {
                let inner = if self.inner[k] >= 0.0 {
                    self.inner[k]
                } else if in_n > 0.0 {
                    in_sum / in_n
                } else {
                    0.0
                };
                visible += self.occlusion[k] * (1.0 - inner / self.top[k].max(1e-30)).max(0.0);
                sectors += 1.0;
            }
        }
        if sectors > 0.0 {
            visible / sectors
        } else {
            0.0
        }
    }
}

/// A level's samples: where to read depth, and the level's geometry.
struct Samples<'a, D: Fn([i32; 2]) -> f32> {
    fc: &'a CpuFrame,
    depth_at: D,
    extent: [i32; 2],
    scale: u32,
    pos: Vec3,
    n: Vec3,
}

impl<D: Fn([i32; 2]) -> f32> Samples<'_, D> {
    /// Adds the sample at texel `q` to (sum, count) and, for the horizon estimator, to `h`,
    /// unless it lies outside the level.
    fn add(&self, q: [i32; 2], ring: bool, acc: &mut [f32; 2], h: &mut Horizon) {
        if q[0] < 0 || q[1] < 0 || q[0] >= self.extent[0] || q[1] >= self.extent[1] {
            return;
        }
        let dq = (self.depth_at)(q);
        acc[1] += 1.0;
        if horizon(self.fc) {
            // A sky sample is placed at the receiver's depth, only to find its sector.
            let at = self.fc.constants.eye_position(q, self.scale, if dq != 0.0 { dq } else { -self.pos.z });
            h.add(self.fc, self.n, at - self.pos, dq != 0.0, ring);
        } else if dq != 0.0 {
            let v = self.fc.constants.eye_position(q, self.scale, dq) - self.pos;
            acc[0] += occlusion_term(self.fc, self.n, v);
        }
    }
}

/// rho(|v|) * max(0, n . v / |v|) for an occluder at offset `v`; 0 for a zero offset.
pub fn occlusion_term(fc: &CpuFrame, n: Vec3, v: Vec3) -> f32 {
    let dist2 = v.dot(v).max(1e-30);
    n.dot(v).max(0.0) / dist2.sqrt() * falloff(fc, dist2)
}

/// A level's (AO, count) from its sum and count (twin of `level_result`): the published
/// mean, or the horizon estimator's own.
fn level_result(fc: &CpuFrame, acc: [f32; 2], h: &Horizon) -> [f32; 2] {
    if horizon(fc) {
        [h.result(), acc[1]]
    } else if acc[1] == 0.0 {
        [0.0; 2]
    } else {
        [acc[0] / acc[1], acc[1]]
    }
}

/// (AO, sample count) at a coarse level's texel: the dense grid of odd offsets (published: a
/// square within the radius; horizon: the disc of the radius, its ring beyond half the finer
/// level's radius and inside it the samples of the inner horizon).
pub fn ao_grid(fc: &CpuFrame, level: &ChainLevel, p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if d == 0.0 {
        return [0.0; 2];
    }
    let samples = Samples {
        fc,
        depth_at: |q: [i32; 2]| level.depth[level.index(q)],
        extent: [level.width as i32, level.height as i32],
        scale: level.scale,
        pos: fc.constants.eye_position(p, level.scale, d),
        n,
    };
    let r = projected_radius(fc, d, level.scale);
    let inner = ring_inner_radius(fc, d, level.scale);
    // With an empty ring (the finer levels reach the whole radius) the horizon level adds 0,
    // and its shader walks no sample.
    if horizon(fc) && r <= inner {
        return [0.0; 2];
    }
    let mut acc = [0.0; 2];
    let mut h = Horizon::new(n);
    for [ox, oy] in grid_offsets(fc, grid_parity(fc, p)) {
        let o2 = (ox * ox + oy * oy) as f32;
        let inside = if fc.published_estimator() { ox.abs() as f32 <= r && oy.abs() as f32 <= r } else { o2 <= r * r };
        if inside {
            samples.add([p[0] + ox, p[1] + oy], o2 > inner * inner, &mut acc, &mut h);
        }
    }
    let [ao, count] = level_result(fc, acc, &h);
    [ao, if fc.variant.interleave { 4.0 * count } else { count }]
}

/// Where a coarse level's ring starts, in its texels: half the finer level's radius, or 0 at
/// level 1 with no finest samples (the finest pass then covers no disc).
pub fn ring_inner_radius(fc: &CpuFrame, d: f32, scale: u32) -> f32 {
    if fc.variant.finest_samples == 0 && scale == 2 {
        0.0
    } else {
        0.5 * projected_radius(fc, d, scale / 2)
    }
}

/// The parity of a coarse texel `p` in the interleaved grid: its coordinates' lowest bits,
/// flipped by the frame's `grid_phase`.
pub fn grid_parity(fc: &CpuFrame, p: [i32; 2]) -> [i32; 2] {
    let phase = fc.constants.grid_phase as i32;
    [(p[0] ^ phase) & 1, (p[1] ^ (phase >> 1)) & 1]
}

/// The grid offsets a coarse texel of `parity` (see [`grid_parity`]) samples before
/// its radius masks them: every odd offset within `r_max`, or with interleaving the quarter its
/// parity takes (the grid's offsets from -full dealt out in turn to the two parities, per axis).
pub fn grid_offsets(fc: &CpuFrame, parity: [i32; 2]) -> Vec<[i32; 2]> {
    let full = largest_odd_offset(fc.constants.max_radius_pixels);
    let taken = |o: i32, parity: i32| !fc.variant.interleave || ((o + full) / 2).rem_euclid(2) == parity;
    let axis = |parity| (-full..=full).step_by(2).filter(move |&o| taken(o, parity));
    axis(parity[1]).flat_map(|oy| axis(parity[0]).map(move |ox| [ox, oy])).collect()
}

/// The largest odd offset not beyond `radius` texels (-1: none).
fn largest_odd_offset(radius: f32) -> i32 {
    let o = radius as i32;
    o - (1 - (o & 1))
}

/// (AO, sample count) at a full-resolution texel of `gbuffer`: the Poisson disk scaled by the
/// radius. `depth` holds the eye depths of the whole image.
pub fn ao_poisson(fc: &CpuFrame, gbuffer: &GBuffer, depth: &[f32], p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if d == 0.0 {
        return [0.0; 2];
    }
    let w = gbuffer.width as i32;
    let samples = Samples {
        fc,
        depth_at: |q: [i32; 2]| depth[(q[1] * w + q[0]) as usize],
        extent: [w, gbuffer.height as i32],
        scale: 1,
        pos: fc.constants.eye_position(p, 1, d),
        n,
    };
    let r = projected_radius(fc, d, 1);
    let disk = &poisson_disk()[..fc.variant.finest_samples as usize];
    let [c, s] = fc.constants.sample_rotation;
    let mut acc = [0.0; 2];
    let mut h = Horizon::new(n);
    for k in disk {
        let offset = if fc.variant.temporal { Vec2::new(c * k.x - s * k.y, s * k.x + c * k.y) } else { *k };
        let q = [(p[0] as f32 + 0.5 + offset.x * r).floor() as i32, (p[1] as f32 + 0.5 + offset.y * r).floor() as i32];
        if q != p {
            samples.add(q, true, &mut acc, &mut h);
        }
    }
    level_result(fc, acc, &h)
}

/// The 3x3 bilateral blur (Gaussian 1-2-1 x depth x normal weights) of raw (AO, count) at `p`,
/// which must be a surface texel.
pub fn blur(fc: &CpuFrame, level: &ChainLevel, raw: &[[f32; 2]], p: [i32; 2]) -> f32 {
    let i = level.index(p);
    let (d, n) = (level.depth[i], decode_normal(level.normal[i]));
    let (mut acc, mut wsum) = (0.0, 0.0);
    for oy in -1..=1i32 {
        for ox in -1..=1i32 {
            let q = [p[0] + ox, p[1] + oy];
            if q[0] < 0 || q[1] < 0 || q[0] >= level.width as i32 || q[1] >= level.height as i32 {
                continue;
            }
            let j = level.index(q);
            if level.depth[j] == 0.0 {
                continue;
            }
            let g = ((2 - ox.abs()) * (2 - oy.abs())) as f32;
            let w = g * bilateral_weight(fc, d, n, level.depth[j], decode_normal(level.normal[j]));
            acc += w * raw[j][0];
            wsum += w;
        }
    }
    acc / wsum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring's occluder hidden below the inner horizon in one octant, and in another octant
    /// where no inner sample landed (at `r_max` 5 a coarse level's inner disc holds only the 4
    /// diagonal offsets, so half the octants have none): the second is taken to be hidden like
    /// the first, not open. Without that, the level counts in the second octant what the finer
    /// levels already counted, and the result is 0.1 instead of 0.
    #[test]
    fn an_octant_without_inner_samples_takes_the_others_inner_horizon() {
        let mut h = Horizon::new(Vec3::Z);
        for k in [0, 1] {
            h.occlusion[k] = 0.2;
            h.top[k] = 0.4;
        }
        h.inner[0] = 0.4;
        assert!(h.result().abs() < 1e-6, "{}", h.result());
        // With no inner sample anywhere the ring is open below: its full occlusion.
        h.inner[0] = -1.0;
        assert!((h.result() - 0.2).abs() < 1e-6, "{}", h.result());
    }
}
