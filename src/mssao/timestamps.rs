//! Timestamp queries around every dispatch of a frame (`Settings::timestamps`) and the
//! per-pass GPU times read back from them.

use super::{Mssao, PassTiming};
use crate::error::{Error, Result};
use crate::passes;
use ash::vk;

/// Two timestamps around the first pass and one after each further pass.
pub(super) fn queries_per_slot(levels: u32) -> u32 {
    passes::dispatches_per_frame(levels as usize) as u32 + 1
}

/// Writes a frame slot's timestamps into the command buffer, when they are on: resets the
/// slot's queries when made, then each [`Stamps::stamp`] writes the next one.
pub(super) struct Stamps<'a> {
    device: &'a ash::Device,
    cmd: vk::CommandBuffer,
    queries: vk::QueryPool,
    next: u32,
    on: bool,
}

impl<'a> Stamps<'a> {
    /// For frame slot `slot` of a module of `levels` levels.
    pub(super) fn begin(
        device: &'a ash::Device,
        cmd: vk::CommandBuffer,
        queries: vk::QueryPool,
        (slot, levels): (usize, u32),
        on: bool,
    ) -> Self {
        let base = slot as u32 * queries_per_slot(levels);
        if on {
            unsafe { device.cmd_reset_query_pool(cmd, queries, base, queries_per_slot(levels)) };
        }
        Self { device, cmd, queries, next: base, on }
    }

    /// The next timestamp, after the work of `stage` recorded so far.
    pub(super) fn stamp(&mut self, stage: vk::PipelineStageFlags2) {
        if self.on {
            unsafe { self.device.cmd_write_timestamp2(self.cmd, stage, self.queries, self.next) };
            self.next += 1;
        }
    }
}

impl Mssao {
    /// GPU times of the passes of the last frame recorded in `frame_index`, if timestamps are
    /// on and that frame has finished; `None` otherwise. Never waits.
    pub fn timings(&self, frame_index: usize) -> Result<Option<Vec<PassTiming>>> {
        let Some(slot) = self.resources.slots.get(frame_index) else {
            return Err(Error::InvalidInput(format!("frame index {frame_index} >= frames in flight")));
        };
        if slot.timed.is_empty() {
            return Ok(None);
        }
        let mut stamps = vec![0u64; slot.timed.len() + 1];
        let first = frame_index as u32 * queries_per_slot(self.levels.count);
        match unsafe {
            self.device.get_query_pool_results(
                self.resources.queries,
                first,
                &mut stamps,
                vk::QueryResultFlags::TYPE_64,
            )
        } {
            Ok(()) => {}
            Err(vk::Result::NOT_READY) => return Ok(None),
            Err(result) => return Err(Error::Vulkan { call: "vkGetQueryPoolResults", result }),
        }
        let names = slot.timed.iter().map(|(pass, level)| pass.timing_name(*level));
        Ok(Some(
            names
                .zip(stamps.windows(2))
                .map(|(name, w)| PassTiming {
                    name,
                    ms: (w[1].wrapping_sub(w[0])) as f64 * self.timestamp_period_ns * 1e-6,
                })
                .collect(),
        ))
    }
}
