//! The one error type of the crate: every fallible call returns [`Result`].

use ash::vk;

/// What went wrong, in terms the caller can act on.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A Vulkan call failed; `call` names it.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan function that failed.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },
    /// An image extent with a zero side, or larger than the device allows.
    #[error("invalid extent {width}x{height}: {reason}")]
    InvalidExtent {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Why it was refused.
        reason: &'static str,
    },
    /// A format the module cannot take for this input.
    #[error("unsupported {input} format {format:?}: {reason}")]
    UnsupportedFormat {
        /// Which input ("depth", "normal").
        input: &'static str,
        /// The format given.
        format: vk::Format,
        /// Why, or which formats are taken.
        reason: &'static str,
    },
    /// A setting outside its documented range.
    #[error("setting `{name}` = {value} is out of range: {expected}")]
    InvalidSetting {
        /// The field of [`crate::Settings`] (or `preset`, a [`crate::Preset`] parsed by name; `estimator` parsed by name).
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// The accepted range.
        expected: &'static str,
    },
    /// The device lacks a feature or limit the module needs.
    #[error("the device lacks {0}")]
    MissingFeature(&'static str),
    /// A per-frame input that cannot be used (a matrix that is not a perspective projection, a
    /// frame index past the frames in flight, ...).
    #[error("invalid frame input: {0}")]
    InvalidInput(String),
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Maps a raw Vulkan result to [`Error::Vulkan`] naming the call.
pub(crate) trait VkContext<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::Vulkan { call, result })
    }
}
