//! Image files the examples write: PNG (8-bit) and EXR (32-bit float).

use std::path::Path;

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file could not be created or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The encoder failed.
    #[error("{path}: {message}")]
    Encode {
        /// The file.
        path: String,
        /// The cause.
        message: String,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.display().to_string(), source }
}

fn encode_error(path: &Path) -> impl FnOnce(png::EncodingError) -> OutputError + '_ {
    move |e| OutputError::Encode { path: path.display().to_string(), message: e.to_string() }
}

fn write_png(path: &Path, width: u32, height: u32, color: png::ColorType, data: &[u8]) -> Result<(), OutputError> {
    let file = std::fs::File::create(path).map_err(io_error(path))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(color);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(encode_error(path))?;
    writer.write_image_data(data).map_err(encode_error(path))
}

/// A grey PNG of values in [0, 1] (clamped), row-major.
pub fn write_png_gray(path: &Path, width: u32, height: u32, values: &[f32]) -> Result<(), OutputError> {
    let bytes: Vec<u8> = values.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
    write_png(path, width, height, png::ColorType::Grayscale, &bytes)
}

/// An RGBA8 PNG.
pub fn write_png_rgba(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), OutputError> {
    write_png(path, width, height, png::ColorType::Rgba, rgba)
}

/// A one-channel (`Y`) 32-bit float EXR.
pub fn write_exr_gray(path: &Path, width: u32, height: u32, values: &[f32]) -> Result<(), OutputError> {
    use exr::prelude::*;
    let channel = AnyChannel::new("Y", FlatSamples::F32(values.to_vec()));
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::named("ao"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(std::iter::once(channel).collect()),
    );
    Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| OutputError::Encode { path: path.display().to_string(), message: e.to_string() })
}

/// Reads a one-channel EXR written by [`write_exr_gray`]: (width, height, values).
pub fn read_exr_gray(path: &Path) -> Result<(u32, u32, Vec<f32>), OutputError> {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path)
        .map_err(|e| OutputError::Encode { path: path.display().to_string(), message: e.to_string() })?;
    let layer = image
        .layer_data
        .first()
        .ok_or_else(|| OutputError::Encode { path: path.display().to_string(), message: "no layer".into() })?;
    let size = layer.size;
    let values = layer.channel_data.list.first().map(|c| c.sample_data.values_as_f32().collect()).unwrap_or_default();
    Ok((size.0 as u32, size.1 as u32, values))
}
