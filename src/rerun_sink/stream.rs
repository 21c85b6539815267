//! The live Rerun sink. On the simulation thread it only decides (cheaply) which frames to
//! keep — about `rate` per second of wall time — and hands them to a worker thread through a
//! bounded queue; the worker owns the SDK stream and does all serialisation. A slow viewer
//! never stalls the run: when the queue is full, updates are dropped and counted.

use super::RerunOptions;
use super::layout::Layout;
use crate::run::{Frame, Live, RunEnd, RunMeta, Sink, SinkError, Snapshot, Steer};
use rerun::RecordingStream;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Queue length between the simulation and the worker: bounds the sink's memory.
const QUEUE: usize = 256;
/// The worker sends buffered series at least this often.
const SERIES_FLUSH: Duration = Duration::from_millis(200);
/// ... or when this many samples are waiting.
const SERIES_BATCH: usize = 64;

enum Msg {
    Start(RunMeta),
    Frame(Frame),
    Snapshot(Option<Box<Snapshot>>, u64, f64, Live),
    Steer(u64, f64, Steer),
    End(RunEnd, u64),
}

/// Picks about one frame per period of wall time, reading the clock only every `stride`
/// frames; the stride adapts so the clock is read ~100 times a period whatever the step cost.
#[derive(Debug)]
pub(crate) struct Decimator {
    period: Duration,
    next: Instant,
    last_check: Instant,
    stride: u32,
    countdown: u32,
}

impl Decimator {
    pub(crate) fn new(period: Duration) -> Self {
        let now = Instant::now();
        Decimator {
            period,
            next: now,
            last_check: now,
            stride: 1,
            countdown: 1,
        }
    }

    #[inline]
    pub(crate) fn due(&mut self) -> bool {
        self.countdown -= 1;
        if self.countdown > 0 {
            return false;
        }
        let now = Instant::now();
        let since = now.duration_since(self.last_check);
        self.last_check = now;
        if since < self.period / 128 && self.stride < 1 << 20 {
            self.stride *= 2;
        } else if since > self.period / 32 && self.stride > 1 {
            self.stride /= 2;
        }
        self.countdown = self.stride;
        if now >= self.next {
            self.next = (self.next + self.period).max(now);
            true
        } else {
            false
        }
    }
}

pub struct RerunSink {
    tx: Option<SyncSender<Msg>>,
    worker: Option<JoinHandle<Result<(), String>>>,
    opts: RerunOptions,
    decimator: Decimator,
    /// The latest frame, sent at the end if the decimator skipped it.
    last: Option<(Frame, bool)>,
    dropped: u64,
    last_picture: Option<Instant>,
}

impl RerunSink {
    /// A sink streaming into `rec` (from `rerun_sink::open`, or any stream a caller built).
    pub fn new(rec: RecordingStream, opts: RerunOptions) -> Self {
        let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE);
        let worker = std::thread::Builder::new()
            .name("rerun-sink".into())
            .spawn(move || work(Layout::new(rec), rx))
            .ok();
        RerunSink {
            tx: Some(tx),
            worker,
            decimator: Decimator::new(opts.period()),
            opts,
            last: None,
            dropped: 0,
            last_picture: None,
        }
    }

    /// Updates dropped so far because the viewer (or disk) did not keep up.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    fn send(&mut self, msg: Msg) -> Result<(), SinkError> {
        let tx = self.tx.as_ref().ok_or_else(gone)?;
        match tx.try_send(msg) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => {
                self.dropped += 1;
                Ok(())
            }
            Err(TrySendError::Disconnected(_)) => Err(self.worker_error()),
        }
    }

    /// Must arrive (start, end): wait for room in the queue.
    fn send_blocking(&mut self, msg: Msg) -> Result<(), SinkError> {
        let tx = self.tx.as_ref().ok_or_else(gone)?;
        if tx.send(msg).is_err() {
            return Err(self.worker_error());
        }
        Ok(())
    }

    fn worker_error(&mut self) -> SinkError {
        self.tx = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Err(e))) => SinkError(format!("rerun: {e}")),
            Some(Err(_)) => SinkError("rerun: the stream thread panicked".into()),
            _ => gone(),
        }
    }

    /// With many grains a picture is large: space them so they stay within the byte budget.
    fn picture_gap(&self, grains: usize) -> Duration {
        // Two point clouds (8 B position + 4 B colour) and one bar (8 B) per grain.
        let bytes = grains as f64 * 32.0;
        self.opts.period().max(Duration::from_secs_f64(
            bytes / self.opts.picture_bytes_per_s.max(1.0),
        ))
    }
}

