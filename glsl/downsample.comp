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

// Depth and eye-space normal of the full-resolution texel p (inside the image). A sky texel
// (d = 0) still gets a normal, at unit depth, and a zero engine normal faces the camera from
// no nearer than unit depth, as in GBuffer::texel.
void read_engine(ivec2 p, out float d, out vec3 n) {
    ivec2 extent = ivec2(pc.src_extent);
    d = engine_depth_at(p, extent);
    n = engine_normal_at(p, NORMAL_ENCODING == NORMAL_ENCODING_FROM_DEPTH ? (d > 0.0 ? d : 1.0) : max(d, 1.0), extent);
}

// Writes the chain texel p, and takes its depth into the workgroup's nearest.
void downsample(ivec2 p) {
    ivec2 last = ivec2(pc.src_extent) - 1;
    float z[4];
    vec3 n[4];
    // With a normal image, level 1 gathers its four children's depths and normal components
    // (four fetches instead of eight): at the corner they share, the gather returns texels
    // 2p and 2p + 1 on each axis, and the clamp-to-edge sampler repeats the last row and
    // column as the min() below does. Its order is (0, 1), (1, 1), (1, 0), (0, 0).
    const bool GATHER = FIRST_LEVEL && NORMAL_ENCODING != NORMAL_ENCODING_FROM_DEPTH;
    vec4 gz, gx, gy, gn;
    if (GATHER) {
        vec2 corner = vec2(2 * p + 1) / vec2(pc.src_extent);
        gz = textureGather(engine_depth, corner, 0);
        gx = textureGather(engine_normal, corner, 0);
        gy = textureGather(engine_normal, corner, 1);
        gn = textureGather(engine_normal, corner, 2);
    }
    [[unroll]] for (int k = 0; k < 4; ++k) {
        ivec2 c = min(2 * p + ivec2(k & 1, k >> 1), last);
        if (GATHER) {
            int g = k == 0 ? 3 : (k == 1 ? 2 : (k == 2 ? 0 : 1));
            z[k] = eye_depth(gz[g]);
            n[k] = engine_normal_decoded(vec3(gx[g], gy[g], gn[g]), c, max(z[k], 1.0));
        } else if (FIRST_LEVEL) {
            read_engine(c, z[k], n[k]);
        } else {
            uvec2 t = imageLoad(src_chain, c).xy;
            z[k] = uintBitsToFloat(t.x);
            n[k] = decode_normal(t.y);
        }
        if (z[k] == 0.0) z[k] = 1.0 / 0.0; // sky sorts after every surface
    }
    // Sorting network (same order as the reference): ties keep a fixed, shared order.
#define COMPARE_SWAP(a, b) if (z[b] < z[a]) { float tz = z[a]; z[a] = z[b]; z[b] = tz; vec3 tn = n[a]; n[a] = n[b]; n[b] = tn; }
    COMPARE_SWAP(0, 1) COMPARE_SWAP(2, 3) COMPARE_SWAP(0, 2) COMPARE_SWAP(1, 3) COMPARE_SWAP(1, 2)
    float d;
    vec3 normal;
    if (z[3] - z[0] <= frame.depth_threshold) {
        d = 0.5 * (z[1] + z[2]);
        vec3 sum = n[1] + n[2];
        // Opposite normals average to zero: keep the nearer child's.
        normal = dot(sum, sum) > 1e-12 ? normalize(sum) : n[1];
    } else {
        d = z[1];
        normal = n[1];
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
