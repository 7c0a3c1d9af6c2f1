//! The command line's own modules: its arguments and what each subcommand prints. Part of
//! the binary, not of the library; it calls the library's `tools`, `gpu`, `cpu` and `model`.

pub mod args;
pub mod batch;
pub mod commands;
pub mod drivers;
pub mod jobs;
pub mod progress;
