//! The `vkshade` command line: parses arguments and calls the library. Every failure is one
//! line on stderr and a non-zero exit status; nothing is written on failure.

mod cli;

use clap::Parser;
use std::process::ExitCode;

use cli::args::{Cli, Command};
use cli::commands::{self, BenchArgs, Overrides};

fn main() -> ExitCode {
    // An interrupted write leaves no temporary file behind.
    vkshade::cpu::image_file::install_interrupt_cleanup();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
            }
            // clap's own message spans lines (usage, hints); the contract wants one.
            let text = e.to_string();
            let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
            eprintln!("{} (see vkshade --help)", line.trim());
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info { device } => commands::info(device),
        Command::Gallery { out, tile, device } => commands::gallery(&out, tile, device),
        Command::Reference { scene, output, samples_per_axis, tessellated, width, height } => {
            commands::reference(&scene, &output, samples_per_axis, tessellated, width, height)
        }
        Command::Diff { test, reference, threshold, background, difference } => {
            commands::diff(&test, &reference, threshold, background, difference)
        }
        Command::Render {
            scene,
            output,
            shading,
            specular,
            width,
            height,
            samples,
            device,
            max_error,
            uber,
            explain,
            depth,
            flat_evaluation,
            pipeline_cache,
            no_pipeline_cache,
            max_memory,
        } => {
            let overrides = Overrides {
                shading,
                specular,
                width,
                height,
                samples,
                uber,
                explain,
                flat_evaluation,
                depth,
            };
            let cache = if no_pipeline_cache {
                None
            } else {
                pipeline_cache.or_else(commands::default_cache_dir)
            };
            commands::render(&scene, &output, &overrides, device, max_error, cache, max_memory)
        }
        Command::Bench {
            scenes,
            out,
            shading,
            specular,
            tessellation,
            samples,
            sizes,
            frames,
            warmup,
            reference_samples,
            format,
            device,
            effects,
            engine,
        } => {
            if engine {
                return commands::bench_engine(device, &out, frames);
            }
            if effects {
                let size = sizes.first().map_or(512, |s| s.0);
                return commands::bench_effects(device, &out, size, frames, warmup);
            }
            let spec = commands::bench_spec(BenchArgs {
                scenes,
                shading,
                specular,
                tessellation,
                samples,
                sizes,
                frames,
                warmup,
                reference_samples,
                exr: format == "exr",
            })?;
            commands::bench(&spec, &out, device)
        }
    }
}
