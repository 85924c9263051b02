#version 460
// Finest-level pass (full resolution): per-level AO (the Poisson disk or the horizon lines),
// the bilateral upsample of level 1 and the final combine, then temporal reprojection; writes
// the output image and, with the temporal filter, this frame's history. Samples read the engine's
// depth and the coarser level straight from the images: no workgroup memory and no barrier
// (docs/speed.md: what workgroup tiles cost on llvmpipe). Without the temporal filter each
// invocation writes a 2x2 block of pixels, which share their nine upsample taps and whose depths
// and normals four gathers read (QUAD_BLOCKS); the filter's history reads at each pixel's own
// reprojected point share nothing, and with it one invocation writes one pixel (docs/speed.md).
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "level_push.glsl"

const int GROUP_SIZE = 8;
// passes::Block::QuadWithoutTemporal, which sizes the dispatch alike.
const bool QUAD_BLOCKS = !TEMPORAL;
layout(local_size_x = GROUP_SIZE, local_size_y = GROUP_SIZE) in;
layout(set = 0, binding = 1) uniform sampler2D engine_depth;
layout(set = 0, binding = 2) uniform sampler2D engine_normal;
layout(set = 0, binding = 3, rg32ui) uniform readonly uimage2D coarser_chain;
layout(set = 0, binding = 4, rgba16f) uniform readonly image2D coarser_ao;
// Last frame's history and this frame's: the module binds the two images in both orders
// (one descriptor set each) rather than indexing an array at run time.
layout(set = 0, binding = 5, r32ui) uniform readonly uimage2D previous_history;
layout(set = 0, binding = 6, r32ui) uniform writeonly uimage2D current_history;
layout(set = 0, binding = 7, r16f) uniform writeonly image2D ao_out;

uint read_history(ivec2 p) { return imageLoad(previous_history, p).x; }

#include "engine_gbuffer.glsl"

float level_depth(ivec2 q) { return engine_depth_at(q, ivec2(pc.dst_extent)); }

// The normal at texel q of depth dq > 0.
vec3 level_normal(ivec2 q, float dq) { return engine_normal_at(q, dq, ivec2(pc.dst_extent)); }

#include "coarser_level.glsl"
#include "level_ao.glsl"
#include "upsample.glsl"
#include "temporal.glsl"

// The share of the finest disc that this pass's lines take (combine_finest). Each line takes
// the place of one of the offsets of level 1's inner band (the grid's within half the finest
// disc's radius, in level 1's texels), at most HORIZON_SECTORS of them (on the odd grid as many
// as the sectors they land in): so the lines take lines / offsets of the disc (none without
// finest samples), and all of it where level 1 does not run or its band holds no offset.
float finest_line_share(float d) {
    // Without finest samples the lines add nothing and, where the band holds no offset, level
    // 1's two totals are equal: the band's total is the pass's at every texel.
    if (!INNER_BAND || pc.coarser == 0u) return 1.0;
    if (FINEST_SAMPLES == 0) return 0.0;
    float inner = 0.5 * projected_radius(d, 1u);
    float offsets = 0.0;
    // One quadrant (ox > 0, oy >= 0), each offset standing for its four quarter turns.
    [[unroll]] for (int oy = 0; oy <= INNER_MAX_OFFSET; oy++) {
        [[unroll]] for (int ox = 1; ox <= INNER_MAX_OFFSET; ox++) {
            bool counted = on_grid(ox, oy) && float(ox * ox + oy * oy) <= inner * inner;
            offsets += counted ? 4.0 : 0.0;
        }
    }
    return offsets > 0.0 ? min(1.0, float(FINEST_DIRECTIONS) / min(offsets, float(HORIZON_SECTORS))) : 1.0;
}

