//! `diametral-cli`: the `diametral` command-line tool, a thin front end of the `diametral`
//! library. It parses a config (TOML file or built-in preset), calls the library, and writes
//! the results atomically:
//!
//! * `diametral simulate [CONFIG|--preset NAME] [--cycles K] [--forces MODEL] [--out DIR]`
//! * `diametral report DIR`
//! * `diametral compare RUN_DIR RUN_DIR... [--out FILE.html]`
//! * `diametral check CONFIG|--preset NAME`
//! * `diametral presets`
//! * `diametral show-config CONFIG|--preset NAME`
//! * `diametral design scheme1|scheme2 [--legs N] [--json]`
//! * `diametral design limits CONFIG|--preset NAME [--scan LO:HI] [--json]`
//! * `diametral design periodic CONFIG|--preset NAME [--apex-margin X] [--json]`
//! * `diametral design optimize CONFIG|--preset NAME [--objective NAME] [--knots K]
//!   [--free KEY=LO:HI]... [--margin CHECK=VALUE]... [--periodic] [--out FILE.toml]
//!   [--pareto[=A,B]] [--json]`
//! * `diametral sweep CONFIG|--preset NAME --vary KEY=START:STOP:STEP... [--out FILE.csv]
//!   [--heatmap METRIC [--heatmap-out FILE.svg]] [--json]`
//! * `diametral export mjcf CONFIG|--preset NAME --out DIR [--rate HZ] [--cycles K]`
//!
//! Exit codes: 0 success, 1 failure while writing outputs, 2 invalid input, 128 + N when
//! ended by signal N (130 for SIGINT, 143 for SIGTERM; temporary outputs removed).
//! The config format is documented in `docs/config.md`, the outputs in `docs/output.md`.
#![warn(missing_docs)]

pub mod budget;
pub mod cli;
pub mod commands;
pub mod compare;
pub mod config;
pub mod console;
pub mod decimal;
pub mod design;
pub mod error;
pub mod export;
pub mod heatmap;
pub mod interrupt;
pub mod optimize;
pub mod output;
pub mod presets;
pub mod progress;
pub mod report;
pub mod schema;
pub mod show;
pub mod summary;
pub mod sweep;
pub mod tables;
pub mod workers;

use std::io::Write;

use clap::Parser;

use crate::error::{EXIT_FAILURE, EXIT_OK, InputError, exit_code};

/// Parses the process arguments, runs the command, prints its output or one error line,
/// and returns the exit code.
pub fn main_exit_code() -> u8 {
    let cli = cli::Cli::parse();
    // SIGINT/SIGTERM/SIGHUP remove this run's temporary outputs, then exit 128 + signal.
    if let Err(e) = interrupt::install() {
        eprintln!("warning: cannot install the signal handler: {e}");
    }
    match commands::run(&cli.command) {
        Ok(text) => {
            let mut stdout = std::io::stdout().lock();
            match stdout
                .write_all(text.as_bytes())
                .and_then(|()| stdout.flush())
            {
                Ok(()) => EXIT_OK,
                // A closed pipe (e.g. `| head`) is not an error of ours.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => EXIT_OK,
                Err(e) => {
                    eprintln!("error: cannot write to stdout: {e}");
                    EXIT_FAILURE
                }
            }
        }
        Err(err) => {
            match err.downcast_ref::<InputError>() {
                Some(input) => eprintln!("error: {input}"),
                None => eprintln!("error: {err:#}"),
            }
            exit_code(&err)
        }
    }
}
