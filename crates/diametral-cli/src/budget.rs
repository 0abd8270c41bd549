//! The output budget of `simulate`: the size of a run, known before it runs.
//!
//! The library counts the samples a run would produce ([`diametral::budget::estimate`],
//! from the cycles' timing alone); this module turns the count into the bytes of the CSV
//! files and the memory of the run, refuses a run above `--max-samples` (exit 2, with the
//! estimate and what raises the limit) and announces a large one on stderr.

use diametral::budget::RunEstimate;

use crate::console::num;
use crate::error::InputError;

/// Default of `--max-samples`: at most this many samples (rows of each CSV file).
pub const DEFAULT_MAX_SAMPLES: u64 = 1_000_000;

/// Runs with more samples than this are announced on stderr before they start.
pub const ANNOUNCE_SAMPLES: u64 = 100_000;

/// Average bytes of one `trajectory.csv` row (20 full-precision columns; measured 309).
const TRAJECTORY_ROW: u64 = 320;

/// Average bytes per column of `legs.csv` (3 + 2N columns; measured 10.5 for N = 4).
const LEGS_COLUMN: u64 = 11;

/// Average bytes per column of `forces.csv` (14 + 4N columns; measured 8.9 for N = 4).
const FORCES_COLUMN: u64 = 10;

/// Memory of the run per sample while it is held whole (samples, leg tables, force series,
/// the CSV texts and the report's parsed columns; measured 2.1 KB for N = 4).
const MEMORY_PER_SAMPLE: u64 = 2_200;

/// Memory of a run besides its samples (the program, config, report) [bytes].
const MEMORY_BASE: u64 = 40_000_000;

/// The size of one `simulate` run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// The library's count.
    pub estimate: RunEstimate,
    /// Legs N.
    pub legs: u32,
    /// Cycles requested.
    pub cycles: u32,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
}

impl Budget {
    /// Bytes of `trajectory.csv`, `legs.csv` and `forces.csv` together (an estimate).
    pub fn csv_bytes(&self) -> u64 {
        let n = u64::from(self.legs);
        let per_row = TRAJECTORY_ROW + LEGS_COLUMN * (3 + 2 * n) + FORCES_COLUMN * (14 + 4 * n);
        self.estimate.samples.saturating_mul(per_row)
    }

    /// Peak memory of the run (an estimate).
    pub fn memory_bytes(&self) -> u64 {
        MEMORY_BASE.saturating_add(self.estimate.samples.saturating_mul(MEMORY_PER_SAMPLE))
    }

    /// One line: samples, time, bytes, memory.
    pub fn describe(&self) -> String {
        format!(
            "about {} samples ({} s of motion in {} cycles at simulation.sample_rate_hz = {} Hz): about {} in trajectory.csv, legs.csv and forces.csv and {} of memory",
            self.estimate.samples,
            num(self.estimate.duration_s),
            self.cycles,
            num(self.sample_rate_hz),
            bytes(self.csv_bytes()),
            bytes(self.memory_bytes()),
        )
    }

    /// Refuses the run if it has more samples than `max`.
    pub fn check(&self, max: u64) -> Result<(), InputError> {
        if self.estimate.samples > max {
            return Err(InputError::new(format!(
                "the run is too large: {}; the limit is --max-samples {max} (raise it, or lower simulation.sample_rate_hz or the cycles)",
                self.describe()
            )));
        }
        Ok(())
    }

    /// Whether to announce the run on stderr before it starts.
    pub fn is_large(&self) -> bool {
        self.estimate.samples > ANNOUNCE_SAMPLES
    }
}

/// `n` bytes as `12.3 MB` (decimal units).
pub fn bytes(n: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = n as f64;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else {
        format!("{x:.1} {}", units[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn budget(samples: u64) -> Budget {
        Budget {
            estimate: RunEstimate {
                samples,
                modes: 6,
                duration_s: 1.5,
                started: true,
            },
            legs: 4,
            cycles: 3,
            sample_rate_hz: 1000.0,
        }
    }

    #[test]
    fn byte_texts() {
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes(1_500), "1.5 kB");
        assert_eq!(bytes(2_100_000_000), "2.1 GB");
        assert_eq!(bytes(u64::MAX), "18.4 EB");
    }

    #[test]
    fn refusal_names_the_estimate_and_the_flag() {
        let b = budget(2_000_000);
        let e = b.check(1_000_000).unwrap_err().to_string();
        assert!(e.contains("about 2000000 samples"), "{e}");
        assert!(e.contains("--max-samples 1000000"), "{e}");
        assert!(e.contains("simulation.sample_rate_hz"), "{e}");
        assert!(b.check(2_000_000).is_ok());
        // Bytes per row as measured for N = 4 (309 + 115 + 266 = 690), within 25%.
        let per_row = b.csv_bytes() as f64 / 2e6;
        assert!((per_row / 690.0 - 1.0).abs() < 0.25, "{per_row}");
        assert!(budget(ANNOUNCE_SAMPLES + 1).is_large());
        assert!(!budget(ANNOUNCE_SAMPLES).is_large());
    }
}
