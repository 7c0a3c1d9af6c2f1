//! The `vkshade` command line: parses arguments and calls the library. Every failure is one
//! line on stderr and a non-zero exit status; nothing is written on failure.

mod cli;

use clap::Parser;
use std::process::ExitCode;

use cli::args::{Cli, Command};
use cli::commands::{self, BenchArgs};
use cli::gate;

fn main() -> ExitCode {
    cli::batch::guard_standard_descriptors();
    cli::batch::mark_process_start();
    // An interrupted write leaves no temporary file behind; a closed pipe ends the process
    // quietly (status 141), as for any filter (`vkshade man | head`), the write's temporary
    // file removed first.
    vkshade::cpu::image_file::install_interrupt_cleanup();
    // Mesa's hardware drivers stay closed where no render node exists (`cli::drivers`).
    // SAFETY: before any thread exists.
    unsafe {
        cli::drivers::skip_absent_hardware();
    }
    // One malloc arena for every thread: with glibc's default of one per thread, memory that
    // a second thread freed stays resident beside the main arena's, so the peak of the same
    // render varies from run to run and the memory budget's estimate cannot hold
    // (docs/results.md, "Measurements behind the code's choices").
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: an allocator setting, made before any thread exists; on failure (0) glibc
    // keeps its default.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
    // Usage errors keep clap's whole message (the argument named, the allowed values, "did
    // you mean"), with exit status 2; input errors are one line each (below).
    let cli = Cli::parse();
    let quiet = match &cli.command {
        Command::Render(args) => args.quiet,
        Command::Bench { quiet, .. }
        | Command::Gallery { quiet, .. }
        | Command::Reference { quiet, .. } => *quiet,
        _ => false,
    };
    cli::progress::set_quiet(quiet);
    cli::drivers::limit_threads(cli.threads);
    let json = match &cli.command {
        Command::Render(args) => args.json,
        Command::Bench { json, .. }
        | Command::Diff { json, .. }
        | Command::Info { json, .. }
        | Command::Reference { json, .. }
        | Command::Gallery { json, .. } => *json,
        _ => false,
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // Each failure was reported on its own line already.
        Err(e) if e.downcast_ref::<Failed>().is_some() => ExitCode::FAILURE,
        Err(e) => {
            let status = match e.downcast_ref::<cli::UsageError>() {
                Some(_) => ExitCode::from(2),
                None => ExitCode::FAILURE,
            };
            let line = format!("{e:#}").replace('\n', " ");
            // With --json a failure of the whole run is a record too, on stdout where a
            // reader of the records looks (and the line on stderr as ever).
            if json {
                let kind = cli::records::kind_of(&e);
                println!(
                    "{}",
                    serde_json::json!({"status": "failed", "run": true, "error": line, "kind": kind})
                );
            }
            eprintln!("error: {line}");
            status
        }
    }
}

/// Some of a batch's images failed; each said why.
#[derive(Debug)]
struct Failed;

impl std::fmt::Display for Failed {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("some images failed")
    }
}

impl std::error::Error for Failed {}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info { device, json } => commands::info(device, json),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "vkshade", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { subcommand } => {
            use clap::CommandFactory;
            let top = Cli::command();
            let page = match subcommand.as_deref().and_then(|name| top.find_subcommand(name)) {
                // A subcommand's own page, named as the top page's SEE ALSO names it.
                Some(sub) => {
                    // Printed once, then the process ends: the name may live as long.
                    let name: &'static str =
                        Box::leak(format!("vkshade-{}", sub.get_name()).into_boxed_str());
                    clap_mangen::Man::new(sub.clone().name(name).bin_name(name))
                }
                None => clap_mangen::Man::new(top),
            };
            page.render(&mut std::io::stdout())?;
            Ok(())
        }
        Command::Gallery { out, tile, device, json, sabotage, .. } => {
            commands::gallery(&out, tile, device, json, sabotage.as_deref())
        }
        Command::Reference {
            scene,
            output,
            samples_per_axis,
            tessellated,
            width,
            height,
            json,
            ..
        } => {
            commands::reference(&scene, &output, samples_per_axis, tessellated, width, height, json)
        }
        Command::Diff { test, reference, threshold, fail_above, json, background, difference } => {
            let options =
                commands::DiffOptions { threshold, background, difference, fail_above, json };
            if commands::diff(&test, &reference, &options)? {
                Ok(())
            } else {
                Err(Failed.into())
            }
        }
        Command::Render(args) => {
            if cli::batch::render(args)? {
                Ok(())
            } else {
                Err(Failed.into())
            }
        }
        Command::Bench {
            scenes,
            out,
            shading,
            specular,
            tessellation,
            samples,
            filters,
            mip_levels,
            sizes,
            frames,
            max_seconds,
            warmup,
            reference_samples,
            format,
            device,
            effects,
            engine,
            baseline,
            against,
            rounds,
            max_rounds,
            max_slowdown,
            json,
            ..
        } => {
            use vkshade::tools::bench::{MIN_FRAMES, MIN_WARMUP};
            if frames < MIN_FRAMES {
                eprintln!("warning: --frames {frames} is below {MIN_FRAMES}: a median of so few frames is unreliable");
            }
            if warmup < MIN_WARMUP {
                eprintln!("warning: --warmup {warmup}: the first timed frame pays for cold caches and pipelines");
            }
            if engine {
                return commands::bench_engine(device, &out, frames);
            }
            if let Some(other) = against {
                let sweep = gate::sweep_arguments(&std::env::args_os().skip(1).collect::<Vec<_>>());
                let max_rounds = max_rounds.unwrap_or(3 * rounds);
                let against = gate::Against { other, rounds, max_rounds, max_slowdown, out, json };
                return if gate::run(&against, &sweep)? { Ok(()) } else { Err(Failed.into()) };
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
                filters,
                mip_levels,
                sizes,
                frames,
                max_seconds,
                warmup,
                reference_samples,
                exr: format == "exr",
            })?;
            let options = commands::BenchOptions { baseline, max_slowdown, json };
            if commands::bench(&spec, &out, device, &options)? {
                Ok(())
            } else {
                Err(Failed.into())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// Every subcommand, flag and argument says what it is for in --help.
    #[test]
    fn every_argument_has_help() {
        let cli = Cli::command();
        let mut missing = Vec::new();
        for command in cli.get_subcommands() {
            if command.get_about().is_none() {
                missing.push(command.get_name().to_string());
            }
            for arg in command.get_arguments() {
                if arg.get_help().is_none() && arg.get_id() != "help" {
                    missing.push(format!("{} {}", command.get_name(), arg.get_id()));
                }
            }
        }
        assert!(missing.is_empty(), "no help text: {missing:?}");
    }
}
