// Per-level AO estimator, shared by the coarse and the finest pass. The including shader
// defines `float level_depth(ivec2 q)`: the eye depth of the level at texel q (0 = sky), for
// any q within the sampling reach of its pixels (the coarse pass from its workgroup tile, the
// finest straight from the engine's depth). Both loops are branch-free: a sample outside the
// level, or on the pixel itself, is masked out of the sum and the count; a sky sample counts
// but adds nothing. CPU twin: src/reference/ao.rs.
#include "poisson.glsl"

// Adds the sample at texel q (which must lie in the tile) to (sum, count).
void ao_sample(ivec2 q, float inside, ivec2 extent, vec4 ray, vec3 pos, vec3 n, inout float sum, inout float count) {
    bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
    float mask = in_level ? inside : 0.0;
    float dq = level_depth(q);
    float term = occlusion_term(n, eye_position_at(q, ray, dq) - pos);
    sum += dq != 0.0 ? term * mask : 0.0;
    count += mask;
}

// AO of the pixel p (depth d, normal n) at a coarse level: the dense grid of odd offsets
// (+-1, +-3, +-5, ...) within the projected radius. Returns (AO, sample count).
vec2 ao_grid(ivec2 p, ivec2 extent, uint scale, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(scale);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, scale);
    // The largest odd offset r_max allows; the loop bounds are uniform, the radius a mask.
    int reach = int(frame.ao_params.y);
    reach -= 1 - (reach & 1);
    float sum = 0.0, count = 0.0;
    for (int oy = -reach; oy <= reach; oy += 2) {
        float row = float(abs(oy)) > r ? 0.0 : 1.0;
        for (int ox = -reach; ox <= reach; ox += 2) {
            float inside = float(abs(ox)) > r ? 0.0 : row;
            ao_sample(p + ivec2(ox, oy), inside, extent, ray, pos, n, sum, count);
        }
    }
    return vec2(count > 0.0 ? sum / count : 0.0, count);
}

// AO of the pixel p at the finest level: the first FINEST_SAMPLES points of the Poisson disk
// scaled by the projected radius, each offset rounded to the texel it lands in.
vec2 ao_poisson(ivec2 p, ivec2 extent, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec4 ray = ray_coefficients(1u);
    vec3 pos = eye_position_at(p, ray, d);
    float r = projected_radius(d, 1u);
    vec2 centre = vec2(p) + 0.5;
    float sum = 0.0, count = 0.0;
    [[unroll]] for (int k = 0; k < min(FINEST_SAMPLES, POISSON_MAX); ++k) {
        ivec2 q = ivec2(floor(centre + POISSON[k] * r));
        ao_sample(q, q == p ? 0.0 : 1.0, extent, ray, pos, n, sum, count);
    }
    return vec2(count > 0.0 ? sum / count : 0.0, count);
}
