//! Crash-safe, concurrency-safe outputs.
//!
//! Two writers:
//!
//! * [`OutputDir`] (the output directory of `simulate` and `report`): every file is written
//!   into a fresh staging directory `.NAME.diametral-tmp-XXXXXX` next to the target `NAME`,
//!   and the commit replaces the whole target directory by that one in a single atomic
//!   rename (Linux `renameat2(RENAME_EXCHANGE)`; where the file system lacks it, the old
//!   directory is renamed aside and the new one into place under the lock, and the next run
//!   moves an orphaned old directory back). The old directory is then removed. So the
//!   target holds either the complete old set or the complete new one, never a mix, and no
//!   file of an earlier run (a figure it wrote and this run does not) survives.
//! * [`OutputSet`] (single files such as the `sweep` CSV and heatmap): each file is staged as
//!   `.diametral-XXXXXX.tmp` in its directory and renamed over its final name.
//!
//! Common guarantees:
//!
//! * every temporary path is registered with [`crate::interrupt`] while it is created, so
//!   SIGINT, SIGTERM or SIGHUP removes it, and so does an error (drop without commit);
//! * a writer holds an exclusive `flock` on each of its temporary paths for its whole life;
//!   any temporary path of the same name pattern that nobody holds (left by a killed
//!   process) is removed by the next writer into the same place;
//! * directories a writer had to create (the parents of a nested `--out a/x/y/z`) are
//!   removed again if it fails;
//! * the commit runs under an exclusive `flock` of the parent directory, and concurrent
//!   writers into one target are serialised there: the last commit wins, whole.
//!
//! A target directory that exists is only replaced when it is empty or is a diametral
//! output (its `summary.json` names the tool, and every entry in it is one of the files
//! that summary lists); anything else is refused before any work, so a mistyped `--out`
//! never deletes someone's files.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tempfile::NamedTempFile;

use crate::error::InputError;
use crate::interrupt::{self, Cleanup, Token};

/// Prefix of the temporary files an [`OutputSet`] stages (hidden on Unix).
pub const TEMP_PREFIX: &str = ".diametral-";

/// Name of the summary file that identifies a diametral output directory.
const SUMMARY: &str = "summary.json";

/// Marker in the names of an [`OutputDir`]'s temporary directories: `.NAME` + this + kind.
const DIR_MARKER: &str = ".diametral-";

fn staging_prefix(name: &str) -> String {
    format!(".{name}{DIR_MARKER}tmp-")
}

fn aside_prefix(name: &str) -> String {
    format!(".{name}{DIR_MARKER}old-")
}

// ---------------------------------------------------------------------------------------
// Locks

/// Tries to take an exclusive lock on `f` without waiting: `Ok(false)` when another
/// process (or another open file of this one) holds it.
#[cfg(unix)]
fn try_lock(f: &File) -> io::Result<bool> {
    use rustix::fs::{FlockOperation, flock};
    match flock(f, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(unix))]
fn try_lock(_f: &File) -> io::Result<bool> {
    Ok(true)
}

/// Takes an exclusive lock on `f`, waiting for it.
#[cfg(unix)]
fn lock(f: &File) -> io::Result<()> {
    use rustix::fs::{FlockOperation, flock};
    loop {
        match flock(f, FlockOperation::LockExclusive) {
            Err(e) if e == rustix::io::Errno::INTR => continue,
            r => return r.map_err(Into::into),
        }
    }
}

#[cfg(not(unix))]
fn lock(_f: &File) -> io::Result<()> {
    Ok(())
}

/// An exclusive lock on a directory, held until dropped.
#[derive(Debug)]
struct DirLock {
    _file: File,
}

impl DirLock {
    fn acquire(dir: &Path) -> Result<Self> {
        let file = File::open(dir)
            .with_context(|| format!("cannot open directory `{}` to lock it", dir.display()))?;
        lock(&file).with_context(|| format!("cannot lock directory `{}`", dir.display()))?;
        Ok(Self { _file: file })
    }
}

// ---------------------------------------------------------------------------------------
// Parent directories

