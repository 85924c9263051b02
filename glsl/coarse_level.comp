#version 460
// Coarse-level pass (levels L-1 .. 1): the 3x3 bilateral blur of the level's raw AO
// (coarse_ao.comp), the bilateral upsample of the next coarser level and the combine. Writes
// (max, average, count) of this level. Every read goes straight to the images, as in the
// finest pass: no workgroup memory, no barrier. Each invocation filters a 2x2 block of
// texels, which share their blur and upsample taps (src/passes/coarse_level.rs: `block`).
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

const int GROUP_SIZE = 8;
layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;
layout(set = 0, binding = 1, rg32ui) uniform readonly uimage2D chain;
layout(set = 0, binding = 2, r32ui) uniform readonly uimage2D raw_ao;
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D coarser_chain;
layout(set = 0, binding = 4, rgba16f) uniform readonly image2D coarser_ao;
layout(set = 0, binding = 5, rgba16f) uniform writeonly image2D level_ao;

#include "raw_ao.glsl"
#include "coarser_level.glsl"
#include "upsample.glsl"

// This level's texels 2b - 1 to 2b + 2 (4x4, row-major), the blur taps of the block 2b to
// 2b + 1, read once for its four texels: eye depth (0 for sky and outside the level), normal
// and raw AO.
struct LevelBlock {
    float depth[16];
    vec3 normal[16];
    vec2 raw[16];
};

LevelBlock level_block(ivec2 b, ivec2 extent) {
    LevelBlock block;
    [[unroll]] for (int k = 0; k < 16; ++k) {
        ivec2 q = 2 * b - 1 + ivec2(k % 4, k / 4);
        bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
        ivec2 c = clamp(q, ivec2(0), extent - 1);
        uvec2 g = imageLoad(chain, c).xy;
        block.depth[k] = in_level ? uintBitsToFloat(g.x) : 0.0;
        block.normal[k] = decode_normal(g.y);
        // A texel beyond the reach depth takes no sample that adds to its AO (both values are 0),
        // and the samples pass did not run on a tile of only such texels: its raw AO is not
        // this frame's.
        bool samples = block.depth[k] != 0.0 && block.depth[k] <= pc.reach_depth;
        block.raw[k] = samples ? unpack_raw_ao(imageLoad(raw_ao, c).x) : vec2(0.0);
    }
    return block;
}

// One texel of the invocation's 2x2 block: p = 2b + corner.
void filter_texel(ivec2 b, ivec2 corner, LevelBlock taps, CoarserBlock coarser_texels) {
    ivec2 p = 2 * b + corner;
    if (any(greaterThanEqual(p, ivec2(pc.dst_extent)))) return;
    int centre = (corner.y + 1) * 4 + corner.x + 1;
    float d = taps.depth[centre];
    if (d == 0.0) {
        imageStore(level_ao, p, vec4(0.0));
        return;
    }
    vec3 n = taps.normal[centre];
    vec2 raw = taps.raw[centre];
    vec2 ao = raw;
    if (BLUR) {
        // 3x3 bilateral blur, Gaussian 1-2-1 in each axis; the centre's weight is 4, never 0.
        vec2 acc = vec2(0.0);
        float wsum = 0.0;
        [[unroll]] for (int oy = -1; oy <= 1; ++oy) {
            [[unroll]] for (int ox = -1; ox <= 1; ++ox) {
                int k = centre + oy * 4 + ox;
                float dq = taps.depth[k];
                float gauss = float((2 - abs(ox)) * (2 - abs(oy)));
                float w = dq != 0.0 ? gauss * bilateral_weight(d, n, dq, taps.normal[k]) : 0.0;
                acc += w * taps.raw[k];
                wsum += w;
            }
        }
        // Both horizon values are blurred; the published estimator's count is kept.
        ao = ESTIMATOR == ESTIMATOR_PUBLISHED ? vec2(acc.x / wsum, raw.y) : acc / wsum;
    }
    vec3 coarser = pc.coarser == 1u ? upsample_coarser(corner, d, n, block_taps(coarser_texels, corner)) : vec3(0.0);
    imageStore(level_ao, p, f16_round(vec4(combine(coarser, ao), 0.0)));
}

// Each invocation filters the 2x2 block of texels 2b to 2b + 1, whose blur taps share a 4x4
// neighbourhood of this level and whose upsample taps share nine coarser texels.
void main() {
    ivec2 b = ivec2(gl_GlobalInvocationID.xy);
    ivec2 extent = ivec2(pc.dst_extent);
    if (any(greaterThanEqual(2 * b, extent))) return;
    LevelBlock taps = level_block(b, extent);
    CoarserBlock coarser_texels;
    if (pc.coarser == 1u) coarser_texels = coarser_block(b);
    filter_texel(b, ivec2(0, 0), taps, coarser_texels);
    filter_texel(b, ivec2(1, 0), taps, coarser_texels);
    filter_texel(b, ivec2(0, 1), taps, coarser_texels);
    filter_texel(b, ivec2(1, 1), taps, coarser_texels);
}
