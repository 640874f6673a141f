//! What comes in from the user's files: size limits, reading text, writing
//! outputs atomically and checking them against the inputs (`files`), and
//! TOML files with their error locations (`toml`), and the one error of
//! robot and world files (`error`).

pub mod error;
pub mod files;
pub mod toml;

pub use error::{DescriptionError, FileKind};
