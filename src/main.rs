//! The `mdl` command. All logic lives in the library; this only parses the
//! command line (see `mdl::cli`).

fn main() {
    // Rust ignores SIGPIPE, so printing to a reader that has gone away
    // (`mdl solve … | head`) panics in `println!`. Restored, the command ends
    // quietly there, as other command-line tools do.
    #[cfg(target_os = "linux")]
    // SAFETY: setting a signal's disposition to its default before any other
    // thread exists touches no Rust state.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(mdl::cli::main());
}
