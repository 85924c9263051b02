//! Where the module stands between frames: one value that `record` reads and advances, and that
//! a change of settings or extent resets.

use crate::frame::FrameSequence;

/// The module's state between frames.
pub(super) struct FrameState {
    /// The module's images are as created (UNDEFINED, never used, the output not yet handed to
    /// the engine): the next `record` transitions them and waits for no earlier frame.
    pub(super) images_fresh: bool,
    /// Which history image holds last frame's history.
    pub(super) history_read: usize,
    /// Whether last frame's history may be read.
    pub(super) history_valid: bool,
    /// Frames recorded so far (wrapping): picks each frame's sample rotation.
    pub(super) frames_recorded: u32,
    /// Per frame slot: whether its nearest depths were measured with the current levels.
    pub(super) depths_measured: Vec<bool>,
    /// Levels the last `record` dispatched.
    pub(super) levels_dispatched: u32,
    /// The coarse levels whose grid the last `record` walked whole (bit i: level i).
    pub(super) whole_grid_levels: u32,
}

impl FrameState {
    /// A new module's: fresh images, no history, nothing measured.
    pub(super) fn new(frames_in_flight: u32, levels: u32) -> Self {
        Self {
            images_fresh: true,
            history_read: 0,
            history_valid: false,
            frames_recorded: 0,
            depths_measured: vec![false; frames_in_flight as usize],
            levels_dispatched: levels,
            whole_grid_levels: 0,
        }
    }

    /// The images were rebuilt: they are fresh and history image 0 is read first.
    pub(super) fn images_rebuilt(&mut self) {
        self.images_fresh = true;
        self.history_read = 0;
    }

    /// The settings or the extent changed: the history and the measured depths no longer apply.
    pub(super) fn settings_changed(&mut self) {
        self.history_valid = false;
        self.depths_measured.fill(false);
    }

    /// This frame's place in the sequence, for its constants.
    pub(super) fn sequence(&self) -> FrameSequence {
        FrameSequence { history_valid: self.history_valid, number: self.frames_recorded }
    }

    /// A frame was recorded in `slot`, dispatching `dispatched` levels (`whole_grid_levels`
    /// walked whole), with the temporal filter on or off: the history it wrote is read next.
    pub(super) fn recorded(&mut self, slot: usize, temporal: bool, dispatched: u32, whole_grid_levels: u32) {
        self.images_fresh = false;
        self.history_read = 1 - self.history_read;
        self.history_valid = temporal;
        self.frames_recorded = self.frames_recorded.wrapping_add(1);
        self.depths_measured[slot] = true;
        self.levels_dispatched = dispatched;
        self.whole_grid_levels = whole_grid_levels;
    }
}
