//! The command line's own modules: its arguments and what each subcommand prints. Part of
//! the binary, not of the library; it calls the library's `tools`, `gpu`, `cpu` and `model`.

pub mod args;
pub mod batch;
pub mod commands;
pub mod drivers;
pub mod gate;
pub mod jobs;
pub mod progress;
pub mod records;

/// A mistake in the command itself (flags that do not fit together, an output pattern that
/// does not fit `--frames`): said once, with exit status 2 like clap's own usage errors.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}
