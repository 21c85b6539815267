//! The grainline binary: parse flags, dispatch, and the only place that exits.

use clap::Parser;
use grainline::cli::{self, Cli, Command};

fn main() {
    let cli = Cli::parse();
    cli::tui::set_fps_flag(cli.fps);
    let result = match &cli.command {
        Some(Command::Run(a)) => cli::run::main(a),
        Some(Command::Scenes(a)) => cli::scenes::main(a),
        Some(Command::Bca(a)) => cli::bca::main(a),
        Some(Command::Accuracy(a)) => cli::accuracy::main(a),
        Some(Command::Sweep(a)) => cli::sweep::main(a),
        Some(Command::Export(a)) => cli::export::main(a),
        Some(Command::Inspect(a)) => cli::inspect::main(a),
        Some(Command::Verify(a)) => cli::verify::main(a),
        Some(Command::Replay(a)) => cli::replay::main(a),
        Some(Command::Reproduce(a)) => cli::reproduce::main(a),
        None => cli::tui_default::main(),
    };
    if let Err(f) = result {
        let (cli::Failure::Input(e) | cli::Failure::Check(e)) = &f;
        eprintln!("grainline: {e:#}");
        std::process::exit(f.code());
    }
}