fn gone() -> SinkError {
    SinkError("rerun: the stream has stopped".into())
}

impl Sink for RerunSink {
    fn start(&mut self, meta: &RunMeta, _first: Option<&[u8]>) -> Result<(), SinkError> {
        self.send_blocking(Msg::Start(meta.clone()))
    }

    #[inline]
    fn frame(&mut self, frame: &Frame) -> Result<(), SinkError> {
        let due = self.decimator.due();
        self.last = Some((*frame, due));
        if due {
            self.send(Msg::Frame(*frame))?;
        }
        Ok(())
    }

    fn keyframe(&mut self, _index: u64, _t: f64, _state: &[u8]) -> Result<(), SinkError> {
        Ok(())
    }

    fn steer(&mut self, index: u64, t: f64, change: &Steer) -> Result<(), SinkError> {
        self.send(Msg::Steer(index, t, change.clone()))
    }

    fn snapshot_every(&self) -> Option<Duration> {
        Some(self.opts.period())
    }

    fn snapshot(&mut self, snap: &Snapshot, live: &Live) -> Result<(), SinkError> {
        let gap = self.picture_gap(snap.positions.len());
        let picture = self.last_picture.is_none_or(|at| at.elapsed() >= gap);
        if picture {
            self.last_picture = Some(Instant::now());
        }
        let snap_box = picture.then(|| Box::new(snap.clone()));
        self.send(Msg::Snapshot(snap_box, snap.index, snap.t, live.clone()))
    }

    fn finish(&mut self, end: &RunEnd) -> Result<(), SinkError> {
        if let Some((frame, false)) = self.last.take() {
            self.send_blocking(Msg::Frame(frame))?;
        }
        let dropped = self.dropped;
        self.send_blocking(Msg::End(end.clone(), dropped))?;
        self.tx = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Ok(()))) | None => Ok(()),
            Some(Ok(Err(e))) => Err(SinkError(format!("rerun: {e}"))),
            Some(Err(_)) => Err(SinkError("rerun: the stream thread panicked".into())),
        }
    }
}

impl Drop for RerunSink {
    fn drop(&mut self) {
        // Closing the queue lets the worker flush and finish the file even without `finish`.
        self.tx = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// The worker: drains the queue into the layout until the run ends or the queue closes.
fn work(mut layout: Layout, rx: Receiver<Msg>) -> Result<(), String> {
    let err = |e: rerun::RecordingStreamError| e.to_string();
    let mut last_flush = Instant::now();
    loop {
        match rx.recv_timeout(SERIES_FLUSH) {
            Ok(Msg::Start(meta)) => layout.start(&meta).map_err(err)?,
            Ok(Msg::Frame(f)) => {
                layout.push_frame(&f);
                if layout.pending() >= SERIES_BATCH {
                    layout.flush_series().map_err(err)?;
                    last_flush = Instant::now();
                }
            }
            Ok(Msg::Snapshot(snap, index, t, live)) => {
                if let Some(snap) = snap {
                    layout.picture(&snap).map_err(err)?;
                }
                layout.live(index, t, &live).map_err(err)?;
            }
            Ok(Msg::Steer(i, t, change)) => layout.steer(i, t, &change).map_err(err)?,
            Ok(Msg::End(end, dropped)) => {
                if dropped > 0 {
                    let text = format!("{dropped} updates dropped: the viewer did not keep up");
                    layout.note(end.index, end.t, &text).map_err(err)?;
                }
                layout.end(&end).map_err(err)?;
                break;
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                layout.flush_series().map_err(err)?;
                break;
            }
        }
        if last_flush.elapsed() >= SERIES_FLUSH {
            layout.flush_series().map_err(err)?;
            last_flush = Instant::now();
        }
    }
    let rec = layout.stream();
    // Bounded: a viewer that went away must not hold the run's exit for long.
    rec.flush_with_timeout(Duration::from_secs(10))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimator_keeps_about_rate_per_second() {
        let mut d = Decimator::new(Duration::from_millis(10));
        let t0 = Instant::now();
        let mut kept = 0;
        while t0.elapsed() < Duration::from_millis(200) {
            if d.due() {
                kept += 1;
            }
        }
        // 200 ms at 100/s: about 20, first one immediately.
        assert!((10..=22).contains(&kept), "kept {kept}");
        assert!(
            d.stride > 1,
            "the clock should be read rarely on cheap frames"
        );
    }
}
