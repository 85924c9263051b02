// Temporal reprojection. History texels pack the blended occlusion (10-bit unorm, low bits)
// and the eye depth (the top 22 bits of its float: 8 exponent, 14 mantissa bits, relative
// precision 6e-5, far below the 1% acceptance test). CPU twin: src/reference/temporal.rs.

uint pack_history(float ao, float d) {
    return (floatBitsToUint(d) & 0xFFFFFC00u) | uint(roundEven(clamp(ao, 0.0, 1.0) * 1023.0));
}
float history_ao(uint h) { return float(h & 0x3FFu) / 1023.0; }
float history_depth(uint h) { return uintBitsToFloat(h & 0xFFFFFC00u); }

const uint HISTORY_TAPS_NEAREST = 0u; // HistoryTaps in src/settings.rs

// Whether history texel `h` holds the surface at previous eye depth `d` (clip.w). d_prev is 0
// for sky, Inf/NaN for a corrupted texel: both fail this test.
bool history_matches(uint h, float d) {
    return abs(1.0 - history_depth(h) / d) < frame.history_depth_tolerance;
}

// Blends the current occlusion of the pixel at eye position `pos` with last frame's, if the
// point reprojects onto the previous frame's screen and its depth there agrees: at the texel it
// falls in (HistoryTaps::Nearest), or over the four around it, bilinearly weighted, those whose
// depth disagrees left out (HistoryTaps::DepthBilinear), which keeps thin geometry's history.
float temporal_blend(vec3 pos, float ao, ivec2 extent) {
    if (!TEMPORAL || frame.history_valid == 0u) return ao;
    vec4 clip = frame.reproject * vec4(pos, 1.0);
    bool front = clip.w > 0.0;
    vec2 uv = (clip.xy / clip.w) * 0.5 + 0.5;
    float w = frame.history_weight;
    if (frame.history_taps == HISTORY_TAPS_NEAREST) {
        vec2 texel = floor(uv * vec2(extent));
        bool inside = front && all(greaterThanEqual(texel, vec2(0.0))) && all(lessThan(texel, vec2(extent)));
        uint h = read_history(clamp(ivec2(texel), ivec2(0), extent - 1));
        return inside && history_matches(h, clip.w) ? w * history_ao(h) + (1.0 - w) * ao : ao;
    }
    vec2 at = uv * vec2(extent) - 0.5;
    vec2 base = floor(at);
    vec2 f = at - base;
    float sum = 0.0;
    float weights = 0.0;
    [[unroll]] for (int k = 0; k < 4; k++) {
        vec2 o = vec2(float(k & 1), float(k >> 1));
        vec2 texel = base + o;
        bool inside = front && all(greaterThanEqual(texel, vec2(0.0))) && all(lessThan(texel, vec2(extent)));
        uint h = read_history(clamp(ivec2(texel), ivec2(0), extent - 1));
        float tap = inside && history_matches(h, clip.w) ? mix(1.0 - f.x, f.x, o.x) * mix(1.0 - f.y, f.y, o.y) : 0.0;
        sum += tap * history_ao(h);
        weights += tap;
    }
    return weights > 0.0 ? w * (sum / weights) + (1.0 - w) * ao : ao;
}
