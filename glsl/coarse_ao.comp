#version 460
// Coarse-level AO pass (levels L-1 .. 1): each texel's AO on the level's dense grid, read
// straight from the level's chain image (the texture path, like the finest pass), written as
// its two values (level_result) for coarse_level.comp's blur. One invocation per texel and no
// workgroup memory: a texel's AO is computed once, not again by every neighbouring tile that
// blurs it.
// Dispatched indirectly over the tiles the downsample listed (those holding a texel that can
// take a sample); the rest of the level is not run.
// CPU twin: ao_grid in src/reference/ao.rs.
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

const int GROUP_SIZE = 8;
layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;
layout(set = 0, binding = 1, rg32ui) uniform readonly uimage2D chain;
layout(set = 0, binding = 2, r32ui) uniform writeonly uimage2D raw_ao;
#include "level_plan.glsl"
layout(set = 0, binding = 3, std430) readonly buffer LevelPlan { LevelPlanData plan; };
layout(set = 0, binding = 4, r32ui) uniform readonly uimage2D tiles;

// Clamped, so that a sample beyond the edge reads a real texel (ao_sample masks it out).
float level_depth(ivec2 q) {
    return uintBitsToFloat(imageLoad(chain, clamp(q, ivec2(0), ivec2(pc.dst_extent) - 1)).x);
}

#include "level_ao.glsl"
#include "raw_ao.glsl"

void main() {
    // Workgroup (x, y) takes list entry y * width + x; the last row may run past the list.
    uint width = uint(imageSize(tiles).x);
    if (gl_WorkGroupID.y * width + gl_WorkGroupID.x >= plan.dispatch[findLSB(pc.scale)].w) return;
    uint tile = imageLoad(tiles, ivec2(gl_WorkGroupID.xy)).x;
    ivec2 p = ivec2(tile & 0xFFFFu, tile >> 16) * GROUP_SIZE + ivec2(gl_LocalInvocationID.xy);
    ivec2 extent = ivec2(pc.dst_extent);
    if (any(greaterThanEqual(p, extent))) return;
    uvec2 g = imageLoad(chain, p).xy;
    float d = uintBitsToFloat(g.x);
    vec2 ao = d == 0.0 ? vec2(0.0) : ao_grid(p, extent, pc.scale, d, decode_normal(g.y));
    imageStore(raw_ao, p, uvec4(pack_raw_ao(ao)));
}
