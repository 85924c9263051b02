// Per-level AO estimator, shared by the coarse and the finest pass. The including shader
// defines `float level_depth(ivec2 q)` (the eye depth of the level at texel q, 0 = sky), for
// any q within the sampling reach of its pixels (the coarse pass from its workgroup tile, the
// finest straight from the engine's images). Both loops are branch-free: a sample outside the
// level, or on the pixel itself, is masked out of the sum and the count; a sky sample counts
// but adds nothing. CPU twin: src/reference/ao.rs.
#include "poisson.glsl"
#include "directions.glsl"

// The horizon estimator. In the receiver's tangent frame a direction has azimuth phi and
// elevation alpha above the tangent plane, so cos(theta) = sin(alpha) and
// d(omega) = cos(alpha) d(alpha) d(phi): the definition A = (1/pi) Int rho V cos(theta) d(omega)
// gives, for an occluded band of elevations [a0, a1] first hit at distance t, rho(t)
// (sin^2 a1 - sin^2 a0) / 2 per radian of phi, i.e. A = mean over phi of the sum over bands of
// rho(t) (sin^2 a1 - sin^2 a0). Taking each sample as the top of a solid below it (a height
// field, as HBAO and GTAO do), nearest first, a sample at distance t and u = sin^2 alpha above
// the running horizon h adds rho(t) (u - h) (HBAO's accumulation with the exact cosine
// weight). Inside a sphere (u = t^2 / 4R^2, rho linear in t^2) it converges to the closed form
// d_max^2 / (8 R^2); taking the falloff only at the highest sample (GTAO's max of rho u) gives
// a third of it.
//
// The levels order the distances: the finest pass covers the disc of its radius and each
// coarse level the ring of screen radii its finer level does not reach. Per azimuth sector
// (the 8 octants of the tangent plane, from a sample's own offset v projected on it) a level
// keeps, over its ring, U = max u and S = max rho u (both
// order-free, so the grid is walked as it is), and the inner horizon U_in = max u over its
// own samples inside the ring's inner radius, which see at this level's resolution what the
// finer levels integrate (an octant none of them landed in takes the others' mean: at r_max 5
// the inner disc holds only the 4 diagonal offsets). The ring's band [0, U] is taken at its mean falloff S / U, and the
// part below U_in is hidden: the sector adds S max(0, 1 - U_in / U) (exactly HBAO's
// rho (u - h) when the ring holds one sample of the sector). The level's value is the mean
// over the sectors where a ring sample landed in the level (the others taken to be like
// them), and the levels add as their rings do (combine). Level 1 also integrates the finest
// disc itself from the receiver, its inner band: per sector S_in = max rho u over its inner
// samples (horizon_band), which the finest pass takes for the sectors its lines do not replace
// (finest_line_share). Only samples within d_max raise a horizon (beyond it no ray counts); a
// sky sample is an open horizon in its sector. What the approximations cost on the closed
// forms: docs/estimators.md.
//
// Per sample the octant is an index (its quadrant, plus 4 when |b| > |a|), compared once with
// each half of the octants; every accumulator is a max, and a sample not taken offers a value
// that cannot raise it, so each of the six vec4 updates (eight under INNER_BAND) is one select
// and one max; llvmpipe runs every update a sample is given (there is no indexing into the
// accumulators), and the whole walk gives none of the inner ones to an offset that cannot be
// inside the ring. Whether a
// ring sample landed in an octant is the occlusion's sign: it starts at -1, and the ring's
// samples offer rho u >= 0.
struct Horizon {
    vec3 e1;        // the receiver's tangent frame (with its normal n)
    vec3 e2;
    float inv_radius2; // 1 / d_max^2, so that a sample's falloff is a product
    vec4 occlusion; // per octant 0..3 (|a| >= |b|; 4..7 the *_steep): max of rho(t) u over the ring, -1: none
    vec4 top;       // max of u over the ring's samples
    vec4 inner;     // max of u over the samples inside the ring, -1: none
    vec4 occlusion_steep;
    vec4 top_steep;
    vec4 inner_steep;
    // With INNER_BAND only: max of rho(t) u over the samples inside the ring, -1: none (level
    // 1's inner band, the finest disc from the receiver; horizon_band).
    vec4 inner_occlusion;
    vec4 inner_occlusion_steep;
};

