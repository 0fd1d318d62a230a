//! `pitchroll`: see `pitchroll --help`.

fn main() -> std::process::ExitCode {
    pitchroll::cli::main()
}
