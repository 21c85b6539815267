//! The grainline binary: parse flags, dispatch, and the only place that exits.

use clap::Parser;
use grainline::cli::{self, Cli, Command};

fn main() {
    let cli = Cli::parse();
    // `--fps` where a TUI can open: bare `grainline`, `run`, `replay`.
    let fps = match &cli.command {
        Some(Command::Run(a)) => a.fps,
        Some(Command::Replay(a)) => a.fps,
        _ => None,
    };
    cli::tui::set_fps_flag(cli.fps.or(fps));
    cli::tui::set_pace_flag(cli.pace);
    if matches!(
        cli.command,
        Some(
            Command::Inspect(_)
                | Command::Verify(_)
                | Command::Replay(_)
                | Command::Recover(_)
                | Command::Scenes(_)
                | Command::Bca(_)
                | Command::Wave(_)
        )
    ) {
        quiet_broken_pipe();
    }
    let result = match &cli.command {
        Some(Command::Run(a)) => cli::run::main(a),
        Some(Command::Scenes(a)) => cli::scenes::main(a),
        Some(Command::Bca(a)) => cli::bca::main(a),
        Some(Command::Wave(a)) => cli::wave::main(a),
        Some(Command::Accuracy(a)) => cli::accuracy::main(a),
        Some(Command::Sweep(a)) => cli::sweep::main(a),
        Some(Command::Export(a)) => cli::export::main(a),
        Some(Command::Inspect(a)) => cli::inspect::main(a),
        Some(Command::Verify(a)) => cli::verify::main(a),
        Some(Command::Replay(a)) => cli::replay::main(a),
        Some(Command::Recover(a)) => cli::recover::main(a),
        Some(Command::Reproduce(a)) => cli::reproduce::main(a),
        None => cli::tui_default::main(),
    };
    if let Err(f) = &result {
        let (cli::Failure::Input(e) | cli::Failure::Check(e)) = f;
        eprintln!("grainline: {}", cli::error_text(e));
    }
    // A command stopped by SIGINT / SIGTERM has finished what it writes: 130 / 143.
    if let Some(code) = cli::signals::exit_code() {
        std::process::exit(code);
    }
    if let Err(f) = result {
        std::process::exit(f.code());
    }
}

/// Commands that only print (no recording to finish) end quietly when their reader goes
/// away (`grainline inspect --json F | head -c 10`), as `cat` does, instead of panicking on
/// the failed write. Commands that record keep Rust's default (an error on the write).
fn quiet_broken_pipe() {
    // SAFETY: restoring the default disposition of SIGPIPE before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