// A receiver's empty horizons, with a tangent frame from its normal n (Duff et al. 2017,
// branch-free and orthonormal for every unit n).
Horizon horizon_start(vec3 n) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    Horizon h;
    h.e1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    h.e2 = vec3(b, s + n.y * n.y * a, -n.y);
    h.inv_radius2 = 1.0 / (frame.radius * frame.radius);
    h.occlusion = vec4(-1.0);
    h.top = vec4(0.0);
    h.inner = vec4(-1.0);
    h.occlusion_steep = vec4(-1.0);
    h.top_steep = vec4(0.0);
    h.inner_steep = vec4(-1.0);
    h.inner_occlusion = vec4(-1.0);
    h.inner_occlusion_steep = vec4(-1.0);
    return h;
}

// Adds a sample at offset v from the receiver (normal n) to its octant's horizons: `surface`
// false for sky (it opens its octant), `mask` 0 for a sample not taken, `ring` 1 for a sample
// of the ring, 0 for one inside it; `ring_only` true where the walk knows, once the pipeline is
// specialised, that the sample cannot lie inside the ring (ring is then 1), so that the inner
// horizons, which it could not raise, are not updated. The octant: the quadrant of
// (a, b) = (v . e1, v . e2), and whether |a| < |b|.
void horizon_sample(inout Horizon h, vec3 n, vec3 v, bool surface, float mask, float ring, bool ring_only) {
    float dist2 = max(dot(v, v), 1e-30);
    float elevation = max(0.0, dot(n, v));
    float rho = falloff(dist2, h.inv_radius2);
    float u = (surface && rho > 0.0) ? elevation * elevation / dist2 : 0.0; // sin^2 alpha
    float ea = dot(v, h.e1), eb = dot(v, h.e2);
    float octant = (ea >= 0.0 ? 0.0 : 1.0) + (eb >= 0.0 ? 0.0 : 2.0) + (abs(ea) < abs(eb) ? 4.0 : 0.0);
    bvec4 flat_octant = equal(vec4(octant), vec4(0.0, 1.0, 2.0, 3.0));
    bvec4 steep_octant = equal(vec4(octant), vec4(4.0, 5.0, 6.0, 7.0));
    bool in_ring = mask != 0.0 && ring != 0.0, in_inner = mask != 0.0 && ring == 0.0;
    float occlusion = in_ring ? rho * u : -1.0, top = in_ring ? u : 0.0, inner = in_inner ? u : -1.0;
    h.occlusion = mix(h.occlusion, max(h.occlusion, vec4(occlusion)), flat_octant);
    h.top = mix(h.top, max(h.top, vec4(top)), flat_octant);
    h.occlusion_steep = mix(h.occlusion_steep, max(h.occlusion_steep, vec4(occlusion)), steep_octant);
    h.top_steep = mix(h.top_steep, max(h.top_steep, vec4(top)), steep_octant);
    if (ring_only) return;
    h.inner = mix(h.inner, max(h.inner, vec4(inner)), flat_octant);
    h.inner_steep = mix(h.inner_steep, max(h.inner_steep, vec4(inner)), steep_octant);
    if (INNER_BAND) {
        float inner_occlusion = in_inner ? rho * u : -1.0;
        h.inner_occlusion = mix(h.inner_occlusion, max(h.inner_occlusion, vec4(inner_occlusion)), flat_octant);
        h.inner_occlusion_steep =
            mix(h.inner_occlusion_steep, max(h.inner_occlusion_steep, vec4(inner_occlusion)), steep_octant);
    }
}