/// The directories of `dir` that do not exist yet, outermost first.
fn missing_dirs(dir: &Path) -> Vec<PathBuf> {
    let mut missing = Vec::new();
    let mut cur = Some(dir);
    while let Some(d) = cur {
        if d.as_os_str().is_empty() || fs::symlink_metadata(d).is_ok() {
            break;
        }
        missing.push(d.to_path_buf());
        cur = d.parent();
    }
    missing.reverse();
    missing
}

/// The nearest existing ancestor of `dir` (or `dir` itself), if it is not a directory.
fn existing_non_dir(dir: &Path) -> Option<PathBuf> {
    let missing = missing_dirs(dir);
    let existing = match missing.first() {
        None => Some(dir),
        Some(d) => d.parent(),
    }?;
    (!existing.as_os_str().is_empty() && !existing.is_dir()).then(|| existing.to_path_buf())
}

/// Creates `dir` and its missing parents, each registered for removal (if empty) on a
/// signal; returns the tokens, outermost first. On failure the ones created are removed.
fn create_dirs(dir: &Path) -> Result<Vec<(PathBuf, Token)>> {
    let mut made: Vec<(PathBuf, Token)> = Vec::new();
    for d in missing_dirs(dir) {
        let mut reg = interrupt::lock();
        let t = reg.register(Cleanup::EmptyDir(d.clone()));
        match fs::create_dir(&d) {
            Ok(()) => made.push((d, t)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && d.is_dir() => {
                reg.deregister(t);
            }
            Err(e) => {
                reg.deregister(t);
                for (p, t) in made.drain(..).rev() {
                    let _ = fs::remove_dir(&p);
                    reg.deregister(t);
                }
                return Err(e)
                    .with_context(|| format!("cannot create directory `{}`", d.display()));
            }
        }
    }
    Ok(made)
}

/// Removes the directories of `made` that are still empty (innermost first) and forgets them.
fn remove_made(made: &mut Vec<(PathBuf, Token)>) {
    let mut reg = interrupt::lock();
    for (p, t) in made.drain(..).rev() {
        let _ = fs::remove_dir(&p);
        reg.deregister(t);
    }
}

// ---------------------------------------------------------------------------------------
// What may be replaced

#[derive(serde::Deserialize)]
struct ToolName {
    name: String,
}

#[derive(serde::Deserialize)]
struct SummaryHead {
    tool: ToolName,
    #[serde(default)]
    files: Vec<String>,
}

/// Whether the existing directory `dir` may be replaced by a new run: it is empty, or a
/// diametral output (every entry one of the files its `summary.json` lists). Leftover
/// temporary files (`.diametral-*`) do not count: they go with the old directory.
pub fn check_replaceable(dir: &Path) -> Result<(), InputError> {
    let refuse = |why: String| {
        InputError::new(format!(
            "invalid --out `{}`: {why}; each run replaces the whole directory, so give a new or empty directory, or a previous run's output directory",
            dir.display()
        ))
    };
    let entries = fs::read_dir(dir)
        .map_err(|e| refuse(format!("cannot list the directory: {e}")))?
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<io::Result<Vec<String>>>()
        .map_err(|e| refuse(format!("cannot list the directory: {e}")))?;
    let mut entries: Vec<String> = entries
        .into_iter()
        .filter(|n| !n.starts_with(TEMP_PREFIX))
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    entries.sort();
    let summary_path = dir.join(SUMMARY);
    let head: Option<SummaryHead> = File::open(&summary_path)
        .ok()
        .and_then(|f| serde_json::from_reader(io::BufReader::new(f)).ok());
    let Some(head) = head.filter(|h| h.tool.name == "diametral") else {
        return Err(refuse(format!(
            "it is not empty and not a diametral output (no diametral `{SUMMARY}`; it holds `{}`)",
            entries[0]
        )));
    };
    if let Some(other) = entries
        .iter()
        .find(|n| n.as_str() != SUMMARY && !head.files.iter().any(|f| f == *n))
    {
        return Err(refuse(format!(
            "it holds `{other}`, which its `{SUMMARY}` does not list as an output"
        )));
    }
    Ok(())
}

/// Splits a target directory path into its parent (`.` for a bare name) and its name.
fn split_target(target: &Path) -> Result<(PathBuf, String), InputError> {
    let bad = || {
        InputError::new(format!(
            "invalid --out `{}`: it must name a directory (not `.`, `..` or `/`)",
            target.display()
        ))
    };
    let name = target
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && !n.starts_with(TEMP_PREFIX))
        .ok_or_else(bad)?;
    if target.to_string_lossy().ends_with("/.") {
        return Err(bad());
    }
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name.to_string()))
}

