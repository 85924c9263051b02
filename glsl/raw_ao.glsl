// A coarse texel's two raw values (level_result: published, AO and sample count; horizon, the
// ring's AO and the disc's) as coarse_ao.comp stores them for coarse_level.comp: two f16 in
// one r32ui texel (a format every Vulkan device can store to). Both are rounded to f16 first,
// so that the packing itself is exact (packHalf2x16 leaves its rounding to the driver); the
// count, an integer below 2048, is exact anyway. Twin: `coarse_ao` in
// src/reference/mod.rs.
uint pack_raw_ao(vec2 ao) { return packHalf2x16(vec2(f16_round(ao.x), f16_round(ao.y))); }
vec2 unpack_raw_ao(uint bits) { return unpackHalf2x16(bits); }
