// The coarser level's texels as upsample.glsl reads them, straight from its images. The
// including shader binds `coarser_chain` (rg32ui: eye depth, packed normal) and `coarser_ao`
// (rgba16f: max, average, count).
vec4 coarse_geometry_at(ivec2 c) {
    uvec2 g = imageLoad(coarser_chain, c).xy;
    return vec4(decode_normal(g.y), uintBitsToFloat(g.x));
}

vec3 coarse_value_at(ivec2 c) {
    vec4 v = imageLoad(coarser_ao, c);
    return vec3(v.x, v.y * v.z, v.z);
}
