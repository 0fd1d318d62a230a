//! `pitchroll`: see `pitchroll --help`.

fn main() -> std::process::ExitCode {
    pitchroll::command_line()
}
