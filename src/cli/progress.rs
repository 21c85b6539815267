//! Progress of a long run on stderr: an updating line on a terminal, plain periodic lines
//! otherwise (batch logs), never on stdout (which carries the JSON).

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

pub struct Progress {
    tty: bool,
    every: Duration,
    last: Option<Instant>,
    start: Instant,
    label: String,
    quiet: bool,
}

impl Progress {
    pub fn new(label: &str) -> Self {
        let tty = std::io::stderr().is_terminal();
        Progress {
            tty,
            every: if tty {
                Duration::from_millis(200)
            } else {
                Duration::from_secs(5)
            },
            last: None,
            start: Instant::now(),
            label: label.to_string(),
            quiet: std::env::var_os("GRAINLINE_QUIET").is_some(),
        }
    }

    /// Report `fraction` done (0..1) with a short detail; rate-limited.
    pub fn update(&mut self, fraction: f64, detail: &str) {
        if self.quiet || self.last.is_some_and(|l| l.elapsed() < self.every) {
            return;
        }
        // A batch log gets its first line once the run has gone a period: a run shorter
        // than that leaves only its result there, not an "85.6 % … eta 0s" line.
        if !self.tty && self.last.is_none() && self.start.elapsed() < self.every {
            return;
        }
        self.last = Some(Instant::now());
        let f = fraction.clamp(0.0, 1.0);
        let el = self.start.elapsed().as_secs_f64();
        let eta = if f > 0.0 {
            el * (1.0 - f) / f
        } else {
            f64::NAN
        };
        let mut err = std::io::stderr().lock();
        if self.tty {
            let w = 24;
            let filled = (f * w as f64).round() as usize;
            let bar: String = "#".repeat(filled) + &"-".repeat(w - filled);
            let _ = write!(
                err,
                "\r\x1b[2K{} [{bar}] {:5.1}% {detail} eta {}",
                self.label,
                100.0 * f,
                fmt_s(eta)
            );
        } else {
            let _ = writeln!(
                err,
                "{}: {:5.1}% {detail} ({} elapsed, eta {})",
                self.label,
                100.0 * f,
                fmt_s(el),
                fmt_s(eta)
            );
        }
        let _ = err.flush();
    }

    /// A line of its own (a warning), above the updating line.
    pub fn note(&mut self, line: &str) {
        let mut err = std::io::stderr().lock();
        if self.tty {
            let _ = write!(err, "\r\x1b[2K");
        }
        let _ = writeln!(err, "{line}");
        self.last = None;
    }

    pub fn done(&mut self) {
        if self.tty && !self.quiet && self.last.is_some() {
            let _ = write!(std::io::stderr(), "\r\x1b[2K");
        }
    }
}

fn fmt_s(s: f64) -> String {
    if !s.is_finite() {
        "?".into()
    } else if s < 60.0 {
        format!("{s:.0}s")
    } else if s < 3600.0 {
        format!("{:.0}m{:02.0}s", (s / 60.0).floor(), s % 60.0)
    } else {
        format!("{:.0}h{:02.0}m", (s / 3600.0).floor(), (s % 3600.0) / 60.0)
    }
}