// The occlusion of pixel p (eye depth d > 0, normal n) from its upsample of level 1: this
// level's AO, the combine, the temporal filter.
float pixel_occlusion(ivec2 p, float d, vec3 n, vec3 coarser, ivec2 extent) {
    vec2 ao = ao_finest(p, extent, d, n);
    vec3 c = combine_finest(coarser, ao, finest_line_share(d));
    return temporal_blend(eye_position(p, 1u, d), final_occlusion(c), extent);
}

// Writes pixel p's output and, with the filter, its history (eye depth d, 0 for sky).
void write_pixel(ivec2 p, float d, float occlusion) {
    // Without the filter no frame reads the history (the next one with it starts without).
    if (TEMPORAL) imageStore(current_history, p, uvec4(pack_history(occlusion, d)));
    float value = frame.output_accessibility != 0u ? 1.0 - occlusion : occlusion;
    imageStore(ao_out, p, vec4(f16_round(value)));
}

// Pixel 2b + corner of a block (corner a constant: block_taps indexes by it), from its depth
// and normal.
void write_block_pixel(ivec2 b, ivec2 corner, float d, vec3 n, CoarserBlock coarser_texels, ivec2 extent) {
    ivec2 p = 2 * b + corner;
    if (any(greaterThanEqual(p, extent))) return;
    float occlusion = 0.0;
    if (d != 0.0) {
        vec3 coarser = pc.coarser == 1u ? upsample_coarser(corner, d, n, block_taps(coarser_texels, corner)) : vec3(0.0);
        occlusion = pixel_occlusion(p, d, n, coarser, extent);
    }
    write_pixel(p, d, occlusion);
}

// The 2x2 block of pixels 2b to 2b + 1. With a normal image their depths and normal
// components are four gathers (engine_depth_block, engine_normal_block; the clamped copies of
// the last row and column lie outside the image and are not written).
void write_block(ivec2 b, ivec2 extent) {
    if (any(greaterThanEqual(2 * b, extent))) return;
    CoarserBlock coarser_texels;
    if (pc.coarser == 1u) coarser_texels = coarser_block(b);
    float d[4];
    vec3 n[4];
    if (NORMAL_ENCODING != NORMAL_ENCODING_FROM_DEPTH) {
        vec4 depth = engine_depth_block(b, extent);
        vec4 nx, ny, nz;
        engine_normal_block(b, extent, nx, ny, nz);
        [[unroll]] for (int k = 0; k < 4; ++k) {
            d[k] = eye_depth(depth[k]);
            n[k] = d[k] != 0.0 ? engine_normal_decoded(vec3(nx[k], ny[k], nz[k]), 2 * b + ivec2(k & 1, k >> 1), d[k]) : vec3(0.0);
        }
    } else {
        [[unroll]] for (int k = 0; k < 4; ++k) {
            ivec2 p = min(2 * b + ivec2(k & 1, k >> 1), extent - 1);
            d[k] = level_depth(p);
            n[k] = d[k] != 0.0 ? level_normal(p, d[k]) : vec3(0.0);
        }
    }
    write_block_pixel(b, ivec2(0, 0), d[0], n[0], coarser_texels, extent);
    write_block_pixel(b, ivec2(1, 0), d[1], n[1], coarser_texels, extent);
    write_block_pixel(b, ivec2(0, 1), d[2], n[2], coarser_texels, extent);
    write_block_pixel(b, ivec2(1, 1), d[3], n[3], coarser_texels, extent);
}

void main() {
    ivec2 extent = ivec2(pc.dst_extent);
    if (QUAD_BLOCKS) {
        write_block(ivec2(gl_GlobalInvocationID.xy), extent);
        return;
    }
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, extent))) return;
    float d = level_depth(p);
    float occlusion = 0.0;
    if (d != 0.0) {
        vec3 n = level_normal(p, d);
        vec3 coarser = pc.coarser == 1u ? upsample_coarser(p & 1, d, n, texel_taps(p)) : vec3(0.0);
        occlusion = pixel_occlusion(p, d, n, coarser, extent);
    }
    write_pixel(p, d, occlusion);
}
