/// Why an SLA job could not be prepared or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SlaError {
    #[error("the mesh is empty: nothing to print")]
    EmptyMesh,
    #[error(
        "the part does not fit the display: it needs {need_x:.2} × {need_y:.2} mm{what}, the display is {have_x:.2} × {have_y:.2} mm"
    )]
    TooWide { need_x: f64, need_y: f64, have_x: f64, have_y: f64, what: &'static str },
    #[error(
        "the part is too tall: it reaches {need:.2} mm with its elevation and pad, the printer's limit is {have:.2} mm"
    )]
    TooTall { need: f64, have: f64 },
    #[error("option {name}: {message}")]
    Option { name: &'static str, message: String },
    #[error("PNG encoding failed: {0}")]
    Png(String),
    #[error("writing the archive failed: {0}")]
    Zip(#[from] zip::result::ZipError),
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    #[error("preview: {0}")]
    Preview(String),
}
