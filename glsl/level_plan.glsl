// Mirrors the frame slot's plan in src/mssao/slots.rs (`LevelPlan`): per level, the nearest eye
// depth of its texels (float bits; all ones: none yet), which the module reads back to choose
// the next frame's levels, and the indirect dispatch of its samples pass over the tiles that
// reach a sample: workgroup counts (x, y, 1) and, in w, the tiles listed. The host resets it
// before each frame (nearest all ones, dispatch (0, 0, 1, 0)).
struct LevelPlanData {
    uint nearest[16];
    uvec4 dispatch[16];
};
