//! Bare `grainline`: the TUI's scene picker on a terminal; elsewhere (a batch job, a pipe)
//! the default chain scene headless, so the command does something useful everywhere.

use super::{CliResult, run};
use crate::tui::Hooks;
use std::io::IsTerminal;

pub fn main() -> CliResult {
    if std::io::stdout().is_terminal() && std::io::stdin().is_terminal() {
        let notices = crate::tui::Notices::default();
        let recordings = crate::tui::Recordings::default();
        let hooks = Hooks {
            sinks: run::recording_factory(
                Default::default(),
                false,
                recordings.clone(),
                notices.clone(),
            ),
            notices,
            recordings,
            open_recording: Some(Box::new(|path: &str| {
                super::mcap_source::McapSource::open(std::path::Path::new(path))
                    .map(|s| Box::new(s) as Box<dyn crate::tui::FrameSource>)
            })),
            ..Hooks::default()
        };
        return super::tui::picker(&super::tui::TuiOptions::default(), hooks);
    }
    eprintln!(
        "not a terminal: running the default chain scene headless (`grainline run chain --headless`)"
    );
    run::main(&run::RunArgs {
        scene: crate::scene::presets::DEFAULT_CHAIN.to_string(),
        sets: Vec::new(),
        dry_run: false,
        allow_long: false,
        headless: true,
        json: true,
        record: None,
        force: false,
        no_record: false,
        log_every: None,
        pace: None,
        fps: None,
        rerun: Default::default(),
    })
}
