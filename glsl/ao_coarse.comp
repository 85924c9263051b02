#version 460
// Coarse-level pass (levels L-1 .. 1): per-level AO on the dense grid, its 3x3 bilateral blur,
// the bilateral upsample of the next coarser level and the combine, fused in one dispatch.
// One 16x16 tile per workgroup: the chain texels it needs (tile + blur ring + sampling apron)
// are loaded once into workgroup memory, so each texel is read from the image once, not once
// per sample. Writes (max, average, count) of this level.
#include "common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(set = 0, binding = 1, rg32ui) uniform readonly uimage2D chain;
layout(set = 0, binding = 2, rg32ui) uniform readonly uimage2D coarser_chain;
layout(set = 0, binding = 3, rgba16f) uniform readonly image2D coarser_ao;
layout(set = 0, binding = 4, rgba16f) uniform writeonly image2D level_ao;

const int MAX_SIDE = 16 + 2 + 2 * 8; // tile, blur ring, apron for r_max <= 8
shared float tile_depth[MAX_SIDE * MAX_SIDE];
shared uint tile_normal[MAX_SIDE * MAX_SIDE];
shared float raw_ao[18 * 18];
shared float raw_count[18 * 18];
ivec2 tile_origin; // texel at tile_depth[0]
int tile_side;

float tile_depth_at(ivec2 q) {
    ivec2 t = q - tile_origin;
    return tile_depth[t.y * tile_side + t.x];
}

#include "level_ao.glsl"
#include "upsample.glsl"

void main() {
    uint lid = gl_LocalInvocationIndex;
    ivec2 group_origin = ivec2(gl_WorkGroupID.xy) * 16;
    ivec2 extent = ivec2(pc.dst_extent);
    int apron = int(frame.flags.y);
    tile_side = 18 + 2 * apron;
    tile_origin = group_origin - 1 - apron;
    for (int i = int(lid); i < tile_side * tile_side; i += 256) {
        ivec2 q = clamp(tile_origin + ivec2(i % tile_side, i / tile_side), ivec2(0), extent - 1);
        uvec2 g = imageLoad(chain, q).xy;
        tile_depth[i] = uintBitsToFloat(g.x);
        tile_normal[i] = g.y;
    }
    if (pc.coarser == 1u) load_coarser_tile(group_origin, lid);
    barrier();

    // Raw AO of the tile and its one-texel ring (the blur's footprint).
    for (int i = int(lid); i < 18 * 18; i += 256) {
        ivec2 q = group_origin - 1 + ivec2(i % 18, i / 18);
        vec2 ao = vec2(0.0);
        if (all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent))) {
            ivec2 t = q - tile_origin;
            int ti = t.y * tile_side + t.x;
            ao = ao_grid(q, extent, pc.scale, tile_depth[ti], decode_normal(tile_normal[ti]));
        }
        raw_ao[i] = ao.x;
        raw_count[i] = ao.y;
    }
    barrier();

    ivec2 p = group_origin + ivec2(gl_LocalInvocationID.xy);
    if (any(greaterThanEqual(p, extent))) return;
    ivec2 tp = p - tile_origin;
    float d = tile_depth[tp.y * tile_side + tp.x];
    if (d == 0.0) {
        imageStore(level_ao, p, vec4(0.0));
        return;
    }
    vec3 n = decode_normal(tile_normal[tp.y * tile_side + tp.x]);
    ivec2 rp = ivec2(gl_LocalInvocationID.xy) + 1;
    float ao = raw_ao[rp.y * 18 + rp.x];
    float count = raw_count[rp.y * 18 + rp.x];
    if (frame.ao_params.w != 0.0) {
        // 3x3 bilateral blur, Gaussian 1-2-1 in each axis; the centre's weight is 4, never 0.
        float acc = 0.0, wsum = 0.0;
        for (int oy = -1; oy <= 1; ++oy) {
            for (int ox = -1; ox <= 1; ++ox) {
                ivec2 q = p + ivec2(ox, oy);
                if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, extent))) continue;
                ivec2 tq = q - tile_origin;
                float dq = tile_depth[tq.y * tile_side + tq.x];
                if (dq == 0.0) continue;
                vec3 nq = decode_normal(tile_normal[tq.y * tile_side + tq.x]);
                float w = float((2 - abs(ox)) * (2 - abs(oy))) * bilateral_weight(d, n, dq, nq);
                acc += w * raw_ao[(rp.y + oy) * 18 + rp.x + ox];
                wsum += w;
            }
        }
        ao = acc / wsum;
    }
    vec3 coarser = pc.coarser == 1u ? upsample_coarser(p, group_origin, d, n) : vec3(0.0);
    imageStore(level_ao, p, vec4(combine(coarser, ao, count), 0.0));
}
