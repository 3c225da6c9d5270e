//! The file boundary: every user file is read through [`read`] (regular files only, capped, UTF-8 located) and every
//! output is written through [`write`] (checked first, then written atomically).

pub mod read;
pub mod write;

pub use read::{FileKind, InvalidUtf8, ReadError, TextError, read_bytes, read_text};
pub use write::{OutputKind, WriteError, check_output, write_atomic, write_new};