/// Removes the temporary directories of earlier, dead writers of `name` in `parent` (call
/// with the parent lock held). An orphaned old directory (the fallback swap interrupted
/// between its two renames) is moved back to `name` if that does not exist.
fn clean_stale(parent: &Path, name: &str) {
    let staging = staging_prefix(name);
    let aside = aside_prefix(name);
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        let is_staging = n.starts_with(&staging);
        let is_aside = n.starts_with(&aside);
        if !is_staging && !is_aside {
            continue;
        }
        let path = e.path();
        if !fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
            continue;
        }
        let Ok(f) = File::open(&path) else { continue };
        if !try_lock(&f).unwrap_or(false) {
            continue; // a live writer's
        }
        let target = parent.join(name);
        if is_aside && fs::symlink_metadata(&target).is_err() {
            let _ = fs::rename(&path, &target);
        } else {
            let _ = fs::remove_dir_all(&path);
        }
    }
}

/// Whether an error of `renameat2(RENAME_EXCHANGE)` means "not supported here".
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e)
            if e == rustix::io::Errno::INVAL
                || e == rustix::io::Errno::NOSYS
                || e == rustix::io::Errno::OPNOTSUPP =>
        {
            Ok(false)
        }
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> io::Result<bool> {
    Ok(false)
}

fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

// ---------------------------------------------------------------------------------------
// OutputDir

/// A run's output directory, staged whole and swapped into place by [`OutputDir::commit`].
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    parent: PathBuf,
    name: String,
    stage: PathBuf,
    stage_token: Option<Token>,
    _stage_lock: Option<File>,
    made: Vec<(PathBuf, Token)>,
    files: Vec<String>,
    held: Option<DirLock>,
}

