//! Shared by the integration tests: the validation gate.
#![allow(dead_code)]

pub mod engine;
pub mod scene;

use mssao::harness::{Harness, HarnessOptions, ValidationMessage};

/// A harness with validation and synchronization validation on. Fails the test (never skips)
/// when no driver or no validation layer is present.
pub fn harness() -> Harness {
    Harness::new(HarnessOptions { validation: true })
        .unwrap_or_else(|e| panic!("cannot make the Vulkan harness: {e}"))
}

/// Destroys the harness and fails the test on any warning or error the layer reported.
pub fn assert_clean(harness: Harness) {
    let messages: Vec<ValidationMessage> = harness.finish();
    if !messages.is_empty() {
        let list: Vec<String> = messages.iter().map(|m| m.to_string()).collect();
        panic!(
            "validation reported {} message(s):\n{}",
            list.len(),
            list.join("\n")
        );
    }
}
