//! The integration tests: renders on lavapipe (or any Vulkan device) under the validation
//! layer, compared with an independent f64 evaluation of the contract, and the command line.
//! One test binary (it belongs to `cli/`, vkshade-cli, beside the binary it runs); a module
//! per topic, one line each below. Helpers and shared scenes are in `common/`.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail by panicking")]

mod common;

// The images against the f64 reference.
mod accuracy; // Phong converges with tessellation, beats Gouraud, flat is worst
mod colors; // vertex colours multiply k_a and k_d in every variant, beside meshes without
mod hard_cases; // every case of docs/numerics.md stays finite and within its tolerance
mod lecture; // the lecture's choices: normal weighting, -0.0, outward winding
mod materials; // OBJ materials (mtllib, usemtl) against the reference per material
mod normal_maps; // normal maps: a uniform tilt lights as the tilted normal does, bumps match the reference
mod outputs; // depth against an f64 ray cast, alpha where nothing covers a pixel
mod pipeline_choice; // the pipeline built ahead is the one used; terms by vertex keep the bits
mod properties; // random scenes render finite and match the reference
mod render; // every variant, light kind, interpolation, two-sided, transforms, MSAA, OBJ
mod same_image; // what a frame leaves out (uber, culling of clusters, depth...) keeps the bits
mod shadows; // shadow maps against exact hard shadows, and no cost without shadows
mod textures; // texture maps: texels reproduced in every variant, filters against the reference, bad files

// The library as an engine uses it.
mod built_mesh; // meshes built in code as objects: shape-equal images, shared uploads
mod code_built; // a scene built in code gets the scene file's error, key and words
mod compiles; // a new feature key drawn with the uber pipeline while its own compiles; prepare_ahead_all
mod culling; // light culling per object: the same image, fewer lights looped over
mod dependent; // a crate naming vkshade by path builds and renders the same pixels
mod examples; // examples/ run: headless writes its PNG, engine_loop runs, window presents under Xvfb
mod external; // the engine's own instance, device and image (from_external, render_to_image)
mod flight; // frames in flight give, in order, the images of a synchronous loop; foreign handles refused; a lost device
mod reshape; // update takes objects added, removed, reshaped: a fresh upload's image, only new meshes uploaded
mod session; // the render session: an upload shared within a geometry, the budget first
mod soak; // many frames in one process keep memory flat and leave no Vulkan object
mod update; // update() equals a fresh upload of the changed scene

// The command line, files and input.
mod batch; // batches, job lists, shards, sequences, GNU parallel
mod budget; // the memory estimate against measured peaks; over budget refused early
mod cli; // every shipped scene renders; bad input fails with one line and writes nothing
mod farm; // resume keeps whole images only; huge ranges counted; names never collide
mod faults; // full disks, signals, long names: a write is complete or absent
mod gallery; // the gallery's figures, index and claims, and the matrix of sabotages that break them
mod gate; // bench's A/B gate and floor-relative baseline: the same binary passes, a slower fails
mod obj_text; // random valid OBJ text against tobj
mod robustness; // NaN, infinities, huge values, broken files, a bounded mutation fuzz

// The house.
mod comments; // every repository path a comment names exists
mod layers; // imports run down the library's layers
mod package; // the library's dependency tree is lean and the workspace packages