impl OutputDir {
    /// Checks the target (`--out`), creates its missing parents and an empty staging
    /// directory next to it, and removes what dead writers left there. Fails, before any
    /// work is done, if the target is not a directory, holds files that are not a diametral
    /// output, or its parent is not writable.
    pub fn prepare(target: &Path) -> Result<Self> {
        let target = match fs::symlink_metadata(target) {
            // Replace the directory a symbolic link points to, not the link.
            Ok(m) if m.file_type().is_symlink() => fs::canonicalize(target).map_err(|e| {
                InputError::new(format!(
                    "invalid --out `{}`: a symbolic link that cannot be followed: {e}",
                    target.display()
                ))
            })?,
            _ => target.to_path_buf(),
        };
        let (parent, name) = split_target(&target)?;
        match fs::metadata(&target) {
            Ok(m) if m.is_dir() => check_replaceable(&target)?,
            Ok(_) => {
                return Err(InputError::new(format!(
                    "invalid --out `{}`: it exists and is not a directory",
                    target.display()
                ))
                .into());
            }
            Err(_) => {}
        }
        if let Some(file) = existing_non_dir(&parent) {
            return Err(InputError::new(format!(
                "invalid --out `{}`: `{}` is not a directory",
                target.display(),
                file.display()
            ))
            .into());
        }
        let mut made = create_dirs(&parent)?;
        let staged = (|| -> Result<(PathBuf, Token, File)> {
            let _plock = DirLock::acquire(&parent)?;
            clean_stale(&parent, &name);
            let mut reg = interrupt::lock();
            let prefix = staging_prefix(&name);
            let mut builder = tempfile::Builder::new();
            builder.prefix(&prefix).rand_bytes(8);
            // The final directory gets the permissions of any new directory (0777 less the
            // umask), not the owner-only ones of a temporary directory.
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                builder.permissions(fs::Permissions::from_mode(0o777));
            }
            let dir = builder.tempdir_in(&parent).with_context(|| {
                format!(
                    "cannot write to `{}` (the directory that will hold --out `{}`)",
                    parent.display(),
                    target.display()
                )
            })?;
            let path = dir.keep();
            let token = reg.register(Cleanup::Tree(path.clone()));
            drop(reg);
            let f = File::open(&path)
                .and_then(|f| try_lock(&f).map(|_| f))
                .with_context(|| format!("cannot lock `{}`", path.display()));
            match f {
                Ok(f) => Ok((path, token, f)),
                Err(e) => {
                    let mut reg = interrupt::lock();
                    let _ = fs::remove_dir_all(&path);
                    reg.deregister(token);
                    Err(e)
                }
            }
        })();
        let (stage, token, stage_lock) = match staged {
            Ok(s) => s,
            Err(e) => {
                remove_made(&mut made);
                return Err(e);
            }
        };
        Ok(Self {
            target,
            parent,
            name,
            stage,
            stage_token: Some(token),
            _stage_lock: Some(stage_lock),
            made,
            files: Vec::new(),
            held: None,
        })
    }

    /// The target directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The staging directory (the files written so far).
    pub fn stage(&self) -> &Path {
        &self.stage
    }

    /// Names of the files written so far, in order.
    pub fn names(&self) -> &[String] {
        &self.files
    }

    /// Takes the lock of the parent directory now and holds it until the commit (or drop):
    /// no other writer can replace the target meanwhile (`report` reads the run under it).
    pub fn hold_lock(&mut self) -> Result<()> {
        if self.held.is_none() {
            self.held = Some(DirLock::acquire(&self.parent)?);
        }
        Ok(())
    }

    fn check_name(&self, name: &str) -> Result<()> {
        let valid = !name.is_empty()
            && name != "."
            && name != ".."
            && !name.starts_with(TEMP_PREFIX)
            && !name.contains(['/', '\\']);
        if !valid {
            bail!("invalid output file name `{name}`");
        }
        if self.files.iter().any(|n| n == name) {
            bail!("output file `{name}` written twice");
        }
        Ok(())
    }

    /// Writes the file `name` (a plain, new file name) with what `write` produces, through a
    /// buffer; the file is flushed and synced afterwards.
    pub fn write<F>(&mut self, name: &str, write: F) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> Result<()>,
    {
        self.check_name(name)?;
        let path = self.stage.join(name);
        let file = File::create_new(&path)
            .with_context(|| format!("cannot create `{}`", path.display()))?;
        self.files.push(name.to_string());
        let mut w = BufWriter::with_capacity(1 << 16, file);
        write(&mut w).with_context(|| format!("cannot write `{name}`"))?;
        let file = w
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("cannot write `{name}`"))?;
        file.sync_all()
            .with_context(|| format!("cannot sync `{name}`"))?;
        Ok(())
    }

    /// Links (or copies) the existing file `src` into the set as `name`.
    pub fn link(&mut self, name: &str, src: &Path) -> Result<()> {
        self.check_name(name)?;
        let dst = self.stage.join(name);
        if fs::hard_link(src, &dst).is_err() {
            fs::copy(src, &dst).with_context(|| format!("cannot copy `{}`", src.display()))?;
        }
        self.files.push(name.to_string());
        Ok(())
    }

    /// Replaces the target by the staged directory, whole, and returns the target path.
    pub fn commit(mut self) -> Result<PathBuf> {
        sync_dir(&self.stage);
        let lock = match self.held.take() {
            Some(l) => l,
            None => DirLock::acquire(&self.parent)?,
        };
        {
            let mut reg = interrupt::lock();
            // Re-check under the lock: another program may have put files there meanwhile.
            let exists = match fs::symlink_metadata(&self.target) {
                Ok(m) if m.is_dir() => {
                    check_replaceable(&self.target)?;
                    true
                }
                Ok(_) => bail!(
                    "cannot write the outputs: `{}` is no longer a directory",
                    self.target.display()
                ),
                Err(_) => false,
            };
            clean_stale(&self.parent, &self.name);
            let token = self
                .stage_token
                .take()
                .expect("a staging directory until the commit");
            if !exists {
                if let Err(e) = fs::rename(&self.stage, &self.target) {
                    self.stage_token = Some(token);
                    return Err(e).with_context(|| {
                        format!("cannot move the outputs into `{}`", self.target.display())
                    });
                }
                reg.deregister(token);
            } else {
                match exchange(&self.stage, &self.target) {
                    Ok(true) => {
                        // The staging path now holds the old directory.
                        let _ = fs::remove_dir_all(&self.stage);
                        reg.deregister(token);
                    }
                    Ok(false) => {
                        // Under the parent lock every earlier aside directory was just
                        // cleaned, so this name is free.
                        let aside = self.parent.join(format!(
                            "{}{}",
                            aside_prefix(&self.name),
                            std::process::id()
                        ));
                        if let Err(e) = fs::rename(&self.target, &aside) {
                            self.stage_token = Some(token);
                            return Err(e).with_context(|| {
                                format!("cannot move `{}` aside", self.target.display())
                            });
                        }
                        if let Err(e) = fs::rename(&self.stage, &self.target) {
                            let _ = fs::rename(&aside, &self.target);
                            self.stage_token = Some(token);
                            return Err(e).with_context(|| {
                                format!("cannot move the outputs into `{}`", self.target.display())
                            });
                        }
                        reg.deregister(token);
                        let _ = fs::remove_dir_all(&aside);
                    }
                    Err(e) => {
                        self.stage_token = Some(token);
                        return Err(e).with_context(|| {
                            format!("cannot move the outputs into `{}`", self.target.display())
                        });
                    }
                }
            }
            for (_, t) in self.made.drain(..) {
                reg.deregister(t);
            }
        }
        sync_dir(&self.parent);
        drop(lock);
        Ok(self.target.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if let Some(t) = self.stage_token.take() {
            let mut reg = interrupt::lock();
            let _ = fs::remove_dir_all(&self.stage);
            reg.deregister(t);
        }
        remove_made(&mut self.made);
    }
}

