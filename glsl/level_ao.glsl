// Per-level AO estimator, shared by the coarse and the finest pass. The including shader
// defines `float level_depth(ivec2 q)` (the eye depth of the level at texel q, 0 = sky) and,
// for the solid-angle estimator, `vec3 level_normal(ivec2 q, float dq)` (its eye-space normal, given its depth), for any
// q within the sampling reach of its pixels (the coarse pass from its workgroup tile, the
// finest straight from the engine's images). Both loops are branch-free: a sample outside the
// level, or on the pixel itself, is masked out of the sum and the count; a sky sample counts
// but adds nothing. CPU twin: src/reference/ao.rs.
#include "poisson.glsl"

// A texel whose surface the camera sees at a cosine below this is taken at this cosine: the
// patch it stands for grows as 1 / cosine, beyond what one sample's depth and (averaged)
// normal can tell about it.
const float MIN_VIEW_COSINE = 0.1;
const float PI = 3.14159265358979;

// The solid-angle estimator's term for the sample at eye position pq (depth dq, normal nq),
// seen from the receiver at offset v = pq - pos with normal n, standing for `texels` texels
// of its level: rho(|v|) (n . v^) times the solid angle, from the receiver, of the patch of
// surface those texels show. A texel of area `texel_area` on the image plane at unit depth
// shows, on a surface whose normal makes the cosine c_view with the camera ray (the ray's own
// cosine to the view axis being c_ray), a patch of area texel_area dq^2 c_ray / c_view. Seen
// from the receiver its far-field solid angle is w = area |nq . v^| / |v|^2; a patch near
// the receiver subtends less than that (w grows without bound, a patch at most a hemisphere),
// so the term takes the exact solid angle of a disc of solid angle w in the far field,
// 2 pi (1 - 1 / sqrt(1 + w / pi)), seen face on at the same distance.
float solid_angle_term(vec3 n, vec3 v, vec3 pq, float dq, vec3 nq, float texels, float texel_area) {
    float dist2 = max(dot(v, v), 1e-30);
    float falloff = max(0.0, 1.0 - dist2 / (frame.radius * frame.radius));
    float inv_dist = inversesqrt(dist2);
    float inv_ray = inversesqrt(dot(pq, pq));
    float view_cosine = max(abs(dot(nq, pq)) * inv_ray, MIN_VIEW_COSINE);
    float facing = max(0.0, dot(n, v)) * inv_dist;
    float patch_facing = abs(dot(nq, v)) * inv_dist;
    float patch_area = texels * texel_area * dq * dq * (dq * inv_ray) / view_cosine;
    float far_field = patch_area * patch_facing / dist2;
    float solid_angle = 2.0 * PI * (1.0 - inversesqrt(1.0 + far_field / PI));
    return falloff * facing * solid_angle / PI;
}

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
// coarse level the ring of screen radii its finer level does not reach (as the solid-angle
// variant). Per azimuth sector (the 8 octants of the tangent plane, from a sample's own
// offset v projected on it) a level keeps, over its ring, U = max u and S = max rho u (both
// order-free, so the grid is walked as it is), and the inner horizon U_in = max u over its
// own samples inside the ring's inner radius, which see at this level's resolution what the
// finer levels integrate. The ring's band [0, U] is taken at its mean falloff S / U, and the
// part below U_in is hidden: the sector adds S max(0, 1 - U_in / U) (exactly HBAO's
// rho (u - h) when the ring holds one sample of the sector). The level's value is the mean
// over the sectors where a ring sample landed in the level (the others taken to be like
// them), and the levels add as their rings do (combine). Only samples within d_max raise a
// horizon (beyond it no ray counts); a sky sample is an open horizon in its sector.
// The sector's horizon is the max over its samples, so a horizon that varies within the
// sector is taken at its highest (with 4 quadrants the corner's closed form came out +68%,
// with 8 octants +24%); the max of rho u within a ring takes the falloff at the ring's
// outer part (the sphere interior comes out 10-16% low). Sectors could not be averaged
// instead: a wall beside the receiver puts all its samples at one azimuth, at every
// elevation, and only the highest is its horizon.
struct Horizon {
    vec3 e1;        // the receiver's tangent frame (with its normal n)
    vec3 e2;
    vec4 occlusion; // per octant (|a| >= |b|: this, else the *_steep): max of rho(t) u over the ring
    vec4 top;       // max of u over the ring's samples
    vec4 inner;     // max of u over the samples inside the ring
    vec4 seen;      // 1 when a ring sample landed in the level
    vec4 occlusion_steep;
    vec4 top_steep;
    vec4 inner_steep;
    vec4 seen_steep;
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
    h.occlusion = vec4(0.0);
    h.top = vec4(0.0);
    h.inner = vec4(0.0);
    h.seen = vec4(0.0);
    h.occlusion_steep = vec4(0.0);
    h.top_steep = vec4(0.0);
    h.inner_steep = vec4(0.0);
    h.seen_steep = vec4(0.0);
    return h;
}

