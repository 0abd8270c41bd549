//! The number of worker threads of the parallel commands (`sweep`, `design limits`,
//! `design optimize`): one rule, one message.

use anyhow::Context;

use crate::error::InputError;

/// Most worker threads, per core of the machine (`--threads` above this is refused).
pub const THREADS_PER_CORE: usize = 4;

/// The number of worker threads: `--threads N` (1 ..= [`THREADS_PER_CORE`] x the cores) or
/// one per core.
pub fn threads(arg: Option<usize>) -> Result<usize, InputError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = THREADS_PER_CORE * cores;
    match arg {
        None => Ok(rayon::current_num_threads().min(max)),
        Some(n) if (1..=max).contains(&n) => Ok(n),
        Some(n) => Err(InputError::new(format!(
            "invalid --threads: {n}: must be an integer in 1..={max} (at most {THREADS_PER_CORE} per core; this machine has {cores} cores)"
        ))),
    }
}

/// A pool of `threads` workers for one parallel command.
pub fn pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")
}