// The mean of an octant quantity (octants 0..3 and 4..7) over the octants where a sample landed
// (>= 0; -1: none), 0 where none did.
float mean_where_seen(vec4 flat_octants, vec4 steep_octants) {
    float count = dot(step(vec4(0.0), flat_octants) + step(vec4(0.0), steep_octants), vec4(1.0));
    return count > 0.0 ? dot(max(flat_octants, 0.0) + max(steep_octants, 0.0), vec4(1.0)) / count : 0.0;
}

// A level's horizon AO: per octant S max(0, 1 - U_in / U), averaged over the octants seen.
float horizon_result(Horizon h) {
    // An octant where no inner sample landed takes the mean inner horizon of those where one
    // did (0 when none did), as the octants without a ring sample are taken to be like the others.
    vec4 seen_inner = step(vec4(0.0), h.inner), seen_inner_steep = step(vec4(0.0), h.inner_steep);
    float inner_mean = mean_where_seen(h.inner, h.inner_steep);
    vec4 inner = mix(vec4(inner_mean), h.inner, seen_inner);
    vec4 inner_steep = mix(vec4(inner_mean), h.inner_steep, seen_inner_steep);
    vec4 visible = max(h.occlusion, 0.0) * max(vec4(0.0), 1.0 - inner / max(h.top, vec4(1e-30)));
    vec4 visible_steep = max(h.occlusion_steep, 0.0) * max(vec4(0.0), 1.0 - inner_steep / max(h.top_steep, vec4(1e-30)));
    vec4 seen = step(vec4(0.0), h.occlusion) + step(vec4(0.0), h.occlusion_steep);
    float sectors = dot(seen, vec4(1.0));
    return sectors > 0.0 ? dot(visible + visible_steep, vec4(1.0)) / sectors : 0.0;
}

// The inner band: the disc inside the ring (the finest pass's), from the receiver, at this
// level's resolution: per octant S_in = max of rho u over the inner samples (the band [0, U_in]
// at its mean falloff, as the ring's), averaged over the octants an inner sample landed in.
float horizon_band(Horizon h) {
    return mean_where_seen(h.inner_occlusion, h.inner_occlusion_steep);
}

// Adds the sample at texel q to (sum, count) and, for the horizon estimator, to h (`ring` and
// `ring_only` as in horizon_sample); `inside` masks it out.
void ao_sample(ivec2 q, float inside, float ring, bool ring_only, ivec2 extent, vec4 ray, vec3 pos, vec3 n,
               inout float sum, inout float count, inout Horizon h) {
    bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
    float mask = in_level ? inside : 0.0;
    float dq = level_depth(q);
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) {
        sum += dq != 0.0 ? occlusion_term(n, eye_position_at(q, ray, dq) - pos) * mask : 0.0;
    } else {
        // A sky sample is placed at the receiver's depth, only to find its octant.
        vec3 at = eye_position_at(q, ray, dq != 0.0 ? dq : -pos.z);
        horizon_sample(h, n, at - pos, dq != 0.0, mask, ring, ring_only);
    }
    count += mask;
}

// A level's two values: published, its mean and sample count; horizon, its ring's AO and the
// ring's with the inner band's (`inner_band`: level 1 under INNER_BAND; elsewhere the ring's
// again, the level covering the same distances in both).
vec2 level_result(float sum, float count, Horizon h, bool inner_band) {
    if (ESTIMATOR == ESTIMATOR_HORIZON) {
        float ring = horizon_result(h);
        return vec2(ring, inner_band ? ring + horizon_band(h) : ring);
    }
    return count == 0.0 ? vec2(0.0) : vec2(sum / count, count);
}

// The grid's offsets form one or two classes (CHECKERBOARD): both coordinates odd (odd = 1),
// or both even (odd = 0; the origin is not an offset). The largest offset of a class not
// beyond `radius` texels (odd: -1 for none; even: 0, the origin alone).
int largest_offset(float radius, int odd) {
    int o = int(radius);
    return o - ((o + odd) & 1);
}

