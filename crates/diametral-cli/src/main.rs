//! The `diametral` executable; everything lives in the `diametral_cli` library.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(diametral_cli::main_exit_code())
}
