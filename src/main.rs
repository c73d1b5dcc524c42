//! The `spacearm` command line.

fn main() -> std::process::ExitCode {
    restore_default_sigpipe();
    spacearm::cli::run()
}

/// A closed pipe (`spacearm codegen .. | head`) ends the process quietly, as
/// for other Unix tools, instead of a panic in `println!`: Rust ignores
/// SIGPIPE by default.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a
    // valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
