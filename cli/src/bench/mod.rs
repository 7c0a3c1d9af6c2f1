//! `vkshade bench`'s outputs: the sweep's CSV, Markdown and plot (`report`), what each effect
//! costs (`effects`), an engine's frame (`engine`, with `changes`: changing the objects). The measuring itself is the library's
//! `vkshade::tools::bench`, which `--max-error` uses too; it is re-exported here whole.

pub mod changes;
pub mod dots;
pub mod draw;
pub mod effects;
pub mod engine;
pub mod plot;
pub mod report;
pub mod table;

pub use vkshade::tools::bench::*;
