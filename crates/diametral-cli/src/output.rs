//! Atomic output: an [`OutputSet`] stages named files as temporary files inside the target
//! directory and commits them all by rename, so a reader never sees a half-written file.
//!
//! Every output of a run goes through one set (`summary.json`, `trajectory.csv`,
//! `legs.csv` today; later features add their files the same way). Guarantees:
//!
//! * nothing is renamed until every file has been written completely and synced;
//! * each file appears under its final name by one `rename` within the directory, so it is
//!   either the complete new file or (if it existed) the complete old one;
//! * if staging fails, or the set is dropped without [`OutputSet::commit`], every temporary
//!   file is removed, and so is the directory if this set created it and it is empty.
//!
//! Renames of distinct files are separate operations: if the operating system fails one of
//! them half-way through a commit, the files renamed before it stay (complete) and the rest
//! are discarded.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tempfile::NamedTempFile;

/// Prefix of the temporary files a set stages (hidden on Unix).
pub const TEMP_PREFIX: &str = ".diametral-";

/// A set of output files staged in one directory and committed together.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    created_dir: bool,
    staged: Vec<(String, NamedTempFile)>,
}

impl OutputSet {
    /// Opens the output directory `dir`, creating it (and its parents) if needed.
    pub fn create(dir: &Path) -> Result<Self> {
        let existed = dir.is_dir();
        fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory `{}`", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            created_dir: !existed,
            staged: Vec::new(),
        })
    }

    /// The target directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Names of the files staged so far, in staging order.
    pub fn names(&self) -> Vec<&str> {
        self.staged.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// Stages the file `name` (a plain file name, unique in the set) with the contents
    /// `write` produces. The writer is buffered; the file is flushed and synced afterwards.
    pub fn stage<F>(&mut self, name: &str, write: F) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> Result<()>,
    {
        let valid = !name.is_empty()
            && name != "."
            && name != ".."
            && !name.starts_with(TEMP_PREFIX)
            && !name.contains(['/', '\\']);
        if !valid {
            bail!("invalid output file name `{name}`");
        }
        if self.staged.iter().any(|(n, _)| n == name) {
            bail!("output file `{name}` staged twice");
        }
        let mut builder = tempfile::Builder::new();
        builder.prefix(TEMP_PREFIX).suffix(".tmp");
        // Final files get the permissions of any new file (0666 less the umask), not the
        // owner-only permissions of a temporary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(fs::Permissions::from_mode(0o666));
        }
        let mut tmp = builder.tempfile_in(&self.dir).with_context(|| {
            format!("cannot create a temporary file in `{}`", self.dir.display())
        })?;
        {
            let mut w = BufWriter::new(tmp.as_file_mut());
            write(&mut w).with_context(|| format!("cannot write `{name}`"))?;
            w.flush()
                .with_context(|| format!("cannot write `{name}`"))?;
        }
        tmp.as_file()
            .sync_all()
            .with_context(|| format!("cannot sync `{name}`"))?;
        self.staged.push((name.to_string(), tmp));
        Ok(())
    }

    /// Renames every staged file to its final name and returns the final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut done = Vec::with_capacity(self.staged.len());
        for (name, tmp) in std::mem::take(&mut self.staged) {
            let target = self.dir.join(&name);
            tmp.persist(&target).map_err(|e| e.error).with_context(|| {
                format!(
                    "cannot move `{name}` into place in `{}`",
                    self.dir.display()
                )
            })?;
            done.push(target);
        }
        // Make the renames durable where the platform allows it (best effort).
        if let Ok(d) = File::open(&self.dir) {
            let _ = d.sync_all();
        }
        self.created_dir = false;
        Ok(done)
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // Dropping the temporary files deletes them; then remove the directory if this set
        // created it and nothing else is in it.
        self.staged.clear();
        if self.created_dir {
            let _ = fs::remove_dir(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn commit_moves_every_file_into_place() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("a/b");
        let mut set = OutputSet::create(&dir).unwrap();
        set.stage("one.txt", |w| Ok(w.write_all(b"1")?)).unwrap();
        set.stage("two.txt", |w| Ok(w.write_all(b"22")?)).unwrap();
        assert_eq!(set.names(), ["one.txt", "two.txt"]);
        // Nothing visible under its final name before the commit.
        assert!(listing(&dir).iter().all(|n| n.starts_with(TEMP_PREFIX)));
        let paths = set.commit().unwrap();
        assert_eq!(paths.len(), 2);
        assert_eq!(listing(&dir), ["one.txt", "two.txt"]);
        assert_eq!(fs::read(dir.join("two.txt")).unwrap(), b"22");
    }

    #[test]
    fn failure_leaves_nothing_behind() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("new");
        {
            let mut set = OutputSet::create(&dir).unwrap();
            set.stage("ok.txt", |w| Ok(w.write_all(b"fine")?)).unwrap();
            let err = set
                .stage("bad.txt", |w| {
                    w.write_all(b"half")?;
                    bail!("simulated failure")
                })
                .unwrap_err();
            assert!(format!("{err:#}").contains("simulated failure"));
        }
        assert!(
            !dir.exists(),
            "the directory this set created is removed again"
        );
    }

    #[test]
    fn existing_directory_is_kept_and_files_replaced_whole() {
        let root = tempfile::tempdir().unwrap();
        fs::write(root.path().join("one.txt"), "old").unwrap();
        {
            let mut set = OutputSet::create(root.path()).unwrap();
            set.stage("one.txt", |w| Ok(w.write_all(b"new")?)).unwrap();
            // dropped without commit
        }
        assert_eq!(listing(root.path()), ["one.txt"]);
        assert_eq!(
            fs::read_to_string(root.path().join("one.txt")).unwrap(),
            "old"
        );
        let mut set = OutputSet::create(root.path()).unwrap();
        set.stage("one.txt", |w| Ok(w.write_all(b"new")?)).unwrap();
        set.commit().unwrap();
        assert_eq!(
            fs::read_to_string(root.path().join("one.txt")).unwrap(),
            "new"
        );
    }

    #[test]
    fn names_must_be_plain_and_unique() {
        let root = tempfile::tempdir().unwrap();
        let mut set = OutputSet::create(root.path()).unwrap();
        for bad in ["", "..", "a/b", ".diametral-x"] {
            assert!(set.stage(bad, |_| Ok(())).is_err(), "{bad:?}");
        }
        set.stage("x", |_| Ok(())).unwrap();
        assert!(set.stage("x", |_| Ok(())).is_err());
    }
}
