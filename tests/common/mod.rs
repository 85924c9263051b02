//! Shared by the integration tests: the validation gate, and the closed forms more than one
//! test file scores against.
#![allow(dead_code)]

use mssao::harness::{Harness, HarnessOptions, TestEngine, ValidationMessage};
use mssao::reference::GBuffer;

/// A harness with validation and synchronization validation on. Fails the test (never skips)
/// when no driver or no validation layer is present.
pub fn harness() -> Harness {
    Harness::new(HarnessOptions { validation: true }).unwrap_or_else(|e| panic!("cannot make the Vulkan harness: {e}"))
}

/// A test engine over `gbuffer` on a validated harness.
pub fn engine(gbuffer: GBuffer) -> TestEngine {
    TestEngine::new(harness(), gbuffer).expect("test engine")
}

/// Fails the test on any warning or error the layer reported.
pub fn assert_no_messages(messages: Vec<ValidationMessage>) {
    if !messages.is_empty() {
        let list: Vec<String> = messages.iter().map(|m| m.to_string()).collect();
        panic!("validation reported {} message(s):\n{}", list.len(), list.join("\n"));
    }
}

/// Destroys the harness and applies the gate.
pub fn assert_clean(harness: Harness) {
    assert_no_messages(harness.finish());
}

/// Destroys module and engine and applies the gate.
pub fn finish(engine: TestEngine, module: mssao::Mssao) {
    module.destroy();
    assert_no_messages(engine.finish());
}

/// The corner's closed form: a floor point at distance k d_max from a wall meeting it at 90
/// degrees has AO (2/pi) [pi/4 (1 + 2k^2) - 3/2 k sqrt(1 - k^2) - (1/2 + k^2) asin k].
pub fn corner_closed_form(k: f32) -> f32 {
    if k >= 1.0 {
        return 0.0;
    }
    let pi = std::f32::consts::PI;
    2.0 / pi * (pi / 4.0 * (1.0 + 2.0 * k * k) - 1.5 * k * (1.0 - k * k).sqrt() - (0.5 + k * k) * k.asin())
}