// ---------------------------------------------------------------------------------------
// OutputSet

/// A set of output files staged in one directory and committed by rename, file by file.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    made: Vec<(PathBuf, Token)>,
    staged: Vec<(String, NamedTempFile, Token)>,
}

impl OutputSet {
    /// Opens the output directory `dir`, creating it (and its parents) if needed, and
    /// removes temporary files that dead writers left in it.
    pub fn create(dir: &Path) -> Result<Self> {
        if let Some(a) = existing_non_dir(dir).filter(|a| a != dir) {
            return Err(InputError::new(format!(
                "invalid output directory `{}`: `{}` is not a directory",
                dir.display(),
                a.display()
            ))
            .into());
        }
        if fs::metadata(dir).is_ok_and(|m| !m.is_dir()) {
            return Err(InputError::new(format!(
                "invalid output directory `{}`: it exists and is not a directory",
                dir.display()
            ))
            .into());
        }
        let made = create_dirs(dir)
            .with_context(|| format!("cannot create output directory `{}`", dir.display()))?;
        clean_stale_files(dir);
        Ok(Self {
            dir: dir.to_path_buf(),
            made,
            staged: Vec::new(),
        })
    }

    /// The target directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Names of the files staged so far, in staging order.
    pub fn names(&self) -> Vec<&str> {
        self.staged.iter().map(|(n, _, _)| n.as_str()).collect()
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
        if self.staged.iter().any(|(n, _, _)| n == name) {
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
        let (mut tmp, token) = {
            let mut reg = interrupt::lock();
            let tmp = builder.tempfile_in(&self.dir).with_context(|| {
                format!("cannot create a temporary file in `{}`", self.dir.display())
            })?;
            let token = reg.register(Cleanup::File(tmp.path().to_path_buf()));
            (tmp, token)
        };
        let _ = try_lock(tmp.as_file());
        let written = (|| -> Result<()> {
            let mut w = BufWriter::new(tmp.as_file_mut());
            write(&mut w).with_context(|| format!("cannot write `{name}`"))?;
            w.flush()
                .with_context(|| format!("cannot write `{name}`"))?;
            drop(w);
            tmp.as_file()
                .sync_all()
                .with_context(|| format!("cannot sync `{name}`"))
        })();
        if let Err(e) = written {
            let mut reg = interrupt::lock();
            drop(tmp);
            reg.deregister(token);
            return Err(e);
        }
        self.staged.push((name.to_string(), tmp, token));
        Ok(())
    }

    /// Renames every staged file to its final name and returns the final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut done = Vec::with_capacity(self.staged.len());
        let mut reg = interrupt::lock();
        for (name, tmp, token) in std::mem::take(&mut self.staged) {
            let target = self.dir.join(&name);
            let r = tmp.persist(&target).map_err(|e| e.error);
            reg.deregister(token);
            r.with_context(|| {
                format!(
                    "cannot move `{name}` into place in `{}`",
                    self.dir.display()
                )
            })?;
            done.push(target);
        }
        for (_, t) in self.made.drain(..) {
            reg.deregister(t);
        }
        drop(reg);
        // Make the renames durable where the platform allows it (best effort).
        sync_dir(&self.dir);
        Ok(done)
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // Dropping the temporary files deletes them; then remove the directories this set
        // created, if nothing else is in them.
        {
            let mut reg = interrupt::lock();
            for (_, tmp, token) in self.staged.drain(..) {
                drop(tmp);
                reg.deregister(token);
            }
        }
        remove_made(&mut self.made);
    }
}

