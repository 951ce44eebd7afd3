//! The `cobot` command line: a thin shell over the library.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // Like other Unix tools, end quietly when the reader of our output goes
    // away (`cobot solve X | head`) instead of panicking on a closed pipe.
    #[cfg(unix)]
    // SAFETY: setting a signal disposition at start-up, before any thread.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let args = cli::parse_args();
    let result = cli::run(args);
    cli::flush_output();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cobot: {e}");
            ExitCode::from(e.status())
        }
    }
}