// The first offset of an interleaved row or column of a class whose largest offset within the
// cap is `full`: the offsets -full, -full + 2, ... are dealt out in turn to the two parities,
// and the walk starts at the first of this `parity`'s that is not below -reach.
int first_interleaved_offset(int full, int reach, int parity) {
    int o = -full + 2 * parity;
    return o + 4 * ((max(0, -reach - o) + 3) / 4);
}

// Whether grid offset (ox, oy) is sampled by a texel of radius r, and whether it lies in the
// ring beyond `inner` (ao_sample's `inside` and `ring`): published, the square of half-width r;
// horizon, the disc of radius r, and none of it where the ring is empty (r <= inner: the finer
// levels reach the whole radius, and the level adds 0) unless the level takes its inner band.
// The origin is never sampled.
vec2 grid_weights(int ox, int oy, float r, float inner, bool inner_band) {
    float offset = CHECKERBOARD && ox == 0 && oy == 0 ? 0.0 : 1.0;
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) return vec2(float(max(abs(ox), abs(oy))) > r ? 0.0 : offset, 1.0);
    float o2 = float(ox * ox + oy * oy);
    return vec2((inner_band || r > inner) && o2 <= r * r ? offset : 0.0, o2 > inner * inner ? 1.0 : 0.0);
}

// The largest offset within the largest r_max (settings::MAX_R_MAX, 8; tests/interface.rs
// checks the two agree): the whole walk's bound.
const int GRID_MAX_OFFSET = 8;
// The largest offset within MAX_R_MAX / 2, the largest inner radius.
const int INNER_MAX_OFFSET = 4;

// Whether (ox, oy) is an offset of the grid (CHECKERBOARD; twin: CoarseGrid::has).
bool on_grid(int ox, int oy) {
    bool odd = (ox & oy & 1) == 1, even = ((ox | oy) & 1) == 0 && (ox != 0 || oy != 0);
    return odd || (CHECKERBOARD && even);
}

// Whether offset (ox, oy) lies beyond half the cap: 4 |o|^2 > GRID_RADIUS2 = floor(r_max^2)
// means |o| > r_max / 2, which no ring's inner radius (half the finer level's capped radius)
// exceeds, so such an offset is always in the ring and never in the inner disc.
bool beyond_half_cap(int ox, int oy) {
    return 4 * (ox * ox + oy * oy) > GRID_RADIUS2;
}

// Whether (ox, oy) is an offset of the grid within the cap's pattern (GRID_RADIUS2), which no
// texel's radius exceeds.
bool in_grid_pattern(int ox, int oy) {
    int o2 = ESTIMATOR == ESTIMATOR_PUBLISHED ? max(ox * ox, oy * oy) : ox * ox + oy * oy;
    return on_grid(ox, oy) && o2 <= GRID_RADIUS2;
}

