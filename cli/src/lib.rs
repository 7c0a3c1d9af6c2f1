//! The command line's building blocks beside the binary: the benchmark's reports and plots
//! (`bench`), the shading gallery (`gallery`). They sit outside the `vkshade` library so that a
//! crate that renders with vkshade compiles none of plotters, clap or anyhow.

pub mod bench;
pub mod gallery;
