//! Nothing to call: depending on this crate (as vkshade's build script does, through
//! `use vkshade_glslang_link as _;`) links glslang's static libraries into the binary that
//! depends on it. See `build.rs`.
#![no_std]