// AO of the pixel p (depth d, normal n) at a coarse level: the grid's offsets (+-1, +-3, ...
// on both axes, and with CHECKERBOARD 0, +-2, ... on both as well) within the projected radius
// (grid_weights), or with INTERLEAVE the quarter of each class that p's parity takes.
// WHOLE_GRID (not interleaved) walks the cap's whole pattern unrolled, each offset beyond the
// texel's own radius masked out (the module picks it at the levels where some texel reaches
// the cap, whose SIMD rows would walk the whole pattern in loops anyway, at a loop's cost per
// offset); otherwise the loops are bounded by the texel's radius. The two walks take the same
// samples, and the result does not depend on their order. Returns level_result's two values
// (published: the count of the whole pattern).
vec2 ao_grid(ivec2 p, ivec2 extent, uint scale, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(scale);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, scale);
    // The ring starts where the finer level's disc ends (at level 1, the finest disc, whatever
    // its sample count: inside it level 1 takes its inner band).
    float inner = 0.5 * projected_radius(d, scale / 2u);
    bool inner_band = INNER_BAND && scale == 2u;
    float sum = 0.0, count = 0.0;
    Horizon h = horizon_start(n);
    if (WHOLE_GRID && !INTERLEAVE) {
        [[unroll]] for (int oy = -GRID_MAX_OFFSET; oy <= GRID_MAX_OFFSET; oy++) {
            [[unroll]] for (int ox = -GRID_MAX_OFFSET; ox <= GRID_MAX_OFFSET; ox++) {
                if (!in_grid_pattern(ox, oy)) continue;
                vec2 w = grid_weights(ox, oy, r, inner, inner_band);
                ao_sample(p + ivec2(ox, oy), w.x, w.y, beyond_half_cap(ox, oy), extent, ray, pos, n, sum, count, h);
            }
        }
        return level_result(sum, count, h, inner_band);
    }
    // The loops walk no offset the radius masks out; neighbouring texels have similar radii,
    // so SIMD rows stay nearly full. The horizon estimator walks none when its ring is empty
    // and each row only as far as the disc (at r_max 5, 16 of the odd square's 36 offsets).
    bool empty = ESTIMATOR == ESTIMATOR_HORIZON && r <= inner && !inner_band;
    ivec2 parity = (p ^ ivec2(frame.grid_phase, frame.grid_phase >> 1)) & 1;
    int step = INTERLEAVE ? 4 : 2;
    for (int odd = 1; odd >= (CHECKERBOARD ? 0 : 1); odd--) {
        int reach = empty ? -1 : largest_offset(min(frame.max_radius_pixels, r), odd);
        int full = largest_offset(frame.max_radius_pixels, odd);
        int first_y = INTERLEAVE ? first_interleaved_offset(full, reach, parity.y) : -reach;
        for (int oy = first_y; oy <= reach; oy += step) {
            // The disc's half-width in this row, a little generous: grid_weights is the exact
            // test.
            int row_reach = ESTIMATOR == ESTIMATOR_HORIZON
                ? min(reach, largest_offset(sqrt(max(0.0, r * r - float(oy * oy))) + 1e-3, odd))
                : reach;
            int first_x = INTERLEAVE ? first_interleaved_offset(full, row_reach, parity.x) : -row_reach;
            for (int ox = first_x; ox <= row_reach; ox += step) {
                vec2 w = grid_weights(ox, oy, r, inner, inner_band);
                ao_sample(p + ivec2(ox, oy), w.x, w.y, false, extent, ray, pos, n, sum, count, h);
            }
        }
    }
    // Interleaved, level 1 walks its inner disc whole: a quarter of it would leave its inner
    // horizons and band 1 of the odd grid's 4 inner offsets at r_max 5, 3 of its 12 at r_max 8,
    // for 8 sectors. The
    // offsets of this texel's quarter are walked twice, which changes nothing: every horizon
    // accumulator is a max (and the horizon estimator returns no count).
    // Unrolled over the grid's offsets within r_max / 2, the largest inner radius.
    if (INTERLEAVE && ESTIMATOR == ESTIMATOR_HORIZON && scale == 2u) {
        [[unroll]] for (int oy = -INNER_MAX_OFFSET; oy <= INNER_MAX_OFFSET; oy++) {
            [[unroll]] for (int ox = -INNER_MAX_OFFSET; ox <= INNER_MAX_OFFSET; ox++) {
                if (!in_grid_pattern(ox, oy) || beyond_half_cap(ox, oy)) continue;
                vec2 w = grid_weights(ox, oy, r, inner, true);
                ao_sample(p + ivec2(ox, oy), w.x * (1.0 - w.y), 0.0, false, extent, ray, pos, n, sum, count, h);
            }
        }
    }
    // Interleaved, the samples taken are about a quarter of the pattern (exactly on the odd
    // grid; on the checkerboard the even offsets, an odd number per axis, deal a row and a
    // column more to some parities): the published average estimates the whole pattern's, and
    // four times the count stands for the whole pattern's, as the combine weighs it.
    vec2 result = level_result(sum, count, h, inner_band);
    return INTERLEAVE && ESTIMATOR == ESTIMATOR_PUBLISHED ? vec2(result.x, 4.0 * result.y) : result;
}