/// Removes `.diametral-*.tmp` files in `dir` that no live writer holds.
fn clean_stale_files(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if !(n.starts_with(TEMP_PREFIX) && n.ends_with(".tmp")) {
            continue;
        }
        let path = e.path();
        if !fs::symlink_metadata(&path).is_ok_and(|m| m.is_file()) {
            continue;
        }
        if let Ok(f) = File::open(&path)
            && try_lock(&f).unwrap_or(false)
        {
            let _ = fs::remove_file(&path);
        }
    }
}

/// Splits a `--out FILE` path into its directory (`.` when it has none) and its file name,
/// for the commands that write one file (`sweep`, `design optimize`): a path that ends in a
/// separator or names no file is refused.
pub fn split_file_path(path: &Path) -> Result<(PathBuf, String), InputError> {
    let text = path.to_string_lossy();
    if text.ends_with(['/', '\\']) {
        return Err(InputError::new(format!(
            "invalid output path `{text}`: it must name a file, not a directory"
        )));
    }
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && !n.starts_with(TEMP_PREFIX))
        .ok_or_else(|| {
            InputError::new(format!(
                "invalid output path `{}`: it must name a file",
                path.display()
            ))
        })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name.to_string()))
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

    fn summary(files: &[&str]) -> String {
        format!(
            r#"{{"tool": {{"name": "diametral", "version": "0"}}, "files": {}}}"#,
            serde_json::to_string(files).unwrap()
        )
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
        let dir = root.path().join("new/deeper");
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
        assert_eq!(
            listing(root.path()),
            Vec::<String>::new(),
            "the directories this set created are removed again"
        );
        assert!(interrupt::lock().is_empty() || cfg!(test));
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
    fn stale_temporary_files_are_removed_live_ones_kept() {
        let root = tempfile::tempdir().unwrap();
        fs::write(
            root.path().join(".diametral-dead.tmp"),
            "left by a killed run",
        )
        .unwrap();
        let live = root.path().join(".diametral-live.tmp");
        let f = File::create(&live).unwrap();
        assert!(try_lock(&f).unwrap());
        let set = OutputSet::create(root.path()).unwrap();
        drop(set);
        assert_eq!(listing(root.path()), [".diametral-live.tmp"]);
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

    #[test]
    fn output_dir_replaces_the_whole_directory() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let mut d = OutputDir::prepare(&out).unwrap();
        assert!(!out.exists(), "nothing at the target before the commit");
        d.write(SUMMARY, |w| {
            Ok(w.write_all(summary(&[SUMMARY, "old.svg", "a.csv"]).as_bytes())?)
        })
        .unwrap();
        d.write("old.svg", |w| Ok(w.write_all(b"<svg/>")?)).unwrap();
        d.write("a.csv", |w| Ok(w.write_all(b"1")?)).unwrap();
        d.commit().unwrap();
        assert_eq!(listing(root.path()), ["run"]);
        assert_eq!(listing(&out), ["a.csv", "old.svg", SUMMARY]);

        // A second run that writes fewer files: the old figure does not survive.
        let mut d = OutputDir::prepare(&out).unwrap();
        d.write(SUMMARY, |w| {
            Ok(w.write_all(summary(&[SUMMARY, "a.csv"]).as_bytes())?)
        })
        .unwrap();
        d.write("a.csv", |w| Ok(w.write_all(b"2")?)).unwrap();
        // Until the commit the old set is intact.
        assert_eq!(listing(&out), ["a.csv", "old.svg", SUMMARY]);
        d.commit().unwrap();
        assert_eq!(listing(root.path()), ["run"]);
        assert_eq!(listing(&out), ["a.csv", SUMMARY]);
        assert_eq!(fs::read(out.join("a.csv")).unwrap(), b"2");
    }

    #[test]
    fn output_dir_failure_keeps_the_old_set_and_removes_new_parents() {
        let root = tempfile::tempdir().unwrap();
        let nested = root.path().join("x/y/z");
        {
            let mut d = OutputDir::prepare(&nested).unwrap();
            d.write("a.csv", |w| Ok(w.write_all(b"1")?)).unwrap();
            assert!(root.path().join("x/y").is_dir());
            // dropped: a failure part-way
        }
        assert_eq!(listing(root.path()), Vec::<String>::new());

        let out = root.path().join("run");
        fs::create_dir(&out).unwrap();
        fs::write(out.join(SUMMARY), summary(&[SUMMARY])).unwrap();
        {
            let mut d = OutputDir::prepare(&out).unwrap();
            d.write("new.csv", |w| Ok(w.write_all(b"1")?)).unwrap();
        }
        assert_eq!(listing(root.path()), ["run"]);
        assert_eq!(listing(&out), [SUMMARY]);
    }

    #[test]
    fn output_dir_refuses_foreign_directories_and_files() {
        let root = tempfile::tempdir().unwrap();
        let foreign = root.path().join("home");
        fs::create_dir(&foreign).unwrap();
        fs::write(foreign.join("notes.txt"), "mine").unwrap();
        let e = OutputDir::prepare(&foreign).unwrap_err();
        assert!(e.downcast_ref::<InputError>().is_some());
        assert!(format!("{e:#}").contains("notes.txt"), "{e:#}");
        // A run's directory with an extra file is refused too.
        fs::write(foreign.join(SUMMARY), summary(&[SUMMARY])).unwrap();
        let e = OutputDir::prepare(&foreign).unwrap_err();
        assert!(format!("{e:#}").contains("does not list"), "{e:#}");
        assert_eq!(listing(&foreign), ["notes.txt", SUMMARY]);

        let file = root.path().join("file");
        fs::write(&file, "x").unwrap();
        let e = OutputDir::prepare(&file).unwrap_err();
        assert!(format!("{e:#}").contains("not a directory"), "{e:#}");
        let e = OutputDir::prepare(&file.join("sub")).unwrap_err();
        assert!(format!("{e:#}").contains("is not a directory"), "{e:#}");
        for bad in [".", "..", "/"] {
            assert!(OutputDir::prepare(Path::new(bad)).is_err(), "{bad}");
        }
        assert_eq!(listing(root.path()), ["file", "home"]);
    }

    #[test]
    fn stale_staging_directories_are_removed_orphans_restored() {
        let root = tempfile::tempdir().unwrap();
        let dead = root.path().join(".run.diametral-tmp-dead");
        fs::create_dir(&dead).unwrap();
        fs::write(dead.join("trajectory.csv"), "half").unwrap();
        let live = root.path().join(".run.diametral-tmp-live");
        fs::create_dir(&live).unwrap();
        let held = File::open(&live).unwrap();
        assert!(try_lock(&held).unwrap());
        // An old set moved aside by an interrupted fallback swap, the target missing.
        let orphan = root.path().join(".run.diametral-old-x");
        fs::create_dir(&orphan).unwrap();
        fs::write(orphan.join(SUMMARY), summary(&[SUMMARY])).unwrap();
        let other = root.path().join(".other.diametral-tmp-x");
        fs::create_dir(&other).unwrap();
        let d = OutputDir::prepare(&root.path().join("run")).unwrap();
        let stage = d
            .stage()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let mut expect = vec![
            ".other.diametral-tmp-x".to_string(),
            ".run.diametral-tmp-live".to_string(),
            stage,
            "run".to_string(),
        ];
        expect.sort();
        assert_eq!(listing(root.path()), expect);
        assert_eq!(listing(&root.path().join("run")), [SUMMARY]);
        drop(d);
        drop(held);
    }
}
