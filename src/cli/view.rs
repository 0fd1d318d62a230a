//! `pitchroll view`: a recording shown in a viewer — Rerun's native viewer when one is
//! installed, or, with `--web`, the web viewer this binary hosts for any browser.

use super::execute::Execute;
use super::{announce_web, Failure, STOP};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

/// Show a recording: in Rerun's native viewer (the `rerun` command, when installed), or with
/// --web in any browser, served by this process on 127.0.0.1 until Ctrl-C.
#[derive(Debug, Args)]
pub(crate) struct ViewCommand {
    /// The `.rrd` file to show.
    file: PathBuf,
    /// Serve it to browsers: Rerun's web viewer and the recording's stream, on 127.0.0.1.
    #[arg(long)]
    web: bool,
    /// Port of the web viewer's page (0: any free port, printed).
    #[arg(long, default_value_t = 9090, requires = "web")]
    web_port: u16,
    /// Port of the recording's stream, which the page opens (0: any free port).
    #[arg(long, default_value_t = 9876, requires = "web")]
    serve_port: u16,
    /// The address the servers listen on (see `run --help`): 127.0.0.1 unless told.
    #[arg(
        long,
        value_name = "ADDRESS",
        default_value = "127.0.0.1",
        requires = "web"
    )]
    bind: std::net::IpAddr,
}

impl Execute for ViewCommand {
    fn execute(&self) -> Result<ExitCode, Failure> {
        if !self.web {
            return native(&self.file);
        }
        let served = crate::recording::serve_file(
            &self.file,
            &super::options::listen(self.bind),
            self.serve_port,
            Some(self.web_port),
        )?;
        if let Some(web) = &served.web {
            announce_web(web);
        }
        eprintln!(
            "serving {} ({} messages) on {} — press Ctrl-C to stop",
            self.file.display(),
            served.messages,
            served.url
        );
        while !STOP.load(Ordering::SeqCst) {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// The recording in the native viewer: `$RERUN_CLI` or `rerun` on the PATH, waited for.
fn native(file: &std::path::Path) -> Result<ExitCode, Failure> {
    if !file.is_file() {
        return Err(Failure::refused(format!(
            "cannot read the recording {}: no such file",
            file.display()
        )));
    }
    let program = std::env::var_os("RERUN_CLI")
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "rerun".into());
    match std::process::Command::new(&program).arg(file).status() {
        Ok(status) if status.success() => Ok(ExitCode::SUCCESS),
        Ok(status) => Err(Failure::failed(&std::io::Error::other(format!(
            "the viewer {} ended with {status}",
            program.to_string_lossy()
        )))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(Failure::refused(format!(
            "no Rerun viewer here (`{}` is not on the PATH): install one with `pip install \
             rerun-sdk==0.36.3`, or watch it in a browser with `pitchroll view {} --web`",
            program.to_string_lossy(),
            file.display()
        ))),
        Err(e) => Err(Failure::failed(&e)),
    }
}