// A finest-level offset o turned by this frame's angle (with the temporal filter, which then
// averages other samples every frame).
vec2 frame_rotated(vec2 o) {
    vec2 c = frame.sample_rotation;
    return TEMPORAL ? vec2(c.x * o.x - c.y * o.y, c.y * o.x + c.x * o.y) : o;
}

// AO of the pixel p at the finest level: the first FINEST_SAMPLES points of the Poisson disk,
// rotated by this frame's angle (with the temporal filter) and scaled by the projected radius,
// each offset rounded to the texel it lands in.
vec2 ao_poisson(ivec2 p, ivec2 extent, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(1u);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, 1u);
    vec2 centre = vec2(p) + 0.5;
    float sum = 0.0, count = 0.0;
    Horizon h = horizon_start(n);
    [[unroll]] for (int k = 0; k < min(FINEST_SAMPLES, POISSON_MAX); ++k) {
        ivec2 q = ivec2(floor(centre + frame_rotated(POISSON[k]) * r));
        ao_sample(q, q == p ? 0.0 : 1.0, 1.0, true, extent, ray, pos, n, sum, count, h);
    }
    return level_result(sum, count, h, false);
}

// The horizon estimator at the finest level: FINEST_DIRECTIONS lines from the pixel (from
// DIRECTIONS, rotated by this frame's angle with the temporal filter), each walked in
// FINEST_STEPS steps at (j + 1/2) / FINEST_STEPS of the projected radius, nearest first, so
// that along each the samples add HBAO's rho(t) (u - h) over the running horizon h (see
// Horizon above): exact where the line is an azimuth of the tangent plane, which a screen line
// is only where the view lies along n (docs/estimators.md, "The screen line is not an
// azimuth"). The mean over the lines is the disc's AO: no octant takes a maximum over
// azimuths, so more steps only refine the integral along a line and more lines the mean over
// azimuths. A line counts once a step of it lands in the image; a sky step opens nothing and
// raises nothing. Returns (AO, steps taken).
vec2 ao_lines(ivec2 p, ivec2 extent, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(1u);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, 1u);
    vec2 centre = vec2(p) + 0.5;
    float inv_radius2 = 1.0 / (frame.radius * frame.radius);
    float occlusion = 0.0, lines = 0.0, count = 0.0;
    [[unroll]] for (int i = 0; i < FINEST_DIRECTIONS; ++i) {
        vec2 dir = frame_rotated(DIRECTIONS[i * (DIRECTIONS_MAX / FINEST_DIRECTIONS)]);
        float horizon = 0.0, line = 0.0, seen = 0.0;
        [[unroll]] for (int j = 0; j < FINEST_STEPS; ++j) {
            ivec2 q = ivec2(floor(centre + dir * (r * (float(j) + 0.5) / float(FINEST_STEPS))));
            bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent)) && q != p;
            float dq = in_level ? level_depth(q) : 0.0;
            vec3 v = eye_position_at(q, ray, dq != 0.0 ? dq : -pos.z) - pos;
            float dist2 = max(dot(v, v), 1e-30);
            float elevation = max(0.0, dot(n, v));
            float rho = falloff(dist2, inv_radius2);
            float u = (dq != 0.0 && rho > 0.0) ? elevation * elevation / dist2 : 0.0;
            line += rho * max(0.0, u - horizon);
            horizon = max(horizon, u);
            seen = in_level ? 1.0 : seen;
            count += in_level ? 1.0 : 0.0;
        }
        occlusion += line * seen;
        lines += seen;
    }
    return vec2(lines > 0.0 ? occlusion / lines : 0.0, count);
}

// AO of the pixel p at the finest level: the published estimator's Poisson disk, or the
// horizon estimator's lines.
vec2 ao_finest(ivec2 p, ivec2 extent, float d, vec3 n) {
    return ESTIMATOR == ESTIMATOR_HORIZON ? ao_lines(p, extent, d, n) : ao_poisson(p, extent, d, n);
}
