#version 460
// Downsample pass: one level of the G-buffer chain from the level below it. Level 1 reads the
// engine's depth and normal images; deeper levels read the chain. Median-of-4 rule: sort the
// four children by eye depth (sky sorts last); if the farthest minus the nearest is within
// d_threshold take the mean of the two middle children, otherwise the second nearest alone, so
// that no parent averages across a depth edge. CPU twin: src/reference/downsample.rs.
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

// Level 1 reads the engine's images, deeper levels the chain: one pipeline each
// (passes::downsample::FIRST and DEEPER), not a run-time branch (see common.glsl).
layout(constant_id = 5) const bool FIRST_LEVEL = true;

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1) uniform sampler2D engine_depth;
layout(set = 0, binding = 2) uniform sampler2D engine_normal;
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D src_chain;
layout(set = 0, binding = 4, rg32ui) uniform writeonly uimage2D dst_chain;
#include "level_plan.glsl"
layout(set = 0, binding = 5, std430) buffer LevelPlan { LevelPlanData plan; };
// This level's tiles (workgroups of coarse_ao.comp, the same 8x8 as here) that hold a texel
// within pc.reach_depth, listed row by row: entry i at (i % width, i / width).
layout(set = 0, binding = 6, r32ui) uniform writeonly uimage2D tiles;
shared uint group_nearest;

#include "engine_gbuffer.glsl"

// Child k (0..3, x then y) of the chain texel p: its texel in the level below.
ivec2 child_texel(ivec2 p, int k) { return min(2 * p + ivec2(k & 1, k >> 1), ivec2(pc.src_extent) - 1); }

// The eye-space normal of child k, decoded at normal_depth[k]: the engine's (read, or
// rebuilt from depth) or the chain's bits.
vec3 child_normal(ivec2 p, int k, vec4 normal_depth, uvec4 bits) {
    if (!FIRST_LEVEL) return decode_normal(k == 0 ? bits.x : (k == 1 ? bits.y : (k == 2 ? bits.z : bits.w)));
    float d = k == 0 ? normal_depth.x : (k == 1 ? normal_depth.y : (k == 2 ? normal_depth.z : normal_depth.w));
    return engine_normal_at(child_texel(p, k), d, ivec2(pc.src_extent));
}

// Writes the chain texel p, and takes its depth into the workgroup's nearest. The rule needs
// every child's depth but at most two children's normals, so the depths are sorted with the
// children's indices and only the middle children's normals are read and decoded (at level 1
// with a normal image one texel fetch each, where gathering all four took three gathers).
void downsample(ivec2 p) {
    // Level 1 gathers its four children's depths in one fetch, clamped as child_texel clamps.
    vec4 gathered;
    uvec4 normal_bits;
    if (FIRST_LEVEL) gathered = engine_depth_block(p, ivec2(pc.src_extent));
    float z[4];
    int child[4];
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 c = child_texel(p, k);
        if (FIRST_LEVEL) {
            z[k] = eye_depth(gathered[k]);
        } else {
            uvec2 t = imageLoad(src_chain, c).xy;
            z[k] = uintBitsToFloat(t.x);
            normal_bits[k] = t.y;
        }
        child[k] = k;
    }
    // The depth each child's normal is decoded at: a sky child (0) at unit depth, and an engine
    // normal from no nearer than unit depth, as in GBuffer::texel.
    vec4 normal_depth = vec4(z[0], z[1], z[2], z[3]);
    normal_depth = NORMAL_ENCODING == NORMAL_ENCODING_FROM_DEPTH
        ? mix(normal_depth, vec4(1.0), equal(normal_depth, vec4(0.0)))
        : max(normal_depth, vec4(1.0));
    [[unroll]] for (int k = 0; k < 4; ++k) {
        if (z[k] == 0.0) z[k] = 1.0 / 0.0; // sky sorts after every surface
    }
    // Sorting network (same order as the reference): ties keep a fixed, shared order.
#define COMPARE_SWAP(a, b) if (z[b] < z[a]) { float tz = z[a]; z[a] = z[b]; z[b] = tz; int tc = child[a]; child[a] = child[b]; child[b] = tc; }
    COMPARE_SWAP(0, 1) COMPARE_SWAP(2, 3) COMPARE_SWAP(0, 2) COMPARE_SWAP(1, 3) COMPARE_SWAP(1, 2)
    bool mean = z[3] - z[0] <= frame.depth_threshold;
    vec3 n1 = child_normal(p, child[1], normal_depth, normal_bits);
    float d = z[1];
    vec3 normal = n1;
    if (mean) {
        vec3 sum = n1 + child_normal(p, child[2], normal_depth, normal_bits);
        d = 0.5 * (z[1] + z[2]);
        // Opposite normals average to zero: keep the nearer child's.
        normal = dot(sum, sum) > 1e-12 ? normalize(sum) : n1;
    }
    if (isinf(d)) d = 0.0;
    imageStore(dst_chain, p, uvec4(encode_gbuffer(d, normal), 0u, 0u));
    if (d > 0.0) atomicMin(group_nearest, floatBitsToUint(d));
}

void main() {
    if (gl_LocalInvocationIndex == 0u) group_nearest = 0xFFFFFFFFu;
    barrier();
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(uvec2(p), pc.dst_extent))) downsample(p);
    barrier();
    // Positive floats order as their bits: one atomic per workgroup.
    if (gl_LocalInvocationIndex == 0u && group_nearest != 0xFFFFFFFFu) {
        uint level = findLSB(pc.scale);
        atomicMin(plan.nearest[level], group_nearest);
        // The radius falls with depth: the tile reaches a sample if its nearest texel does.
        if (uintBitsToFloat(group_nearest) <= pc.reach_depth) {
            uint width = uint(imageSize(tiles).x);
            uint i = atomicAdd(plan.dispatch[level].w, 1u);
            atomicMax(plan.dispatch[level].x, min(i + 1u, width));
            atomicMax(plan.dispatch[level].y, i / width + 1u);
            imageStore(tiles, ivec2(i % width, i / width), uvec4(gl_WorkGroupID.x | (gl_WorkGroupID.y << 16)));
        }
    }
}
