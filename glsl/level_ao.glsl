// Per-level AO estimator, shared by the coarse and the finest pass. The including shader
// declares `float tile_depth[]` (eye depths of the level, 0 = sky) with origin `tile_origin`
// and side `tile_side`, and provides `tile_depth_at(texel)`. CPU twin: src/reference/ao.rs.
#include "poisson.glsl"

// Adds the contribution of the sample at texel q to (sum, count). Samples outside the level
// and the pixel itself are not samples; sky samples count but contribute nothing.
void ao_sample(ivec2 q, ivec2 extent, uint scale, vec3 pos, vec3 n, inout float sum, inout float count) {
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, extent))) return;
    float dq = tile_depth_at(q);
    count += 1.0;
    if (dq == 0.0) return;
    vec3 v = eye_position(q, scale, dq) - pos;
    float dist2 = dot(v, v);
    if (!(dist2 > 0.0)) return;
    sum += falloff(dist2) * max(0.0, dot(n, v) * inversesqrt(dist2));
}

// AO of the pixel p (depth d, normal n) at a coarse level: the dense grid of odd offsets
// (+-1, +-3, +-5, ...) within the projected radius. Returns (AO, sample count).
vec2 ao_grid(ivec2 p, ivec2 extent, uint scale, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec3 pos = eye_position(p, scale, d);
    float r = projected_radius(d, scale);
    float sum = 0.0, count = 0.0;
    for (int oy = -7; oy <= 7; oy += 2) {
        if (float(abs(oy)) > r) continue;
        for (int ox = -7; ox <= 7; ox += 2) {
            if (float(abs(ox)) > r) continue;
            ao_sample(p + ivec2(ox, oy), extent, scale, pos, n, sum, count);
        }
    }
    return vec2(count > 0.0 ? sum / count : 0.0, count);
}

// AO of the pixel p at the finest level: the Poisson disk scaled by the projected radius,
// each offset rounded to the texel it lands in.
vec2 ao_poisson(ivec2 p, ivec2 extent, float d, vec3 n) {
    if (d == 0.0) return vec2(0.0);
    vec3 pos = eye_position(p, 1u, d);
    float r = projected_radius(d, 1u);
    float sum = 0.0, count = 0.0;
    for (int k = 0; k < POISSON_COUNT; ++k) {
        ivec2 q = ivec2(floor(vec2(p) + 0.5 + POISSON[k] * r));
        if (q == p) continue;
        ao_sample(q, extent, 1u, pos, n, sum, count);
    }
    return vec2(count > 0.0 ? sum / count : 0.0, count);
}
