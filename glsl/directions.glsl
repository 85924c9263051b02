// The horizon estimator's finest-level directions: 8 unit vectors at 22.5 + 45k degrees. With
// FINEST_DIRECTIONS = 1, 2, 4 or 8 the pass takes every (8 / FINEST_DIRECTIONS)-th, so the
// directions it takes are always evenly spaced over the turn and none lies along a texel row
// or column. The CPU reference parses this table (src/reference/ao.rs): it is the single source.
const int DIRECTIONS_MAX = 8;
const vec2 DIRECTIONS[DIRECTIONS_MAX] = vec2[](
    vec2(0.92387953, 0.38268343),
    vec2(0.38268343, 0.92387953),
    vec2(-0.38268343, 0.92387953),
    vec2(-0.92387953, 0.38268343),
    vec2(-0.92387953, -0.38268343),
    vec2(-0.38268343, -0.92387953),
    vec2(0.38268343, -0.92387953),
    vec2(0.92387953, -0.38268343)
);
