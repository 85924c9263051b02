//! Twin of `glsl/level_ao.glsl` and of the blur in `glsl/coarse_level.comp`.

use super::upsample::bilateral_weight;
use super::CpuFrame;
use super::{decode_normal, ChainLevel, GBuffer};
use glam::{Vec2, Vec3};
use std::sync::OnceLock;

/// The `vec2(x, y)` rows of a GLSL table.
fn vec2_table(source: &str) -> Vec<Vec2> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("vec2(")?.split(')').next().map(str::to_owned))
        .map(|pair| {
            let v: Vec<f32> = pair.split(',').map(|s| s.trim().parse().expect("a number in a vec2 table")).collect();
            Vec2::new(v[0], v[1])
        })
        .collect()
}

/// The finest level's Poisson disk, parsed from `glsl/poisson.glsl` (the single source).
pub fn poisson_disk() -> &'static [Vec2] {
    static DISK: OnceLock<Vec<Vec2>> = OnceLock::new();
    DISK.get_or_init(|| vec2_table(include_str!("../../glsl/poisson.glsl")))
}

/// The horizon estimator's finest-level directions, parsed from `glsl/directions.glsl` (the
/// single source).
pub fn line_directions() -> &'static [Vec2] {
    static DIRECTIONS: OnceLock<Vec<Vec2>> = OnceLock::new();
    DIRECTIONS.get_or_init(|| vec2_table(include_str!("../../glsl/directions.glsl")))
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
pub const HORIZON_SECTORS: usize = crate::settings::HORIZON_SECTORS as usize;

