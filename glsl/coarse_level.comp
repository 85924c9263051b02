#version 460
// Coarse-level pass (levels L-1 .. 1): the 3x3 bilateral blur of the level's raw AO
// (coarse_ao.comp), the bilateral upsample of the next coarser level and the combine. Writes
// (max, average, count) of this level. Every read goes straight to the images, as in the
// finest pass: no workgroup memory, no barrier.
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

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 extent = ivec2(pc.dst_extent);
    if (any(greaterThanEqual(p, extent))) return;
    uvec2 g = imageLoad(chain, p).xy;
    float d = uintBitsToFloat(g.x);
    if (d == 0.0) {
        imageStore(level_ao, p, vec4(0.0));
        return;
    }
    vec3 n = decode_normal(g.y);
    vec2 raw = unpack_raw_ao(imageLoad(raw_ao, p).x);
    float ao = raw.x;
    if (BLUR) {
        // 3x3 bilateral blur, Gaussian 1-2-1 in each axis; the centre's weight is 4, never 0.
        float acc = 0.0, wsum = 0.0;
        [[unroll]] for (int oy = -1; oy <= 1; ++oy) {
            [[unroll]] for (int ox = -1; ox <= 1; ++ox) {
                ivec2 q = p + ivec2(ox, oy);
                bool in_level = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, extent));
                ivec2 c = clamp(q, ivec2(0), extent - 1);
                // The centre's texel is already read (the loops unroll: no test is left).
                bool centre = ox == 0 && oy == 0;
                uvec2 gq = centre ? g : imageLoad(chain, c).xy;
                float dq = uintBitsToFloat(gq.x);
                float gauss = float((2 - abs(ox)) * (2 - abs(oy)));
                float w = (in_level && dq != 0.0) ? gauss * bilateral_weight(d, n, dq, decode_normal(gq.y)) : 0.0;
                acc += w * (centre ? raw.x : unpack_raw_ao(imageLoad(raw_ao, c).x).x);
                wsum += w;
            }
        }
        ao = acc / wsum;
    }
    vec3 coarser = pc.coarser == 1u ? upsample_coarser(p, d, n) : vec3(0.0);
    imageStore(level_ao, p, f16_round(vec4(combine(coarser, ao, raw.y), 0.0)));
}
