// Bilateral upsample of the coarser level's (max, average, count) and the combine with this
// level's AO. The including shader defines `vec4 coarse_geometry_at(ivec2 c)` (decoded normal,
// eye depth) and `vec3 coarse_value_at(ivec2 c)` (max, sum = average * count, count) of the
// coarser level's texel c: from a workgroup tile (coarse_tile.glsl) or straight from the images.
// CPU twin: src/reference/upsample.rs.

// Bilateral upsample at pixel p (depth d > 0, normal n): weighted mean of the 4 nearest coarse
// texels' (max, sum, count); bilinear x depth x normal weights. When every weight is zero
// (underflow at a depth edge, or all neighbours sky) it takes the texel containing p.
vec3 upsample_coarser(ivec2 p, float d, vec3 n) {
    ivec2 last = ivec2(pc.src_extent) - 1;
    ivec2 c0 = ((p + 1) >> 1) - 1;
    vec2 f = vec2((p.x & 1) == 0 ? 0.75 : 0.25, (p.y & 1) == 0 ? 0.75 : 0.25);
    // The tap of the texel containing p (p >> 1 = c0 + own): the fallback, already read.
    int own = (1 - (p.x & 1)) + 2 * (1 - (p.y & 1));
    vec3 acc = vec3(0.0), containing = vec3(0.0);
    float wsum = 0.0;
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 c = clamp(c0 + o, ivec2(0), last);
        float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        vec4 g = coarse_geometry_at(c);
        float w = g.w == 0.0 ? 0.0 : wb * bilateral_weight(d, n, g.w, g.xyz);
        vec3 v = coarse_value_at(c);
        acc += w * v;
        wsum += w;
        if (k == own) containing = v;
    }
    return wsum > 1e-30 ? acc / wsum : containing;
}

// Carries the coarser levels' result one level up with this level's AO and sample count.
// Published: (max, sum, count) in, (max, average, count) out. Horizon: each level integrates
// its own ring of radii, already clipped by the horizon inside it (level_ao.glsl), so the
// levels add: (total, total, 1) in and out (stored in the same (max, average, count) slots,
// which the upsample interpolates alike).
vec3 combine(vec3 coarser, float ao, float count) {
    if (ESTIMATOR != ESTIMATOR_PUBLISHED) {
        float total = coarser.x + ao;
        return vec3(total, total, 1.0);
    }
    float m = max(coarser.x, ao);
    float s = coarser.y + ao * count;
    float c = coarser.z + count;
    return vec3(m, c > 0.0 ? s / c : 0.0, c);
}

// The occlusion of a pixel from its combined levels: the paper's 1 - (1 - max)(1 - average),
// or the horizon total, at most the whole hemisphere.
float final_occlusion(vec3 combined) {
    if (ESTIMATOR != ESTIMATOR_PUBLISHED) return min(combined.x, 1.0);
    return 1.0 - (1.0 - combined.x) * (1.0 - combined.y);
}