// Adds a sample at offset v from the receiver (normal n) to its octant's horizons: `surface`
// false for sky (it opens its octant), `mask` 0 for a sample not taken, `ring` 1 for a sample
// of the ring, 0 for one inside it. The octant: the quadrant of (a, b) = (v . e1, v . e2), and
// whether |a| < |b|.
void horizon_sample(inout Horizon h, vec3 n, vec3 v, bool surface, float mask, float ring) {
    float dist2 = max(dot(v, v), 1e-30);
    float elevation = max(0.0, dot(n, v));
    float falloff = max(0.0, 1.0 - dist2 / (frame.radius * frame.radius));
    float u = (surface && falloff > 0.0) ? elevation * elevation / dist2 : 0.0; // sin^2 alpha
    float ea = dot(v, h.e1), eb = dot(v, h.e2);
    float a = ea >= 0.0 ? 1.0 : 0.0;
    float b = eb >= 0.0 ? 1.0 : 0.0;
    float steep = abs(ea) < abs(eb) ? 1.0 : 0.0;
    vec4 quadrant = mask * vec4(a * b, (1.0 - a) * b, a * (1.0 - b), (1.0 - a) * (1.0 - b));
    vec4 flat_ring = (ring * (1.0 - steep)) * quadrant, flat_inner = ((1.0 - ring) * (1.0 - steep)) * quadrant;
    vec4 steep_ring = (ring * steep) * quadrant, steep_inner = ((1.0 - ring) * steep) * quadrant;
    h.occlusion = max(h.occlusion, flat_ring * (falloff * u));
    h.top = max(h.top, flat_ring * u);
    h.inner = max(h.inner, flat_inner * u);
    h.seen = max(h.seen, flat_ring);
    h.occlusion_steep = max(h.occlusion_steep, steep_ring * (falloff * u));
    h.top_steep = max(h.top_steep, steep_ring * u);
    h.inner_steep = max(h.inner_steep, steep_inner * u);
    h.seen_steep = max(h.seen_steep, steep_ring);
}

// A level's horizon AO: per octant S max(0, 1 - U_in / U), averaged over the octants seen.
float horizon_result(Horizon h) {
    vec4 visible = h.occlusion * max(vec4(0.0), 1.0 - h.inner / max(h.top, vec4(1e-30)));
    vec4 visible_steep = h.occlusion_steep * max(vec4(0.0), 1.0 - h.inner_steep / max(h.top_steep, vec4(1e-30)));
    float sectors = dot(h.seen + h.seen_steep, vec4(1.0));
    return sectors > 0.0 ? dot(visible + visible_steep, vec4(1.0)) / sectors : 0.0;
}

// Adds the sample at texel q, standing for `texels` texels of the level, to (sum, count) and,
// for the horizon estimator, to h (`ring` as in horizon_sample); `inside` masks it out.
void ao_sample(ivec2 q, float inside, float ring, float texels, ivec2 extent, vec4 ray, vec3 pos, vec3 n,
               inout float sum, inout float count, inout Horizon h) {
    bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
    float mask = in_level ? inside : 0.0;
    float dq = level_depth(q);
    vec3 pq = eye_position_at(q, ray, dq);
    float term;
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) {
        term = occlusion_term(n, pq - pos);
    } else if (ESTIMATOR == ESTIMATOR_SOLID_ANGLE) {
        term = solid_angle_term(n, pq - pos, pq, dq, level_normal(q, dq), texels, abs(ray.x * ray.z));
    } else {
        // A sky sample is placed at the receiver's depth, only to find its octant.
        vec3 at = dq != 0.0 ? pq : eye_position_at(q, ray, -pos.z);
        horizon_sample(h, n, at - pos, dq != 0.0, mask, ring);
        term = 0.0;
    }
    sum += dq != 0.0 ? term * mask : 0.0;
    count += mask;
}

