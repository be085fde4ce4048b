//! The output folder. Every artifact is written under a hidden temporary
//! name in the same folder, flushed, then renamed into place: a reader (the
//! daemon's download route, a user's file manager) never sees half a file,
//! and a crash leaves the old file, the new one, or nothing.
use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

use crate::PipelineError;

#[derive(Debug, Clone)]
pub struct OutDir {
    dir: PathBuf,
}

impl OutDir {
    /// The folder, created if missing.
    pub fn create(dir: &Path) -> Result<Self, PipelineError> {
        fs::create_dir_all(dir).map_err(|e| PipelineError::io(dir, e))?;
        Ok(Self { dir: dir.to_owned() })
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Write `name` atomically from `fill`, which writes to the open file.
    pub fn write_with(
        &self,
        name: &str,
        fill: impl FnOnce(&mut io::BufWriter<&fs::File>) -> Result<(), PipelineError>,
    ) -> Result<(), PipelineError> {
        let tmp = tempfile::Builder::new().prefix(".partial-").tempfile_in(&self.dir).map_err(|e| self.err(e))?;
        {
            let mut writer = io::BufWriter::new(tmp.as_file());
            fill(&mut writer)?;
            writer.flush().map_err(|e| PipelineError::io(tmp.path(), e))?;
        }
        tmp.as_file().sync_all().map_err(|e| PipelineError::io(tmp.path(), e))?;
        let path = self.dir.join(name);
        tmp.persist(&path).map_err(|e| PipelineError::io(&path, e.error))?;
        self.sync_dir()
    }

    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), PipelineError> {
        self.write_with(name, |w| w.write_all(bytes).map_err(|e| PipelineError::io(&self.dir.join(name), e)))
    }

    /// Let a stage that writes its own files (`Tiling::write(dir)`) write
    /// into a hidden folder here, then move each file into place. Returns
    /// the names moved, sorted.
    pub fn write_dir(
        &self,
        fill: impl FnOnce(&Path) -> Result<(), PipelineError>,
    ) -> Result<Vec<String>, PipelineError> {
        let tmp = tempfile::Builder::new().prefix(".partial-").tempdir_in(&self.dir).map_err(|e| self.err(e))?;
        fill(tmp.path())?;
        let mut names = Vec::new();
        for entry in fs::read_dir(tmp.path()).map_err(|e| PipelineError::io(tmp.path(), e))? {
            let entry = entry.map_err(|e| PipelineError::io(tmp.path(), e))?;
            if !entry.file_type().is_ok_and(|t| t.is_file()) {
                continue;
            }
            let file = fs::File::open(entry.path()).map_err(|e| PipelineError::io(&entry.path(), e))?;
            file.sync_all().map_err(|e| PipelineError::io(&entry.path(), e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let to = self.dir.join(&name);
            fs::rename(entry.path(), &to).map_err(|e| PipelineError::io(&to, e))?;
            names.push(name);
        }
        self.sync_dir()?;
        names.sort();
        Ok(names)
    }

    fn sync_dir(&self) -> Result<(), PipelineError> {
        // The rename is durable only once the folder itself is flushed.
        fs::File::open(&self.dir).and_then(|d| d.sync_all()).map_err(|e| self.err(e))
    }

    fn err(&self, e: io::Error) -> PipelineError {
        PipelineError::io(&self.dir, e)
    }
}
