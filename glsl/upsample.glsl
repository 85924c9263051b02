// Bilateral upsample of the coarser level's (max, average, count) and the combine with this
// level's AO. The including shader binds `coarser_chain` (rg32ui) and `coarser_ao` (rgba16f:
// max, average, count) and calls `load_coarser_tile` before its barrier.
// CPU twin: src/reference/upsample.rs.

// The coarse texels one GROUP_SIZE^2 tile of this level can touch: COARSE_SIDE^2 texels from
// (tile_origin / 2 - 1).
const int COARSE_SIDE = GROUP_SIZE / 2 + 2;
shared vec4 coarse_geometry[COARSE_SIDE * COARSE_SIDE]; // decoded normal, eye depth
shared vec3 coarse_value[COARSE_SIDE * COARSE_SIDE];    // max, sum (= average * count), count

void load_coarser_tile(ivec2 tile_origin) {
    ivec2 base = tile_origin / 2 - 1;
    ivec2 last = ivec2(pc.src_extent) - 1;
    // Linear order, so that the active invocations fill whole SIMD rows (see ao_coarse.comp).
    int i = int(gl_LocalInvocationIndex);
    if (i < COARSE_SIDE * COARSE_SIDE) {
        ivec2 c = clamp(base + ivec2(i % COARSE_SIDE, i / COARSE_SIDE), ivec2(0), last);
        uvec2 g = imageLoad(coarser_chain, c).xy;
        vec4 v = imageLoad(coarser_ao, c);
        coarse_geometry[i] = vec4(decode_normal(g.y), uintBitsToFloat(g.x));
        coarse_value[i] = vec3(v.x, v.y * v.z, v.z);
    }
}

// Bilateral upsample at pixel p (depth d > 0, normal n): weighted mean of the 4 nearest coarse
// texels' (max, sum, count); bilinear x depth x normal weights. When every weight is zero
// (underflow at a depth edge, or all neighbours sky) it takes the texel containing p.
vec3 upsample_coarser(ivec2 p, ivec2 tile_origin, float d, vec3 n) {
    ivec2 base = tile_origin / 2 - 1;
    ivec2 last = ivec2(pc.src_extent) - 1;
    ivec2 c0 = ((p + 1) >> 1) - 1;
    vec2 f = vec2((p.x & 1) == 0 ? 0.75 : 0.25, (p.y & 1) == 0 ? 0.75 : 0.25);
    vec3 acc = vec3(0.0);
    float wsum = 0.0;
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 c = clamp(c0 + o, ivec2(0), last) - base;
        int i = c.y * COARSE_SIDE + c.x;
        float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        vec4 g = coarse_geometry[i];
        float w = g.w == 0.0 ? 0.0 : wb * bilateral_weight(d, n, g.w, g.xyz);
        acc += w * coarse_value[i];
        wsum += w;
    }
    if (wsum > 1e-30) return acc / wsum;
    ivec2 c = clamp(p >> 1, ivec2(0), last) - base;
    return coarse_value[c.y * COARSE_SIDE + c.x];
}

// Carries (max, sum, count) one level up with this level's AO and sample count.
// Returns (max, average, count).
vec3 combine(vec3 coarser, float ao, float count) {
    float m = max(coarser.x, ao);
    float s = coarser.y + ao * count;
    float c = coarser.z + count;
    return vec3(m, c > 0.0 ? s / c : 0.0, c);
}
