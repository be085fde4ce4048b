//! The shape library: shipped shapes embedded at build time, or a folder.
use std::path::Path;

use crate::import::{Format, ImportError, load_shape, parse_shape};
use crate::shape::{Shape, ShapeError, ShapeOptions};

/// (name, JSON text) of every shipped shape, sorted by name.
pub static FILES: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/library.rs"));

pub fn names() -> Vec<&'static str> {
    FILES.iter().map(|(n, _)| *n).collect()
}

/// One shipped shape by name, if there is one.
pub fn builtin_shape(name: &str, options: &ShapeOptions) -> Option<Result<Shape, ShapeError>> {
    FILES.iter().find(|(n, _)| *n == name).map(|(n, text)| parse_shape(text.as_bytes(), Some(Format::Json), n, options))
}

/// Every shipped shape, normalised with the default options. Shipped shapes
/// are checked by the test suite, so a failure here is a build defect.
pub fn builtin() -> Vec<Shape> {
    FILES
        .iter()
        .map(|(n, text)| {
            parse_shape(text.as_bytes(), Some(Format::Json), n, &ShapeOptions::default())
                .unwrap_or_else(|e| panic!("shipped library shape {n} is invalid: {e}"))
        })
        .collect()
}

/// Every .json, .svg and .png shape in `dir`, sorted by file name; the first
/// bad file stops the load with its name in the error.
pub fn load_dir(dir: &Path, options: &ShapeOptions) -> Result<Vec<Shape>, ImportError> {
    let read_err = |e: std::io::Error| ImportError::Read { path: dir.to_owned(), reason: e.to_string() };
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .map_err(read_err)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| ["json", "svg", "png"].contains(&e.to_ascii_lowercase().as_str()))
        })
        .collect();
    paths.sort();
    paths.iter().map(|p| load_shape(p, options)).collect()
}

/// A shape given on the command line: an existing file, else a shipped
/// shape's name.
pub fn resolve(spec: &str, options: &ShapeOptions) -> Result<Shape, ImportError> {
    let path = Path::new(spec);
    if path.exists() {
        return load_shape(path, options);
    }
    match builtin_shape(spec, options) {
        Some(result) => result.map_err(|source| ImportError::Shape { path: path.to_owned(), source }),
        None => Err(ImportError::Read {
            path: path.to_owned(),
            reason: format!(
                "no such file, and no library shape of that name (library: {})",
                if FILES.is_empty() { "empty".to_owned() } else { names().join(", ") }
            ),
        }),
    }
}
