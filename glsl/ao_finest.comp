#version 460
// Finest-level pass (full resolution): per-level AO with the Poisson disk, the bilateral
// upsample of level 1 and the final combine 1 - (1 - max)(1 - average), then temporal
// reprojection; writes the output image and this frame's history. The engine's depth around
// the tile is read once into workgroup memory; the sampling apron is ceil(r_max).
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

// 8x8 tiles: measured 25% faster than 16x16 on lavapipe despite the larger apron share.
const int GROUP_SIZE = 8;
layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;
layout(set = 0, binding = 1) uniform sampler2D engine_depth;
layout(set = 0, binding = 2) uniform sampler2D engine_normal;
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D coarser_chain;
layout(set = 0, binding = 4, rgba16f) uniform readonly image2D coarser_ao;
layout(set = 0, binding = 5, r32ui) uniform uimage2D history[2];
layout(set = 0, binding = 6, r16f) uniform writeonly image2D ao_out;

const int MAX_SIDE = GROUP_SIZE + 2 * 8;
shared float tile_depth[MAX_SIDE * MAX_SIDE];
ivec2 tile_origin;
int tile_side;

uint read_history(ivec2 p) { return imageLoad(history[frame.flags.w], p).x; }

#include "level_ao.glsl"
#include "upsample.glsl"
#include "temporal.glsl"

void main() {
    ivec2 l = ivec2(gl_LocalInvocationID.xy);
    ivec2 group_origin = ivec2(gl_WorkGroupID.xy) * GROUP_SIZE;
    ivec2 extent = ivec2(pc.dst_extent);
    int apron = int(frame.flags.y);
    tile_side = GROUP_SIZE + 2 * apron;
    tile_origin = group_origin - apron;
    // Linear order, not 2D strides: see ao_coarse.comp.
    for (int k = int(gl_LocalInvocationIndex); k < tile_side * tile_side; k += GROUP_SIZE * GROUP_SIZE) {
        int ty = int((float(k) + 0.5) / float(tile_side)); // exact for these small integers
        ivec2 q = clamp(tile_origin + ivec2(k - ty * tile_side, ty), ivec2(0), extent - 1);
        tile_depth[k] = eye_depth(texelFetch(engine_depth, q, 0).r);
    }
    if (pc.coarser == 1u) load_coarser_tile(group_origin);
    barrier();

    ivec2 p = group_origin + l;
    if (any(greaterThanEqual(p, extent))) return;
    float d = tile_depth_at(p);
    float occlusion = 0.0;
    if (d != 0.0) {
        vec3 pos = eye_position(p, 1u, d);
        vec3 n;
        if (NORMAL_ENCODING == 2) {
            // The tile's apron (>= 1) holds the neighbours; outside the image counts as sky.
            float l = p.x > 0 ? tile_depth_at(p - ivec2(1, 0)) : 0.0;
            float r = p.x + 1 < extent.x ? tile_depth_at(p + ivec2(1, 0)) : 0.0;
            float u = p.y > 0 ? tile_depth_at(p - ivec2(0, 1)) : 0.0;
            float dn = p.y + 1 < extent.y ? tile_depth_at(p + ivec2(0, 1)) : 0.0;
            n = normal_from_depths(p, d, l, r, u, dn);
        } else {
            vec3 raw = texelFetch(engine_normal, p, 0).xyz;
            if (NORMAL_ENCODING == 1) raw = raw * 2.0 - 1.0;
            n = safe_normal(mat3(frame.normal_to_view) * raw, pos);
        }
        vec2 ao = ao_poisson(p, extent, d, n);
        vec3 coarser = pc.coarser == 1u ? upsample_coarser(p, group_origin, d, n) : vec3(0.0);
        vec3 c = combine(coarser, ao.x, ao.y);
        occlusion = temporal_blend(pos, 1.0 - (1.0 - c.x) * (1.0 - c.y), extent);
    }
    imageStore(history[1u - frame.flags.w], p, uvec4(pack_history(occlusion, d)));
    float value = frame.temporal.w != 0.0 ? 1.0 - occlusion : occlusion;
    imageStore(ao_out, p, vec4(f16_round(value)));
}
