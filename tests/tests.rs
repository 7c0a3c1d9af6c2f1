//! The integration tests: renders on lavapipe (or any Vulkan device) under the validation
//! layer, compared with an independent f64 evaluation of the contract, and the command line.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail by panicking")]

mod common;

mod accuracy;
mod batch;
mod budget;
mod cli;
mod culling;
mod dependent;
mod examples;
mod external;
mod faults;
mod flight;
mod gallery;
mod hard_cases;
mod layers;
mod lecture;
mod materials;
mod obj_text;
mod outputs;
mod properties;
mod render;
mod robustness;
mod shadows;
mod soak;
mod update;
mod validation;
