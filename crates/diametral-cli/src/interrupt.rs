//! What an interrupted run leaves behind: nothing of its own.
//!
//! Every temporary path an output writer creates (a staging directory, a staged file, a
//! parent directory it had to create) is registered here *before* it is created, in the
//! same critical section. [`install`] starts a thread that waits for SIGINT, SIGTERM and
//! SIGHUP; on the first one it takes the registry lock (so it never runs in the middle of a
//! commit), removes every registered path (newest first: files and staging trees, then the
//! parents this run created, if empty), and exits with 128 + the signal number (130 for
//! SIGINT, 143 for SIGTERM).
//!
//! A commit (the renames that publish a run's outputs) holds the same lock, so a signal
//! either arrives before it (the old outputs stay, the new ones are removed) or after it
//! (the new outputs stay). SIGKILL and power loss cannot be caught: their leftovers carry
//! names that the next run into the same place recognises and removes (see
//! [`crate::output`]).

use std::fs;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// What to remove when the run is interrupted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cleanup {
    /// A staging directory and everything in it.
    Tree(PathBuf),
    /// A staged file.
    File(PathBuf),
    /// A directory this run created, removed only if it is empty.
    EmptyDir(PathBuf),
}

impl Cleanup {
    /// Removes the path (errors ignored: the path may be gone already).
    pub fn run(&self) {
        match self {
            Cleanup::Tree(p) => {
                let _ = fs::remove_dir_all(p);
            }
            Cleanup::File(p) => {
                let _ = fs::remove_file(p);
            }
            Cleanup::EmptyDir(p) => {
                let _ = fs::remove_dir(p);
            }
        }
    }
}

/// A registration, returned by [`Registry::register`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Token(u64);

/// The registered paths of this process.
#[derive(Debug, Default)]
pub struct Registry {
    next: u64,
    items: Vec<(u64, Cleanup)>,
}

impl Registry {
    /// Registers `c`; call before the path is created.
    pub fn register(&mut self, c: Cleanup) -> Token {
        self.next += 1;
        self.items.push((self.next, c));
        Token(self.next)
    }

    /// Forgets a registration (the path was published or removed).
    pub fn deregister(&mut self, t: Token) {
        self.items.retain(|(id, _)| *id != t.0);
    }

    /// Number of registered paths.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether nothing is registered.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Removes every registered path, newest first, and forgets them.
    pub fn clean_all(&mut self) {
        while let Some((_, c)) = self.items.pop() {
            c.run();
        }
    }
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    items: Vec::new(),
});

/// Locks the registry. Hold the guard over any file-system change that must not be split
/// by a signal (creating a registered path, a commit's renames).
pub fn lock() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|p| p.into_inner())
}

/// Exit code of a run ended by signal `sig`: 128 + its number.
pub fn exit_code_for(sig: i32) -> u8 {
    u8::try_from(128 + sig).unwrap_or(255)
}

/// Starts the signal thread (once per process; the binary calls it, library tests do not).
#[cfg(unix)]
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("diametral-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let mut reg = lock();
                reg.clean_all();
                // Leave the terminal on a fresh line after a progress bar.
                eprintln!(
                    "\nerror: interrupted by signal {sig}; no new outputs were written (temporary files removed)"
                );
                std::process::exit(i32::from(exit_code_for(sig)));
            }
        })?;
    Ok(())
}

/// Starts the signal thread (no-op where Unix signals do not exist).
#[cfg(not(unix))]
pub fn install() -> std::io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clean_all_removes_newest_first_and_keeps_nonempty_dirs() {
        let root = tempfile::tempdir().unwrap();
        let made = root.path().join("made");
        let tree = made.join("stage");
        let file = root.path().join("f.tmp");
        let mut reg = Registry::default();
        reg.register(Cleanup::EmptyDir(made.clone()));
        let t = reg.register(Cleanup::Tree(tree.clone()));
        reg.register(Cleanup::File(file.clone()));
        fs::create_dir_all(tree.join("deep")).unwrap();
        fs::write(tree.join("deep/x"), "x").unwrap();
        fs::write(&file, "y").unwrap();
        assert_eq!(reg.len(), 3);
        reg.clean_all();
        assert!(reg.is_empty());
        assert!(
            !made.exists(),
            "tree removed before its (then empty) parent"
        );
        assert!(!file.exists());

        // A created directory that something else filled is kept.
        let mut reg = Registry::default();
        reg.register(Cleanup::EmptyDir(made.clone()));
        fs::create_dir_all(&made).unwrap();
        fs::write(made.join("other"), "z").unwrap();
        reg.clean_all();
        assert!(made.join("other").exists());

        // Deregistered paths are not touched.
        let mut reg = Registry::default();
        let keep = root.path().join("keep");
        fs::write(&keep, "k").unwrap();
        let tk = reg.register(Cleanup::File(keep.clone()));
        reg.deregister(tk);
        reg.deregister(t);
        reg.clean_all();
        assert!(keep.exists());
    }

    #[test]
    fn signal_exit_codes() {
        assert_eq!(exit_code_for(2), 130);
        assert_eq!(exit_code_for(15), 143);
    }
}
