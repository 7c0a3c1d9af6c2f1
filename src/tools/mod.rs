//! The tools layer: what the command line offers beyond one render, built on the renderer and
//! the CPU layer: the benchmark's measuring (its reports, plots and the gallery are
//! vkshade-cli's), the `--max-error` choice, and the fuzzing entry points. Imports `gpu`,
//! `cpu`, `model` and `error`; nothing below imports it.
//!
//! These are the command line's building blocks, public for its binary and the tests, not a
//! stable library API: they are left out of the documentation (the crate root marks the
//! module `doc(hidden)`).

pub mod bench;
#[doc(hidden)]
pub mod fuzzing;
pub mod pick;
pub mod session;
