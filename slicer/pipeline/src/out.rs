//! The output folder. A run publishes all its artifacts or none: every
//! stage writes into a hidden staging folder inside the output folder, and
//! only a run that finished moves them into place ([`OutDir::publish`]),
//! each by a rename, then flushes the folder. A cancelled or failed run
//! drops its staging folder, so a reader (the daemon's download route, a
//! user's file manager) never sees half a file, nor the tiling of a job
//! that was cancelled while slicing; a crash leaves the old files, the new
//! ones, or a hidden `.partial-*` folder that readers skip.
use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

use crate::PipelineError;

#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    staging: tempfile::TempDir,
}

impl OutDir {
    /// The folder, created if missing, with a fresh staging folder in it.
    pub fn create(dir: &Path) -> Result<Self, PipelineError> {
        fs::create_dir_all(dir).map_err(|e| PipelineError::io(dir, e))?;
        let staging =
            tempfile::Builder::new().prefix(".partial-run-").tempdir_in(dir).map_err(|e| PipelineError::io(dir, e))?;
        Ok(Self { dir: dir.to_owned(), staging })
    }

    /// Where the artifacts go once published.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Stage `name` from `fill`, which writes to the open file.
    pub fn write_with(
        &self,
        name: &str,
        fill: impl FnOnce(&mut io::BufWriter<&fs::File>) -> Result<(), PipelineError>,
    ) -> Result<(), PipelineError> {
        let path = self.staging.path().join(name);
        let file = fs::File::create(&path).map_err(|e| PipelineError::io(&path, e))?;
        let mut writer = io::BufWriter::new(&file);
        fill(&mut writer)?;
        writer.flush().map_err(|e| PipelineError::io(&path, e))?;
        drop(writer);
        file.sync_all().map_err(|e| PipelineError::io(&path, e))
    }

    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), PipelineError> {
        self.write_with(name, |w| w.write_all(bytes).map_err(|e| PipelineError::io(&self.dir.join(name), e)))
    }

    /// Let a stage that writes its own files (`Tiling::write(dir)`) write
    /// into a folder of its own, then stage each file it wrote. Returns the
    /// names, sorted.
    pub fn write_dir(
        &self,
        fill: impl FnOnce(&Path) -> Result<(), PipelineError>,
    ) -> Result<Vec<String>, PipelineError> {
        let tmp =
            tempfile::Builder::new().prefix(".stage-").tempdir_in(self.staging.path()).map_err(|e| self.err(e))?;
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
            let to = self.staging.path().join(&name);
            fs::rename(entry.path(), &to).map_err(|e| PipelineError::io(&to, e))?;
            names.push(name);
        }
        names.sort();
        Ok(names)
    }

    /// Move every staged file into the output folder and flush it. Returns
    /// the names published, sorted.
    pub fn publish(self) -> Result<Vec<String>, PipelineError> {
        let staging = self.staging.path();
        let mut names = Vec::new();
        for entry in fs::read_dir(staging).map_err(|e| PipelineError::io(staging, e))? {
            let entry = entry.map_err(|e| PipelineError::io(staging, e))?;
            if entry.file_type().is_ok_and(|t| t.is_file()) {
                names.push(entry.file_name().to_string_lossy().into_owned());
            }
        }
        names.sort();
        for name in &names {
            let to = self.dir.join(name);
            fs::rename(staging.join(name), &to).map_err(|e| PipelineError::io(&to, e))?;
        }
        // The renames are durable only once the folder itself is flushed.
        fs::File::open(&self.dir).and_then(|d| d.sync_all()).map_err(|e| self.err(e))?;
        Ok(names)
    }

    fn err(&self, e: io::Error) -> PipelineError {
        PipelineError::io(&self.dir, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn visible(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect();
        names.sort();
        names
    }

    #[test]
    fn nothing_is_visible_until_published_and_a_dropped_run_leaves_nothing() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("camel.svg"), "<svg/>").unwrap();
        let out = OutDir::create(root.path()).unwrap();
        out.write("a.txt", b"one").unwrap();
        let names = out.write_dir(|dir| fs::write(dir.join("b.txt"), "two").map_err(|e| PipelineError::io(dir, e)));
        assert_eq!(names.unwrap(), ["b.txt"]);
        assert_eq!(visible(root.path()), ["camel.svg"], "staged files are hidden");
        assert_eq!(out.publish().unwrap(), ["a.txt", "b.txt"]);
        assert_eq!(visible(root.path()), ["a.txt", "b.txt", "camel.svg"]);
        assert_eq!(fs::read_to_string(root.path().join("b.txt")).unwrap(), "two");

        let dropped = OutDir::create(root.path()).unwrap();
        dropped.write("a.txt", b"replaced?").unwrap();
        dropped.write("c.txt", b"three").unwrap();
        drop(dropped);
        let all: Vec<_> = fs::read_dir(root.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(all.len(), 3, "the staging folder went with the run: {all:?}");
        assert_eq!(fs::read_to_string(root.path().join("a.txt")).unwrap(), "one");
    }
}
