//! The scripted smoke run (`--script --frames N`): per frame, the input a user would give. A
//! camera path in four quarters (forward, turn right, strafe and rise, back while turning left),
//! a window resize at the first quarter and presses of every toggle key after the second.

use glam::Vec2;
use winit::keyboard::KeyCode;

/// The toggle keys in the order the script presses them, each with the frames until the next
/// press: each twice, back to where it started, except the preset, which cycles on through three
/// more presets, and the AO method, pressed round all four methods back to MSSAO. Each method
/// stays for three frames: its first frame's GPU times come back when that frame's slot is
/// waited for again, two frames later (two frames in flight).
const TOGGLES: [(KeyCode, u64); 13] = [
    (KeyCode::KeyO, 1),
    (KeyCode::KeyO, 1),
    (KeyCode::KeyV, 1),
    (KeyCode::KeyV, 1),
    (KeyCode::KeyP, 1),
    (KeyCode::KeyP, 1),
    (KeyCode::KeyP, 1),
    (KeyCode::KeyX, 1),
    (KeyCode::KeyX, 1),
    (KeyCode::KeyM, 3),
    (KeyCode::KeyM, 3),
    (KeyCode::KeyM, 3),
    (KeyCode::KeyM, 3),
];

/// Frames from the first press to the end of the last method's stay.
const TOGGLE_FRAMES: u64 = {
    let mut sum = 0;
    let mut i = 0;
    while i < TOGGLES.len() {
        sum += TOGGLES[i].1;
        i += 1;
    }
    sum
};

/// The least `--frames` with room for every step: the presses start halfway through.
pub const MIN_FRAMES: u64 = 2 * TOGGLE_FRAMES;

/// One frame's synthetic input.
pub struct Step {
    /// Movement keys held during the frame.
    pub held: &'static [KeyCode],
    /// Mouse drag in pixels (x right, y down).
    pub drag: Vec2,
    /// A key pressed before the frame.
    pub press: Option<KeyCode>,
    /// Request the window to grow by a quarter before the frame.
    pub resize: bool,
}

/// The script for a run of `frames` frames.
pub struct Script {
    quarter: u64,
}

impl Script {
    /// The script for `frames` frames, at least [`MIN_FRAMES`].
    pub fn new(frames: u64) -> Result<Self, String> {
        if frames < MIN_FRAMES {
            return Err(format!("--script needs --frames {MIN_FRAMES} or more"));
        }
        Ok(Self { quarter: frames / 4 })
    }

    /// The input of frame `frame`.
    pub fn step(&self, frame: u64) -> Step {
        let q = self.quarter;
        let (held, drag): (&'static [KeyCode], Vec2) = match frame / q {
            0 => (&[KeyCode::KeyW], Vec2::ZERO),
            1 => (&[], Vec2::new(6.0, 1.0)),
            2 => (&[KeyCode::KeyD, KeyCode::KeyE], Vec2::ZERO),
            _ => (&[KeyCode::KeyS], Vec2::new(-6.0, -1.0)),
        };
        let press = frame.checked_sub(2 * q).and_then(|offset| {
            let mut start = 0;
            TOGGLES.iter().find_map(|&(key, frames)| {
                let pressed = (start == offset).then_some(key);
                start += frames;
                pressed
            })
        });
        Step { held, drag, press, resize: frame == q }
    }
}