// A level's result from its sum and count. The published estimator averages. The solid-angle
// one has summed its samples' shares of the hemisphere; where fewer samples landed in the
// level than the pattern has (`expected`: outside the image, or on the pixel itself), the
// missing ones are taken to be like the rest.
vec2 level_result(float sum, float count, float expected) {
    if (count == 0.0) return vec2(0.0);
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) return vec2(sum / count, count);
    return vec2(sum * expected / count, count);
}

// The largest odd offset not beyond `radius` texels (-1: none).
int largest_odd_offset(float radius) {
    int o = int(radius);
    return o - (1 - (o & 1));
}

// The first offset of an interleaved row or column: the grid's offsets -full, -full + 2, ...
// are dealt out in turn to the two parities, and the walk starts at the first of this
// `parity`'s that is not below -reach.
int first_interleaved_offset(int full, int reach, int parity) {
    int o = -full + 2 * parity;
    return o + 4 * ((max(0, -reach - o) + 3) / 4);
}

// AO of the pixel p (depth d, normal n) at a coarse level: the dense grid of odd offsets
// (+-1, +-3, +-5, ...) within the projected radius (published: a square of that half-width;
// solid angle: the ring beyond half the finer level's radius), or with INTERLEAVE the quarter
// of it that p's parity takes. Returns (AO, sample count), the count of the whole pattern.
vec2 ao_grid(ivec2 p, ivec2 extent, uint scale, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(scale);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, scale);
    float inner = 0.5 * projected_radius(d, scale / 2u);
    // The loops walk no offset the radius masks out; neighbouring texels have similar radii,
    // so SIMD rows stay nearly full.
    int reach = largest_odd_offset(min(frame.max_radius_pixels, r));
    int full = largest_odd_offset(frame.max_radius_pixels);
    ivec2 parity = (p ^ ivec2(frame.grid_phase, frame.grid_phase >> 1)) & 1;
    ivec2 first = INTERLEAVE ? ivec2(first_interleaved_offset(full, reach, parity.x),
                                     first_interleaved_offset(full, reach, parity.y))
                             : ivec2(-reach);
    int step = INTERLEAVE ? 4 : 2;
    float sum = 0.0, count = 0.0;
    Horizon h = horizon_start(n);
    for (int oy = first.y; oy <= reach; oy += step) {
        float row = float(abs(oy)) > r ? 0.0 : 1.0;
        for (int ox = first.x; ox <= reach; ox += step) {
            float inside, ring = 1.0;
            float o2 = float(ox * ox + oy * oy);
            if (ESTIMATOR == ESTIMATOR_PUBLISHED) {
                inside = float(abs(ox)) > r ? 0.0 : row;
            } else if (ESTIMATOR == ESTIMATOR_SOLID_ANGLE) {
                inside = (o2 > inner * inner && o2 <= r * r) ? 1.0 : 0.0;
            } else {
                // The whole disc: the ring, and inside it the samples of the inner horizon.
                inside = o2 <= r * r ? 1.0 : 0.0;
                ring = o2 > inner * inner ? 1.0 : 0.0;
            }
            // The grid has one sample per 2x2 texels.
            ao_sample(p + ivec2(ox, oy), inside, ring, 4.0, extent, ray, pos, n, sum, count, h);
        }
    }
    // Interleaved, the samples taken are a quarter of the pattern: the published average
    // estimates the whole pattern's, and the solid-angle sum is scaled to the whole ring by
    // `expected / count`; the count returned is the whole pattern's, as the combine weighs it.
    if (ESTIMATOR == ESTIMATOR_HORIZON) return vec2(horizon_result(h), count);
    vec2 result = level_result(sum, count, PI * (r * r - inner * inner) / 4.0);
    return INTERLEAVE ? vec2(result.x, 4.0 * result.y) : result;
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
    float samples = float(min(FINEST_SAMPLES, POISSON_MAX));
    float texels = PI * r * r / samples;
    float sum = 0.0, count = 0.0;
    Horizon h = horizon_start(n);
    vec2 c = frame.sample_rotation;
    [[unroll]] for (int k = 0; k < min(FINEST_SAMPLES, POISSON_MAX); ++k) {
        vec2 o = TEMPORAL ? vec2(c.x * POISSON[k].x - c.y * POISSON[k].y, c.y * POISSON[k].x + c.x * POISSON[k].y)
                          : POISSON[k];
        ivec2 q = ivec2(floor(centre + o * r));
        ao_sample(q, q == p ? 0.0 : 1.0, 1.0, texels, extent, ray, pos, n, sum, count, h);
    }
    if (ESTIMATOR == ESTIMATOR_HORIZON) return vec2(horizon_result(h), count);
    return level_result(sum, count, samples);
}
