// Bilateral upsample of the coarser level's (max, average, count) and the combine with this
// level's AO. The including shader defines `vec4 coarse_geometry_at(ivec2 c)` (decoded normal,
// eye depth) and `vec3 coarse_value_at(ivec2 c)` (max, sum = average * count, count) of the
// coarser level's texel c (coarser_level.glsl). CPU twin: src/reference/upsample.rs.

// The four coarser texels nearest a texel p, c0 + (k & 1, k >> 1) for k = 0 to 3 with
// c0 = (p + 1) / 2 - 1, clamped to the coarser level.
struct UpsampleTaps {
    vec4 geometry[4];
    vec3 value[4];
};

UpsampleTaps texel_taps(ivec2 p) {
    ivec2 last = ivec2(pc.src_extent) - 1;
    ivec2 c0 = ((p + 1) >> 1) - 1;
    UpsampleTaps taps;
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 c = clamp(c0 + ivec2(k & 1, k >> 1), ivec2(0), last);
        taps.geometry[k] = coarse_geometry_at(c);
        taps.value[k] = coarse_value_at(c);
    }
    return taps;
}

// The coarser texels that a 2x2 block of this level's texels (2b to 2b + 1) upsamples from:
// each texel's four taps lie among the coarser texels b - 1 to b + 1 (row-major, clamped to
// the level), so the block reads these nine once instead of four per texel.
struct CoarserBlock {
    vec4 geometry[9];
    vec3 value[9];
};

CoarserBlock coarser_block(ivec2 b) {
    ivec2 last = ivec2(pc.src_extent) - 1;
    CoarserBlock block;
    [[unroll]] for (int k = 0; k < 9; ++k) {
        ivec2 c = clamp(b - 1 + ivec2(k % 3, k / 3), ivec2(0), last);
        block.geometry[k] = coarse_geometry_at(c);
        block.value[k] = coarse_value_at(c);
    }
    return block;
}

// The taps of the block's texel 2b + corner (corner 0 or 1 on each axis): its c0 is b - 1 +
// corner, the block's texel `corner`.
UpsampleTaps block_taps(CoarserBlock block, ivec2 corner) {
    UpsampleTaps taps;
    [[unroll]] for (int k = 0; k < 4; ++k) {
        int i = (corner.y + (k >> 1)) * 3 + corner.x + (k & 1);
        taps.geometry[k] = block.geometry[i];
        taps.value[k] = block.value[i];
    }
    return taps;
}

// Bilateral upsample at a texel p of parity `corner` = p & 1 (depth d > 0, normal n) from its
// taps: weighted mean of their (max, sum, count); bilinear x depth x normal weights. When
// every weight is zero (underflow at a depth edge, or all neighbours sky) it takes the tap
// containing p.
vec3 upsample_coarser(ivec2 corner, float d, vec3 n, UpsampleTaps taps) {
    vec2 f = vec2(corner.x == 0 ? 0.75 : 0.25, corner.y == 0 ? 0.75 : 0.25);
    int own = (1 - corner.x) + 2 * (1 - corner.y);
    vec3 acc = vec3(0.0), containing = vec3(0.0);
    float wsum = 0.0;
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        vec4 g = taps.geometry[k];
        float w = g.w == 0.0 ? 0.0 : wb * bilateral_weight(d, n, g.w, g.xyz);
        acc += w * taps.value[k];
        wsum += w;
        // A select, not an index: in the finest pass `own` is known only at run time.
        if (k == own) containing = taps.value[k];
    }
    return wsum > 1e-30 ? acc / wsum : containing;
}

// Carries the coarser levels' result one level up with this level's two values (level_result).
// Published: (max, sum, count) in, (max, average, count) out. Horizon: each level integrates
// its own ring of radii, already clipped by the horizon inside it (level_ao.glsl), so the
// levels add, in two totals (stored in the same (max, average, count) slots, which the upsample
// interpolates alike): the rings beyond the finest disc, and the same with level 1's whole disc
// from the receiver (with INNER_BAND; otherwise the two are equal), and 1.
vec3 combine(vec3 coarser, vec2 ao) {
    if (ESTIMATOR != ESTIMATOR_PUBLISHED) return vec3(coarser.xy + ao, 1.0);
    float m = max(coarser.x, ao.x);
    float s = coarser.y + ao.x * ao.y;
    float c = coarser.z + ao.y;
    return vec3(m, c > 0.0 ? s / c : 0.0, c);
}

// The finest pass's combine with its (AO, sample count). Horizon: `share` of the finest disc
// from its lines, over the coarser rings, and the rest from level 1's inner band.
vec3 combine_finest(vec3 coarser, vec2 ao, float share) {
    if (ESTIMATOR == ESTIMATOR_PUBLISHED) return combine(coarser, ao);
    float total = share * (coarser.x + ao.x) + (1.0 - share) * coarser.y;
    return vec3(total, total, 1.0);
}

// The occlusion of a pixel from its combined levels: the paper's 1 - (1 - max)(1 - average),
// or the horizon total, at most the whole hemisphere.
float final_occlusion(vec3 combined) {
    if (ESTIMATOR != ESTIMATOR_PUBLISHED) return min(combined.x, 1.0);
    return 1.0 - (1.0 - combined.x) * (1.0 - combined.y);
}
