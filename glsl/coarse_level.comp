#version 460
// Coarse-level pass (levels L-1 .. 1): per-level AO on the dense grid, its 3x3 bilateral blur,
// the bilateral upsample of the next coarser level and the combine, fused in one dispatch.
// One 16x16 tile per workgroup: the chain texels it needs (tile + blur ring + sampling apron)
// are read from the image once into workgroup memory, not once per sample. Writes
// (max, average, count) of this level.
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

const int GROUP_SIZE = 16;
layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;
layout(set = 0, binding = 1, rg32ui) uniform readonly uimage2D chain;
layout(set = 0, binding = 2, rg32ui) uniform readonly uimage2D coarser_chain;
layout(set = 0, binding = 3, rgba16f) uniform readonly image2D coarser_ao;
layout(set = 0, binding = 4, rgba16f) uniform writeonly image2D level_ao;

const int RING = GROUP_SIZE + 2;                // the tile and its blur ring
const int MAX_SIDE = RING + 2 * 8;              // and the apron for r_max <= 8
shared float tile_depth[MAX_SIDE * MAX_SIDE];
shared vec3 ring_normal[RING * RING]; // the receivers' normals: the samples need only depths
shared vec2 ring_ao[RING * RING];    // raw AO, sample count
shared uint tile_has_surface;        // whether any texel of the tile itself is not sky
ivec2 tile_origin; // texel at tile_depth[0]
int tile_side;

float level_depth(ivec2 q) {
    ivec2 t = q - tile_origin;
    return tile_depth[t.y * tile_side + t.x];
}

// The normal of ring texel r (the tile and its one-texel ring, from the ring's origin).
vec3 ring_normal_at(ivec2 r) { return ring_normal[r.y * RING + r.x]; }

#include "level_ao.glsl"
#include "coarse_tile.glsl"
#include "upsample.glsl"

void main() {
    ivec2 l = ivec2(gl_LocalInvocationID.xy);
    int local = int(gl_LocalInvocationIndex);
    ivec2 group_origin = ivec2(gl_WorkGroupID.xy) * GROUP_SIZE;
    ivec2 extent = ivec2(pc.dst_extent);
    int apron = int(frame.apron);
    tile_side = RING + 2 * apron;
    tile_origin = group_origin - 1 - apron;
    ivec2 ring_origin = group_origin - 1;
    if (local == 0) tile_has_surface = 0u;
    barrier();
    // Tile texels and ring texels are walked in linear order, not as 2D strides: a 2D stride
    // leaves most SIMD lanes idle on its last row and column, and llvmpipe runs them anyway.
    for (int k = local; k < tile_side * tile_side; k += GROUP_SIZE * GROUP_SIZE) {
        int ty = int((float(k) + 0.5) / float(tile_side)); // exact for these small integers
        int tx = k - ty * tile_side;
        ivec2 q = clamp(tile_origin + ivec2(tx, ty), ivec2(0), extent - 1);
        uvec2 g = imageLoad(chain, q).xy;
        tile_depth[k] = uintBitsToFloat(g.x);
        ivec2 r = ivec2(tx, ty) - apron;
        ivec2 own = r - 1;
        if (g.x != 0u && all(greaterThanEqual(own, ivec2(0))) && all(lessThan(own, ivec2(GROUP_SIZE)))) {
            atomicOr(tile_has_surface, 1u);
        }
        if (all(greaterThanEqual(r, ivec2(0))) && all(lessThan(r, ivec2(RING)))) {
            ring_normal[r.y * RING + r.x] = decode_normal(g.y);
        }
    }
    if (pc.coarser == 1u) load_coarser_tile(group_origin);
    barrier();
    ivec2 p = group_origin + l;
    // A tile of sky stores what its texels would (0) and skips its samples, blur and upsample.
    if (tile_has_surface == 0u) {
        if (all(lessThan(p, extent))) imageStore(level_ao, p, vec4(0.0));
        return;
    }

    // Raw AO of the tile and its one-texel ring (the blur's footprint).
    for (int k = local; k < RING * RING; k += GROUP_SIZE * GROUP_SIZE) {
        ivec2 q = ring_origin + ivec2(k % RING, k / RING);
        bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
        ring_ao[k] = in_level ? ao_grid(q, extent, pc.scale, level_depth(q), ring_normal_at(ivec2(k % RING, k / RING))) : vec2(0.0);
    }
    barrier();

    if (any(greaterThanEqual(p, extent))) return;
    float d = level_depth(p);
    if (d == 0.0) {
        imageStore(level_ao, p, vec4(0.0));
        return;
    }
    ivec2 rp = l + 1;
    vec3 n = ring_normal_at(rp);
    vec2 raw = ring_ao[rp.y * RING + rp.x];
    float ao = raw.x;
    if (BLUR) {
        // 3x3 bilateral blur, Gaussian 1-2-1 in each axis; the centre's weight is 4, never 0.
        float acc = 0.0, wsum = 0.0;
        [[unroll]] for (int oy = -1; oy <= 1; ++oy) {
            [[unroll]] for (int ox = -1; ox <= 1; ++ox) {
                ivec2 q = p + ivec2(ox, oy);
                bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
                float dq = level_depth(q);
                int ri = (rp.y + oy) * RING + rp.x + ox;
                float g = float((2 - abs(ox)) * (2 - abs(oy)));
                float w = (in_level && dq != 0.0) ? g * bilateral_weight(d, n, dq, ring_normal_at(rp + ivec2(ox, oy))) : 0.0;
                acc += w * ring_ao[ri].x;
                wsum += w;
            }
        }
        ao = acc / wsum;
    }
    vec3 coarser = pc.coarser == 1u ? upsample_coarser(p, d, n) : vec3(0.0);
    imageStore(level_ao, p, f16_round(vec4(combine(coarser, ao, raw.y), 0.0)));
}
