// The horizon estimator's finest-level directions: 16 unit vectors at 22.5 (k + 1) degrees.
// With FINEST_DIRECTIONS = 1, 2, 4, 8 or 16 the pass takes every (16 / FINEST_DIRECTIONS)-th,
// so the directions it takes are always evenly spaced over the turn, and up to 8 of them none
// lies along a texel row, column or diagonal. The CPU reference parses this table
// (src/reference/ao.rs): it is the single source.
const int DIRECTIONS_MAX = 16;
const vec2 DIRECTIONS[DIRECTIONS_MAX] = vec2[](
    vec2(0.92387953, 0.38268343),
    vec2(0.70710678, 0.70710678),
    vec2(0.38268343, 0.92387953),
    vec2(0.00000000, 1.00000000),
    vec2(-0.38268343, 0.92387953),
    vec2(-0.70710678, 0.70710678),
    vec2(-0.92387953, 0.38268343),
    vec2(-1.00000000, 0.00000000),
    vec2(-0.92387953, -0.38268343),
    vec2(-0.70710678, -0.70710678),
    vec2(-0.38268343, -0.92387953),
    vec2(-0.00000000, -1.00000000),
    vec2(0.38268343, -0.92387953),
    vec2(0.70710678, -0.70710678),
    vec2(0.92387953, -0.38268343),
    vec2(1.00000000, -0.00000000)
);