/// A receiver's horizons per azimuth sector of its tangent plane (twin of `Horizon` in
/// `glsl/level_ao.glsl`, where the estimator is derived): over the level's ring the max of
/// rho(t) u (-1 while no ring sample landed in the sector) and of u (u = sin^2 of the elevation
/// above the tangent plane), inside the ring the max of u and of rho(t) u (-1 while no inner
/// sample landed).
#[derive(Clone, Copy, Debug)]
pub struct Horizon {
    e1: Vec3,
    e2: Vec3,
    occlusion: [f32; HORIZON_SECTORS],
    top: [f32; HORIZON_SECTORS],
    inner: [f32; HORIZON_SECTORS],
    inner_occlusion: [f32; HORIZON_SECTORS],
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
            inner_occlusion: [-1.0; HORIZON_SECTORS],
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
            self.inner_occlusion[k] = self.inner_occlusion[k].max(rho * u);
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
        let inner_mean = mean_where_seen(&self.inner);
        for k in 0..HORIZON_SECTORS {
            if self.occlusion[k] >= 0.0 {
                let inner = if self.inner[k] >= 0.0 { self.inner[k] } else { inner_mean };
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

    /// The inner band, the disc inside the ring from the receiver (twin of `horizon_band`):
    /// per sector the max of rho u over the inner samples, the mean over the sectors an inner
    /// sample landed in.
    pub fn band(&self) -> f32 {
        mean_where_seen(&self.inner_occlusion)
    }
}

/// The mean of a per-sector quantity over the sectors where a sample landed (>= 0; -1: none), 0
/// where none did (twin of `mean_where_seen`).
fn mean_where_seen(values: &[f32; HORIZON_SECTORS]) -> f32 {
    let seen = values.iter().filter(|&&v| v >= 0.0);
    let (sum, count) = seen.fold((0.0f32, 0.0f32), |(sum, count), &v| (sum + v, count + 1.0));
    if count > 0.0 {
        sum / count
    } else {
        0.0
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

/// A level's two values (twin of `level_result`): published, the mean of its samples and
/// their count; horizon, its ring's AO and, with its inner band (`inner_band`), the ring's
/// with the band's, else the ring's again.
fn level_result(fc: &CpuFrame, acc: [f32; 2], h: &Horizon, inner_band: bool) -> [f32; 2] {
    if horizon(fc) {
        let ring = h.result();
        [ring, if inner_band { ring + h.band() } else { ring }]
    } else if acc[1] == 0.0 {
        [0.0; 2]
    } else {
        [acc[0] / acc[1], acc[1]]
    }
}

/// A coarse level's two values (`level_result`) at a texel: the dense grid of odd offsets
/// (published: a square within the radius; horizon: the disc of the radius, its ring beyond
/// half the finer level's radius and inside it the samples of the inner horizon).
pub fn ao_grid(fc: &CpuFrame, level: &ChainLevel, p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    grid_samples(fc, level, p, d, n).0
}

/// [`ao_grid`]'s values and how many samples it took (with interleaving, the whole pattern's
/// count: four times its own).
pub fn grid_samples(fc: &CpuFrame, level: &ChainLevel, p: [i32; 2], d: f32, n: Vec3) -> ([f32; 2], f32) {
    if d == 0.0 {
        return ([0.0; 2], 0.0);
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
    let inner_band = fc.variant.inner_band() && level.scale == 2;
    // With an empty ring (the finer levels reach the whole radius) the horizon level adds 0,
    // and its shader walks no sample, unless it takes its inner band.
    if horizon(fc) && r <= inner && !inner_band {
        return ([0.0; 2], 0.0);
    }
    let mut acc = [0.0; 2];
    let mut h = Horizon::new(n);
    let offsets = grid_offsets(fc, grid_parity(fc, p));
    for &[ox, oy] in &offsets {
        let o2 = (ox * ox + oy * oy) as f32;
        let inside = if fc.published_estimator() { ox.abs() as f32 <= r && oy.abs() as f32 <= r } else { o2 <= r * r };
        if inside {
            samples.add([p[0] + ox, p[1] + oy], o2 > inner * inner, &mut acc, &mut h);
        }
    }
    let mut taken = if fc.variant.interleave { 4.0 * acc[1] } else { acc[1] };
    // Interleaved, level 1 walks its inner disc whole: the offsets beyond the texel's quarter.
    if fc.variant.interleave && horizon(fc) && level.scale == 2 {
        let reach = inner as i32;
        let square = || -reach..=reach;
        let mut extra = [0.0; 2];
        for [ox, oy] in square().flat_map(|oy| square().map(move |ox| [ox, oy])) {
            let inside = fc.variant.grid.has([ox, oy]) && ((ox * ox + oy * oy) as f32) <= inner * inner;
            if inside && !offsets.contains(&[ox, oy]) {
                samples.add([p[0] + ox, p[1] + oy], false, &mut extra, &mut h);
            }
        }
        taken += extra[1];
    }
    let [ao, second] = level_result(fc, acc, &h, inner_band);
    ([ao, if fc.published_estimator() { taken } else { second }], taken)
}

/// How many offsets level 1's inner walk on an interleaved grid visits per texel, unrolled in
/// `ao_grid` (glsl/level_ao.glsl): every offset of the grid within `r_max` / 2, masked or not.
pub fn inner_walk_offsets(fc: &CpuFrame) -> usize {
    let grid = crate::settings::grid_offsets_squared(fc.variant.grid);
    4 * grid.filter(|&o2| 4 * o2 <= fc.variant.grid_radius2 as i32).count()
}

/// Where a coarse level's ring starts, in its texels: half the finer level's radius (at level
/// 1 the finest disc's, whatever its sample count).
pub fn ring_inner_radius(fc: &CpuFrame, d: f32, scale: u32) -> f32 {
    0.5 * projected_radius(fc, d, scale / 2)
}

/// The parity of a coarse texel `p` in the interleaved grid: its coordinates' lowest bits,
/// flipped by the frame's `grid_phase`.
pub fn grid_parity(fc: &CpuFrame, p: [i32; 2]) -> [i32; 2] {
    let phase = fc.constants.grid_phase as i32;
    [(p[0] ^ phase) & 1, (p[1] ^ (phase >> 1)) & 1]
}

/// The grid offsets a coarse texel of `parity` (see [`grid_parity`]) samples before
/// its radius masks them: every offset of the grid within `r_max`, or with interleaving the
/// quarter its parity takes. The grid is one or two classes of offsets, both coordinates odd
/// and (checkerboard) both even; within a class, per axis, the offsets from -full (the class's
/// largest within `r_max`) are dealt out in turn to the two parities.
pub fn grid_offsets(fc: &CpuFrame, parity: [i32; 2]) -> Vec<[i32; 2]> {
    let mut offsets = Vec::new();
    for odd in [1, 0] {
        let full = largest_offset(fc.constants.max_radius_pixels, odd);
        let taken = |o: i32, parity: i32| !fc.variant.interleave || ((o + full) / 2).rem_euclid(2) == parity;
        let axis = |parity| (-full..=full).step_by(2).filter(move |&o| taken(o, parity));
        let class = axis(parity[1]).flat_map(|oy| axis(parity[0]).map(move |ox| [ox, oy]));
        offsets.extend(class.filter(|&o| fc.variant.grid.has(o)));
    }
    offsets
}

/// The largest offset not beyond `radius` texels whose parity is `odd` (odd: -1 for none).
fn largest_offset(radius: f32, odd: i32) -> i32 {
    let o = radius as i32;
    o - ((o + odd) & 1)
}

/// The share of the finest disc that the finest lines take at eye depth `d` (twin of
/// `finest_line_share`): each line takes the place of one of the offsets of level 1's inner
/// band (`coarse`: level 1 runs), at most `HORIZON_SECTORS` of them (on the odd grid as many
/// as the sectors they land in); none without finest samples; all of it where the band holds
/// no offset.
pub fn finest_line_share(fc: &CpuFrame, d: f32, coarse: bool) -> f32 {
    if !fc.variant.inner_band() || !coarse {
        return 1.0;
    }
    if fc.variant.finest_samples == 0 {
        return 0.0;
    }
    let inner = 0.5 * projected_radius(fc, d, 1);
    let grid = crate::settings::grid_offsets_squared(fc.variant.grid);
    let offsets = 4 * grid.filter(|&o2| o2 as f32 <= inner * inner).count();
    if offsets > 0 {
        (fc.variant.finest_directions() as f32 / offsets.min(HORIZON_SECTORS) as f32).min(1.0)
    } else {
        1.0
    }
}

/// (AO, sample count) at a full-resolution texel of `gbuffer` (twin of `ao_finest`): the
/// published estimator's Poisson disk or the horizon estimator's lines. `depth` holds the eye
/// depths of the whole image.
pub fn ao_finest(fc: &CpuFrame, gbuffer: &GBuffer, depth: &[f32], p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if horizon(fc) {
        ao_lines(fc, gbuffer, depth, p, d, n)
    } else {
        ao_poisson(fc, gbuffer, depth, p, d, n)
    }
}

/// A finest-level offset turned by this frame's angle with the temporal filter (twin of
/// `frame_rotated`).
fn frame_rotated(fc: &CpuFrame, o: Vec2) -> Vec2 {
    let [c, s] = fc.constants.sample_rotation;
    if fc.variant.temporal {
        Vec2::new(c * o.x - s * o.y, s * o.x + c * o.y)
    } else {
        o
    }
}

/// The texel a finest-level offset `o` (in texels) from the centre of `p` lands in.
fn landing(p: [i32; 2], o: Vec2) -> [i32; 2] {
    [(p[0] as f32 + 0.5 + o.x).floor() as i32, (p[1] as f32 + 0.5 + o.y).floor() as i32]
}

/// The horizon estimator's lines (twin of `ao_lines`): per line, nearest first, rho(t) (u - h)
/// over the running horizon h; the mean over the lines a step of which lands in the image.
fn ao_lines(fc: &CpuFrame, gbuffer: &GBuffer, depth: &[f32], p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
    if d == 0.0 {
        return [0.0; 2];
    }
    let (w, h) = (gbuffer.width as i32, gbuffer.height as i32);
    let pos = fc.constants.eye_position(p, 1, d);
    let r = projected_radius(fc, d, 1);
    let lines = fc.variant.finest_directions();
    let steps = fc.variant.finest_steps();
    let all = line_directions();
    let (mut occlusion, mut seen_lines, mut count) = (0.0, 0.0, 0.0);
    for i in 0..lines as usize {
        let dir = frame_rotated(fc, all[i * (all.len() / lines as usize)]);
        let (mut horizon, mut line, mut seen) = (0.0f32, 0.0, false);
        for j in 0..steps {
            let t = r * (j as f32 + 0.5) / steps as f32;
            let q = landing(p, dir * t);
            if q == p || q[0] < 0 || q[1] < 0 || q[0] >= w || q[1] >= h {
                continue;
            }
            seen = true;
            count += 1.0;
            let dq = depth[(q[1] * w + q[0]) as usize];
            if dq == 0.0 {
                continue;
            }
            let v = fc.constants.eye_position(q, 1, dq) - pos;
            let dist2 = v.dot(v).max(1e-30);
            let rho = falloff(fc, dist2);
            let elevation = n.dot(v).max(0.0);
            let u = if rho > 0.0 { elevation * elevation / dist2 } else { 0.0 };
            line += rho * (u - horizon).max(0.0);
            horizon = horizon.max(u);
        }
        if seen {
            occlusion += line;
            seen_lines += 1.0;
        }
    }
    [if seen_lines > 0.0 { occlusion / seen_lines } else { 0.0 }, count]
}

/// (AO, sample count) at a full-resolution texel of `gbuffer`: the Poisson disk scaled by the
/// radius.
fn ao_poisson(fc: &CpuFrame, gbuffer: &GBuffer, depth: &[f32], p: [i32; 2], d: f32, n: Vec3) -> [f32; 2] {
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
    let mut acc = [0.0; 2];
    let mut h = Horizon::new(n);
    for k in disk {
        let q = landing(p, frame_rotated(fc, *k) * r);
        if q != p {
            samples.add(q, true, &mut acc, &mut h);
        }
    }
    level_result(fc, acc, &h, false)
}

/// The 3x3 bilateral blur (Gaussian 1-2-1 x depth x normal weights) of the raw values at `p`,
/// which must be a surface texel: both of the horizon estimator's, the published one's AO (its
/// count kept).
pub fn blur(fc: &CpuFrame, level: &ChainLevel, raw: &[[f32; 2]], p: [i32; 2]) -> [f32; 2] {
    let i = level.index(p);
    let (d, n) = (level.depth[i], decode_normal(level.normal[i]));
    let (mut acc, mut wsum) = ([0.0f32; 2], 0.0);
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
            acc = [acc[0] + w * raw[j][0], acc[1] + w * raw[j][1]];
            wsum += w;
        }
    }
    if fc.published_estimator() {
        [acc[0] / wsum, raw[i][1]]
    } else {
        [acc[0] / wsum, acc[1] / wsum]
    }
}

/// The falloff, the occlusion term and the finest disk's reach against their written formulas,
/// with hand-computed values.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::synthetic::cpu_frame;
    use crate::reference::settings_with;
    use crate::Camera;
    use glam::Mat4;

    fn frame_with_radius(radius: f32) -> CpuFrame {
        let s = settings_with(|s| s.radius = radius);
        let camera = Camera { view: Mat4::IDENTITY, projection: Mat4::perspective_rh(1.0, 1.0, 0.1, 100.0) };
        cpu_frame(&s, camera, 16, 16, true).unwrap()
    }

    /// `settings::first_sample_radius` is where a level's grid starts to add to a texel's AO
    /// (what lets the downsample leave out the tiles whose texels are all beyond the reach
    /// depth): a receiver at the bottom of a bowl gets no AO (published: no sample) at a projected
    /// radius a hundredth below it, and a hundredth above it some AO (published: samples in its
    /// average; horizon: in either of its values); both estimators, level 1 without finest
    /// samples, with its inner band (4 lines) and without (16 lines), level 2, `r_max` 4, 5
    /// and 8, both grids.
    #[test]
    fn a_level_adds_nothing_below_its_first_sample_radius_and_something_above_it() {
        use crate::settings::{first_sample_radius, CoarseGrid, Estimator};
        let (size, depth) = (17u32, 10.0f32);
        let centre = [8i32, 8];
        for (estimator, finest_samples, level) in [
            (Estimator::Published, 16, 1),
            (Estimator::Horizon, 0, 1),
            (Estimator::Horizon, 16, 1),
            (Estimator::Horizon, 128, 1),
            (Estimator::Horizon, 0, 2),
        ] {
            for (r_max, grid) in
                [4.0f32, 5.0, 8.0].into_iter().flat_map(|r| [(r, CoarseGrid::Odd), (r, CoarseGrid::Checkerboard)])
            {
                let first = first_sample_radius(estimator, grid, r_max, finest_samples, level);
                let scale = 1u32 << level;
                for (factor, adds) in [(0.99f32, false), (1.01, true)] {
                    let label = format!(
                        "{estimator:?}, {grid:?}, {finest_samples} finest samples, level {level}, r_max {r_max}, \
                         radius {factor} x {first}"
                    );
                    // The d_max at which the radius at the receiver's depth is factor x first.
                    let at_unit_radius = frame_with_radius(1.0).constants.projected_radius(depth, scale);
                    let radius = factor * first / at_unit_radius;
                    let s = settings_with(|s| {
                        (s.radius, s.r_max, s.grid, s.estimator, s.finest_samples) =
                            (radius, r_max, grid, estimator, finest_samples);
                    });
                    let camera =
                        Camera { view: Mat4::IDENTITY, projection: Mat4::perspective_rh(1.0, 1.0, 0.1, 100.0) };
                    let fc = cpu_frame(&s, camera, 16, 16, true).unwrap();
                    let r = fc.constants.projected_radius(depth, scale);
                    assert!((r - factor * first).abs() < 1e-3 * first, "{label}: radius {r}");
                    // A bowl: each texel nearer the camera by the square of its offset, so that
                    // the farther a sample, the higher its elevation (the ring's above the inner
                    // horizon), and the rim within d_max.
                    let bowl = |x: u32, y: u32| {
                        let o = [x as i32 - centre[0], y as i32 - centre[1]];
                        depth - 0.003 * radius * (o[0] * o[0] + o[1] * o[1]) as f32
                    };
                    let depths = (0..size * size).map(|i| bowl(i % size, i / size));
                    let level_texels = ChainLevel {
                        width: size,
                        height: size,
                        scale,
                        depth: depths.collect(),
                        normal: vec![super::super::encode_normal(Vec3::Z); (size * size) as usize],
                    };
                    let [ao, count] = ao_grid(&fc, &level_texels, centre, depth, Vec3::Z);
                    // The horizon estimator's second value is its disc from the receiver.
                    let ao = if estimator == Estimator::Horizon { ao.max(count) } else { ao };
                    if adds && estimator == Estimator::Published {
                        // Its diagonal lies beyond d_max there: it adds to the average's count.
                        assert!(count > 0.0, "{label}: samples {count}");
                    } else if adds {
                        assert!(ao > 0.0, "{label}: AO {ao}");
                    } else {
                        assert_eq!(ao, 0.0, "{label}");
                        if estimator == Estimator::Published {
                            assert_eq!(count, 0.0, "{label}: samples");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_falloff_is_one_minus_the_squared_distance_over_the_squared_radius() {
        // d_max = 2: rho(d) = 1 - d^2 / 4, 0 from d = 2 on.
        let fc = frame_with_radius(2.0);
        for (dist2, want) in [(0.0, 1.0), (1.0, 0.75), (2.0, 0.5), (3.0, 0.25), (4.0, 0.0), (9.0, 0.0)] {
            let got = falloff(&fc, dist2);
            assert!((got - want).abs() < 1e-6, "rho at d^2 = {dist2}: {got}, want {want}");
        }
    }

    #[test]
    fn the_occlusion_term_is_the_falloff_times_the_cosine() {
        let fc = frame_with_radius(2.0);
        let n = Vec3::Z;
        // |v| = 1, cos 0.8, rho 1 - 1/4: 0.6. |v| = 0.5, cos 0.8, rho 1 - 0.25/4: 0.75.
        // |v| = 2: rho 0. Below the tangent plane: 0. In it: 0.
        for (v, want) in [
            (Vec3::new(0.0, 0.6, 0.8), 0.6),
            (Vec3::new(0.0, 0.3, 0.4), 0.75),
            (Vec3::new(-0.3, 0.0, 0.4), 0.75),
            (Vec3::new(1.2, 0.0, 1.6), 0.0),
            (Vec3::new(0.3, 0.0, -0.4), 0.0),
            (Vec3::new(0.3, 0.4, 0.0), 0.0),
        ] {
            let got = occlusion_term(&fc, n, v);
            assert!((got - want).abs() < 1e-6, "v {v}: {got}, want {want}");
        }
    }

    #[test]
    fn the_horizon_estimators_falloff_is_the_same_rho() {
        // One ring sample at |v| = 0.5 with n . v / |v| = 0.8: u = 0.64, rho = 1 - 0.25 / 4,
        // and the level's AO is rho u over its one sector: 0.6. At |v| = 1: u = 0.64,
        // rho = 0.75: 0.48.
        let fc = frame_with_radius(2.0);
        for (v, want) in [(Vec3::new(0.0, 0.3, 0.4), 0.6), (Vec3::new(0.6, 0.0, 0.8), 0.48)] {
            let mut h = Horizon::new(Vec3::Z);
            h.add(&fc, Vec3::Z, v, true, true);
            assert!((h.result() - want).abs() < 1e-6, "v {v}: {}, want {want}", h.result());
        }
    }

    /// A receiver facing the camera at eye depth `depth` in the middle of a `w` x `h` image
    /// whose other texels are all `height` nearer: the finest level's AO there against the
    /// Poisson disk scaled by the radius projected by hand (0.5 h P11 d_max / depth), each
    /// offset rounded to the texel it lands in, and the published term written out.
    fn finest_disk_case(w: u32, h: u32, depth: f32, height: f32) {
        let fov = 60f32.to_radians();
        let projection = Mat4::perspective_rh(fov, w as f32 / h as f32, 0.1, 100.0);
        let s = settings_with(|s| s.r_max = 8.0);
        let fc = cpu_frame(&s, Camera { view: Mat4::IDENTITY, projection }, w, h, true).unwrap();
        let c = projection.to_cols_array_2d();
        let raw = |d: f32| c[3][2] / d - c[2][2];
        let p = [w as i32 / 2, h as i32 / 2];
        let at = |q: [i32; 2]| (q[1] * w as i32 + q[0]) as usize;
        let mut g = GBuffer {
            width: w,
            height: h,
            depth: vec![raw(depth - height); (w * h) as usize],
            normal: vec![Vec3::Z; (w * h) as usize],
        };
        g.depth[at(p)] = raw(depth);
        let eye_depths: Vec<f32> = g.depth.iter().map(|&z| fc.constants.eye_depth(z)).collect();

        let (f_y, f_x) = (1.0 / (0.5 * fov).tan(), 1.0 / (0.5 * fov).tan() / (w as f32 / h as f32));
        let r = 0.5 * h as f32 * f_y * s.radius / depth;
        assert!(r < s.r_max, "the case must not be capped: r {r}");
        let position = |q: [i32; 2], d: f32| {
            let ndc_x = (q[0] as f32 + 0.5) / w as f32 * 2.0 - 1.0;
            let ndc_y = (q[1] as f32 + 0.5) / h as f32 * 2.0 - 1.0;
            Vec3::new(d * ndc_x / f_x, d * ndc_y / f_y, -d)
        };
        let (mut sum, mut count) = (0.0, 0.0);
        for k in &poisson_disk()[..s.finest_samples as usize] {
            let q = [(p[0] as f32 + 0.5 + k.x * r).floor() as i32, (p[1] as f32 + 0.5 + k.y * r).floor() as i32];
            if q == p {
                continue;
            }
            let v = position(q, depth - height) - position(p, depth);
            sum += v.z.max(0.0) / v.length() * (1.0 - v.dot(v) / (s.radius * s.radius)).max(0.0);
            count += 1.0;
        }
        let [ao, got_count] = ao_poisson(&fc, &g, &eye_depths, p, eye_depths[at(p)], Vec3::Z);
        assert_eq!(got_count, count, "{w}x{h}: samples counted");
        assert!((ao - sum / count).abs() < 1e-4, "{w}x{h}: finest AO {ao}, want {}", sum / count);
    }

    #[test]
    fn the_finest_disk_reaches_the_projected_radius() {
        // r = 0.5 * 32 * 1.732 / 4.4 = 6.3 texels: the disk's rim lies about d_max away from
        // the receiver, where rho vanishes; a shorter reach weighs its samples higher.
        finest_disk_case(32, 32, 4.4, 0.3);
        finest_disk_case(48, 32, 4.4, 0.3);
        finest_disk_case(32, 48, 6.0, 0.5);
    }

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

    /// Level 1's inner band by hand: per sector the largest rho u of its inner samples, the mean
    /// over the sectors one landed in; ring samples add nothing to it (d_max 1, n = z, so the
    /// tangent frame is x, y).
    #[test]
    fn the_inner_band_is_the_mean_over_its_sectors_of_their_largest_falloff_times_u() {
        let fc = frame_with_radius(1.0);
        let mut h = Horizon::new(Vec3::Z);
        assert_eq!(h.band(), 0.0, "no inner sample: no band");
        // Sector 0: (0.5, 0, 0.5): t^2 0.5, u = 0.25 / 0.5, rho 0.5: 0.25; a lower one after it.
        h.add(&fc, Vec3::Z, Vec3::new(0.5, 0.0, 0.5), true, false);
        h.add(&fc, Vec3::Z, Vec3::new(0.8, 0.0, 0.2), true, false);
        // Sector 6 (b < 0, |a| < |b|): (0, -0.3, 0.1): t^2 0.1, u 0.1, rho 0.9: 0.09.
        h.add(&fc, Vec3::Z, Vec3::new(0.0, -0.3, 0.1), true, false);
        // A ring sample in a third sector.
        h.add(&fc, Vec3::Z, Vec3::new(-0.5, 0.1, 0.9), true, true);
        assert!((h.band() - (0.25 + 0.09) / 2.0).abs() < 1e-6, "{}", h.band());
        // A sky sample inside opens its sector: it counts, adding 0.
        h.add(&fc, Vec3::Z, Vec3::new(0.1, 0.5, 0.0), false, false);
        assert!((h.band() - (0.25 + 0.09) / 3.0).abs() < 1e-6, "{}", h.band());
    }

    /// The finest lines' share of the finest disc by hand: each line takes the place of one of
    /// the offsets of level 1's inner band within half the finest disc's radius, at most 8
    /// (odd grid, r_max 5: the 4 diagonals; 8: 12 offsets; checkerboard, r_max 4: the diagonals
    /// and the axial (2, 0), (0, 2), ..., 8; below a radius of 2 the diagonals alone), and the
    /// lines take all of it without the band (8 lines or more, the published estimator, no
    /// level 1, a disc too small for the band's nearest offset).
    #[test]
    fn each_finest_line_replaces_one_sector_of_level_1s_inner_band() {
        use crate::settings::CoarseGrid;
        let share_on = |grid, estimator, r_max: f32, finest_samples, d: f32, coarse| {
            let s = settings_with(|s| {
                (s.grid, s.estimator, s.r_max, s.finest_samples) = (grid, estimator, r_max, finest_samples)
            });
            let camera = Camera { view: Mat4::IDENTITY, projection: Mat4::perspective_rh(1.0, 1.0, 0.1, 100.0) };
            let fc = cpu_frame(&s, camera, 64, 64, true).unwrap();
            let radius = fc.constants.projected_radius(d, 1);
            (finest_line_share(&fc, d, coarse), radius)
        };
        let share = |estimator, r_max, finest_samples, d, coarse| {
            share_on(CoarseGrid::Odd, estimator, r_max, finest_samples, d, coarse)
        };
        let horizon = crate::Estimator::Horizon;
        let (near, far) = (1.0, 60.0);
        for (r_max, finest_samples, want) in [
            (5.0, 0, 0.0),
            (5.0, 4, 0.5),
            (5.0, 16, 1.0),
            (8.0, 4, 0.25),
            (8.0, 16, 0.5),
            (8.0, 32, 1.0),
            (8.0, 128, 1.0),
        ] {
            let (got, radius) = share(horizon, r_max, finest_samples, near, true);
            assert_eq!(radius, r_max, "the near texel's radius is capped");
            assert_eq!(got, want, "r_max {r_max}, {finest_samples} finest samples");
        }
        // One line (a single sample) replaces one of the 4 sectors at r_max 5.
        assert_eq!(share(horizon, 5.0, 1, near, true).0, 0.25);
        // At r_max 8 a texel whose finest radius lies between 2 sqrt(2) and 2 sqrt(10) pixels
        // has a band of the 4 diagonals only: 4 lines replace all of it.
        let mid = (1..200).map(|k| k as f32 * 0.25).find(|&d| (3.5..6.0).contains(&share(horizon, 8.0, 16, d, true).1));
        let mid = mid.expect("a depth whose finest radius is 3.5 to 6 pixels");
        assert_eq!(share(horizon, 8.0, 16, mid, true).0, 1.0, "4 lines, 4 sectors");
        assert_eq!(share(horizon, 8.0, 4, mid, true).0, 0.5, "2 lines, 4 sectors");
        assert_eq!(share(horizon, 8.0, 16, near, false).0, 1.0, "no level 1");
        assert_eq!(share(crate::Estimator::Published, 8.0, 16, near, true).0, 1.0, "published");
        let (got, radius) = share(horizon, 8.0, 16, far, true);
        assert!(radius < 2.0 * 2f32.sqrt() && got == 1.0, "radius {radius}: share {got}");
        // The checkerboard at r_max 4 (Medium's and High's grid): at the cap 8 offsets, so 4
        // lines take half; where the finest radius is below 4 pixels, the 4 diagonals alone.
        let checkerboard =
            |finest_samples, d| share_on(CoarseGrid::Checkerboard, horizon, 4.0, finest_samples, d, true);
        assert_eq!(checkerboard(16, near), (0.5, 4.0));
        assert_eq!(checkerboard(4, near), (0.25, 4.0));
        let below = (1..200).map(|k| k as f32 * 0.25).find(|&d| (3.0..3.9).contains(&checkerboard(16, d).1));
        let below = below.expect("a depth whose finest radius is 3 to 3.9 pixels");
        assert_eq!(checkerboard(16, below).0, 1.0, "4 lines, the 4 diagonals");
        assert_eq!(checkerboard(4, below).0, 0.5, "2 lines, the 4 diagonals");
    }

    /// Every preset's cap follows from its grid and the eight sectors: each is the smallest
    /// integer cap at which a capped level's ring (the offsets within the level's radius and
    /// beyond `ring_inner_radius`, both read from the twin where the radius reaches the cap)
    /// gives every sector of a camera-facing receiver a sample, from the offsets each texel
    /// takes itself. Low's odd grid at 4 (8 offsets, one per sector; at 2 the ring's four
    /// diagonals reach 4 sectors, at 3 it is empty); Medium's and High's checkerboard at 4 (16
    /// offsets; at 2 and 3 its axial offsets and diagonals reach 6); Ultra's interleaved
    /// checkerboard at 8 (each parity's quarter; at 6 and 7 a parity sees 7, so the blur would
    /// average horizons some texels never saw).
    #[test]
    fn every_preset_cap_is_the_smallest_whose_ring_gives_every_sector_a_sample() {
        use crate::settings::MAX_R_MAX;
        use crate::{Preset, Settings};
        let camera = Camera { view: Mat4::IDENTITY, projection: Mat4::perspective_rh(1.0, 1.0, 0.1, 100.0) };
        let (depth, scale) = (1.0, 4);
        // The fewest sectors any parity's capped ring holds at `cap`, at level 2.
        let fewest_sectors = |preset: Preset, cap: f32| {
            let s = Settings { r_max: cap, ..Settings::preset(preset, 1000.0) };
            let fc = cpu_frame(&s, camera, 16, 16, true).unwrap();
            let (r, inner) = (projected_radius(&fc, depth, scale), ring_inner_radius(&fc, depth, scale));
            assert_eq!(r, cap, "the radius reaches the cap");
            let parities = [[0, 0], [1, 0], [0, 1], [1, 1]];
            (parities.iter())
                .map(|&parity| {
                    let mut seen = [false; HORIZON_SECTORS];
                    for [ox, oy] in grid_offsets(&fc, parity) {
                        let o2 = (ox * ox + oy * oy) as f32;
                        if o2 <= r * r && o2 > inner * inner {
                            seen[Horizon::sector(ox as f32, oy as f32)] = true;
                        }
                    }
                    seen.iter().filter(|&&s| s).count()
                })
                .min()
                .unwrap()
        };
        for preset in Preset::ALL {
            let smallest = (1..=MAX_R_MAX as u32)
                .map(|cap| cap as f32)
                .find(|&cap| fewest_sectors(preset, cap) == HORIZON_SECTORS);
            assert_eq!(smallest, Some(Settings::preset(preset, 1.0).r_max), "{preset:?}");
        }
        assert_eq!([2.0, 3.0].map(|cap| fewest_sectors(Preset::Low, cap)), [4, 0]);
        assert_eq!([2.0, 3.0].map(|cap| fewest_sectors(Preset::High, cap)), [6, 6]);
        assert_eq!([6.0, 7.0].map(|cap| fewest_sectors(Preset::Ultra, cap)), [7, 7]);
    }
}
