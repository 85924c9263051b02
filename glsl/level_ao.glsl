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

// Adds the sample at texel q, standing for `texels` texels of the level, to (sum, count);
// `inside` masks it out.
void ao_sample(ivec2 q, float inside, float texels, ivec2 extent, vec4 ray, vec3 pos, vec3 n, inout float sum,
               inout float count) {
    bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
    float mask = in_level ? inside : 0.0;
    float dq = level_depth(q);
    vec3 pq = eye_position_at(q, ray, dq);
    float term;
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) {
        term = occlusion_term(n, pq - pos);
    } else {
        term = solid_angle_term(n, pq - pos, pq, dq, level_normal(q, dq), texels, abs(ray.x * ray.z));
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
    for (int oy = first.y; oy <= reach; oy += step) {
        float row = float(abs(oy)) > r ? 0.0 : 1.0;
        for (int ox = first.x; ox <= reach; ox += step) {
            float inside;
            if (ESTIMATOR == ESTIMATOR_PUBLISHED) {
                inside = float(abs(ox)) > r ? 0.0 : row;
            } else {
                float o2 = float(ox * ox + oy * oy);
                inside = (o2 > inner * inner && o2 <= r * r) ? 1.0 : 0.0;
            }
            // The grid has one sample per 2x2 texels.
            ao_sample(p + ivec2(ox, oy), inside, 4.0, extent, ray, pos, n, sum, count);
        }
    }
    // Interleaved, the samples taken are a quarter of the pattern: the published average
    // estimates the whole pattern's, and the solid-angle sum is scaled to the whole ring by
    // `expected / count`; the count returned is the whole pattern's, as the combine weighs it.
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
    vec2 c = frame.sample_rotation;
    [[unroll]] for (int k = 0; k < min(FINEST_SAMPLES, POISSON_MAX); ++k) {
        vec2 o = TEMPORAL ? vec2(c.x * POISSON[k].x - c.y * POISSON[k].y, c.y * POISSON[k].x + c.x * POISSON[k].y)
                          : POISSON[k];
        ivec2 q = ivec2(floor(centre + o * r));
        ao_sample(q, q == p ? 0.0 : 1.0, texels, extent, ray, pos, n, sum, count);
    }
    return level_result(sum, count, samples);
}
