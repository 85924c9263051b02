// Reading the engine's depth and normal images at full resolution, shared by the passes that
// sample them (downsample.comp at level 1, finest_level.comp). The including shader declares
// the samplers `engine_depth` and `engine_normal`; `extent` is the full resolution. Texels
// outside the image read its edge. CPU twin: GBuffer::texel in src/reference/.

// Eye depth of the engine's texel q (0 = sky).
float engine_depth_at(ivec2 q, ivec2 extent) {
    return eye_depth(texelFetch(engine_depth, clamp(q, ivec2(0), extent - 1), 0).r);
}

// The eye-space normal of texel q at eye depth d from the engine's stored value `raw` (a zero
// one faces the camera from depth d).
vec3 engine_normal_decoded(vec3 raw, ivec2 q, float d) {
    if (NORMAL_ENCODING == NORMAL_ENCODING_UNORM) raw = raw * 2.0 - 1.0;
    return safe_normal(mat3(frame.normal_to_view) * raw, eye_position(q, 1u, d));
}

// The eye-space normal at texel q of eye depth d: the engine's, decoded (a zero one faces the
// camera from depth d), or, without a normal image, reconstructed from the depths of q's four
// neighbours, those outside the image counting as sky.
vec3 engine_normal_at(ivec2 q, float d, ivec2 extent) {
    if (NORMAL_ENCODING == NORMAL_ENCODING_FROM_DEPTH) {
        float l = q.x > 0 ? engine_depth_at(q - ivec2(1, 0), extent) : 0.0;
        float r = q.x + 1 < extent.x ? engine_depth_at(q + ivec2(1, 0), extent) : 0.0;
        float u = q.y > 0 ? engine_depth_at(q - ivec2(0, 1), extent) : 0.0;
        float dn = q.y + 1 < extent.y ? engine_depth_at(q + ivec2(0, 1), extent) : 0.0;
        return normal_from_depths(q, d, l, r, u, dn);
    }
    return engine_normal_decoded(texelFetch(engine_normal, clamp(q, ivec2(0), extent - 1), 0).xyz, q, d);
}

// The engine's texels 2b + (k & 1, k >> 1), k = 0 to 3, of the 2x2 block b, each clamped to
// the image: one gather at the corner they share, reordered from the gather's (0, 1), (1, 1),
// (1, 0), (0, 0) (the clamp-to-edge sampler repeats the last row and column, as a clamp
// would). Raw depths, and the normals one component each.
vec2 block_corner(ivec2 b, ivec2 extent) { return vec2(2 * b + 1) / vec2(extent); }

vec4 engine_depth_block(ivec2 b, ivec2 extent) {
    return textureGather(engine_depth, block_corner(b, extent), 0).wzxy;
}

void engine_normal_block(ivec2 b, ivec2 extent, out vec4 x, out vec4 y, out vec4 z) {
    vec2 at = block_corner(b, extent);
    x = textureGather(engine_normal, at, 0).wzxy;
    y = textureGather(engine_normal, at, 1).wzxy;
    z = textureGather(engine_normal, at, 2).wzxy;
}
