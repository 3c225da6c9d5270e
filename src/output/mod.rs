//! Writing read-back data: viewable 8-bit images (colour as is, depth and float data mapped to a stated range), and
//! the files that keep every value: EXR, NPY, 16-bit PNG for textures, NPY, JSON and CSV for buffers
//! ([`save_texture`], [`save_buffer`]), the `PWF32` float file.

pub mod array;
mod error;
pub mod exr;
mod float_buffer;
mod mapping;
pub mod montage;
pub mod npy;
pub mod png16;
mod rgb8;
mod save;
pub mod table;
#[cfg(test)]
mod tests;

pub use error::{FloatBufferError, OutputError};
pub use float_buffer::FloatBuffer;
pub use mapping::{Mapping, auto_mapping, png_bytes, save_png, to_rgba8, write_png};
pub use rgb8::Rgb8;
pub use save::{
    BUFFER_FILE, BufferFile, TEXTURE_FILE, TextureFile, buffer_file, check_texture, encode_texture, save_array,
    save_buffer, save_texture, texture_file,
};
