//! Job files on disk: `<data>/jobs/<id>/<name>`. Every file is written to a
//! temporary name in the same folder, flushed, then renamed into place, so a
//! crash leaves either the whole old file, the whole new one, or nothing.
use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

pub use dualtile_spec::MAX_FILE_NAME;

#[derive(Debug, thiserror::Error)]
pub enum ArtifactError {
    #[error("file name `{0}` is not allowed: {1}")]
    BadName(String, &'static str),
    #[error("no file `{name}` for job {job}")]
    Missing { job: i64, name: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
}

/// A file name from outside (an upload, a spec): one plain path component,
/// no separators, no `..`, no leading dot, no control characters.
pub fn check_file_name(name: &str) -> Result<(), ArtifactError> {
    match dualtile_spec::file_name_problem(name) {
        Some(why) => Err(ArtifactError::BadName(name.to_owned(), why)),
        None => Ok(()),
    }
}

#[derive(Debug, Clone)]
pub struct Artifacts {
    root: PathBuf,
}

impl Artifacts {
    pub fn new(data_dir: &Path) -> Self {
        Self { root: data_dir.join("jobs") }
    }

    pub fn job_dir(&self, job: i64) -> PathBuf {
        self.root.join(job.to_string())
    }

    /// Write `bytes` as `name` for `job`, atomically.
    pub fn write(&self, job: i64, name: &str, bytes: &[u8]) -> Result<PathBuf, ArtifactError> {
        check_file_name(name)?;
        let dir = self.job_dir(job);
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| ArtifactError::Io { path, source }
        };
        fs::create_dir_all(&dir).map_err(io(&dir))?;
        let mut tmp = tempfile::Builder::new().prefix(".incoming-").tempfile_in(&dir).map_err(io(&dir))?;
        tmp.write_all(bytes).map_err(io(tmp.path()))?;
        tmp.as_file().sync_all().map_err(io(tmp.path()))?;
        let path = dir.join(name);
        tmp.persist(&path).map_err(|e| ArtifactError::Io { path: path.clone(), source: e.error })?;
        // The rename is durable only once the folder itself is flushed.
        fs::File::open(&dir).and_then(|d| d.sync_all()).map_err(io(&dir))?;
        Ok(path)
    }

    /// The path of an existing file of `job`.
    pub fn path(&self, job: i64, name: &str) -> Result<PathBuf, ArtifactError> {
        check_file_name(name)?;
        let path = self.job_dir(job).join(name);
        if path.is_file() { Ok(path) } else { Err(ArtifactError::Missing { job, name: name.to_owned() }) }
    }

    /// Names of the finished files of `job`, sorted.
    pub fn list(&self, job: i64) -> Vec<String> {
        let Ok(entries) = fs::read_dir(self.job_dir(job)) else { return Vec::new() };
        let mut names: Vec<String> = entries
            .filter_map(Result::ok)
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| !n.starts_with('.'))
            .collect();
        names.sort();
        names
    }

    /// Remove a job's folder (a submission that was refused after its files
    /// were written).
    pub fn remove_job(&self, job: i64) {
        let _ = fs::remove_dir_all(self.job_dir(job));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_names_are_refused() {
        for name in ["", "..", "../etc/passwd", "a/b", "a\\b", ".hidden", "nul\0", "c:x", &"x".repeat(200)] {
            assert!(check_file_name(name).is_err(), "{name:?} accepted");
        }
        for name in ["part.gcode", "camel dog (1).gcode", "ünïcode.gcode"] {
            check_file_name(name).unwrap();
        }
    }

    #[test]
    fn writes_replace_whole_files_and_leave_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let a = Artifacts::new(dir.path());
        a.write(7, "part.gcode", b"G28\n").unwrap();
        a.write(7, "part.gcode", b"G28\nG1 X1\n").unwrap();
        assert_eq!(fs::read(a.path(7, "part.gcode").unwrap()).unwrap(), b"G28\nG1 X1\n");
        assert_eq!(a.list(7), ["part.gcode"]);
        assert_eq!(fs::read_dir(a.job_dir(7)).unwrap().count(), 1);
        assert!(matches!(a.path(7, "other.gcode"), Err(ArtifactError::Missing { .. })));
        assert!(a.write(7, "../escape", b"x").is_err());
        assert!(!dir.path().join("jobs/escape").exists());
    }
}
