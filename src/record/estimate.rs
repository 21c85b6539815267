//! How big a run's recording will get, before it starts, and whether the disk it goes to
//! has room: a run that fills the disk an hour in should be told at once.

use crate::scene::Scene;
use std::path::Path;

/// Bytes per recorded chain step (measured: `scripts/bench-record.sh`, README).
pub const CHAIN_BYTES_PER_STEP: f64 = 41.0;
/// Bytes per recorded gas event (measured: 57–60).
pub const GAS_BYTES_PER_EVENT: f64 = 60.0;

/// A recording's expected size and how it was reckoned.
#[derive(Clone, Debug, PartialEq)]
pub struct SizeEstimate {
    /// Frames the recording will hold (steps or events, divided by `record.every`).
    pub frames: f64,
    pub bytes: f64,
    /// How the frame count was found (it is a guess for a gas run stopped by time).
    pub basis: &'static str,
}

/// The expected size of a recording of `scene` (frames only: keyframes add little, the
/// chain's active region keeps them small).
pub fn recording_size(scene: &Scene) -> Option<SizeEstimate> {
    let every = scene.record.every.max(1) as f64;
    let t_end = scene.run.t_end;
    let (events, per, basis) = if let Some(c) = scene.chain() {
        let steps = t_end? / c.integrator.dt;
        (steps, CHAIN_BYTES_PER_STEP, "t_end / dt steps")
    } else {
        let g = &scene.gas()?.gas;
        match (scene.run.collisions, t_end) {
            (Some(n), _) => (n as f64, GAS_BYTES_PER_EVENT, "run.collisions events"),
            (None, Some(t)) if g.engine == crate::physics::gas::params::GasEngine::Soft => {
                (t / g.dt, GAS_BYTES_PER_EVENT, "t_end / dt steps")
            }
            (None, Some(t)) => (
                t * gas_collision_rate(g),
                GAS_BYTES_PER_EVENT,
                "collisions ≈ t_end · (N²/L) · √(T/π), T the hottest of the walls and the start (an upper guess: dissipation cools the gas)",
            ),
            (None, None) => return None,
        }
    };
    let frames = events / every;
    Some(SizeEstimate {
        frames,
        bytes: frames * per,
        basis,
    })
}

/// Collisions per unit time in a 1-D gas of `N` grains on length `L` at temperature `T`:
/// each pair meets at relative speeds with mean 2√(T/π), at density N/L, so N²/L · √(T/π)
/// in all (`gas` preset, N = L = 1000, T = 1: 564 per unit time predicted, 588 counted).
fn gas_collision_rate(g: &crate::physics::gas::params::GasParams) -> f64 {
    let mut t = g.initial_temperature;
    if let Some(w) = &g.walls {
        t = t.max(w.t_left).max(w.t_right);
    }
    let n = g.grains as f64;
    n * n / g.length * (t / std::f64::consts::PI).sqrt()
}

/// The file system facts of the one that holds `path` (the nearest folder of it that
/// exists); `None` if it cannot be asked.
fn statvfs_of(path: &Path) -> Option<libc::statvfs> {
    let mut dir = path.parent().unwrap_or(Path::new("."));
    if dir.as_os_str().is_empty() {
        dir = Path::new(".");
    }
    let dir = dir
        .ancestors()
        .find(|d| d.exists())
        .unwrap_or(Path::new("."));
    let c = std::ffi::CString::new(dir.as_os_str().as_encoded_bytes()).ok()?;
    // SAFETY: statvfs fills the zeroed struct for a NUL-terminated path.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return None;
    }
    Some(st)
}

/// Bytes free to an unprivileged writer on the file system that holds `path`.
#[allow(clippy::unnecessary_cast)] // the field widths differ between platforms
pub fn free_bytes(path: &Path) -> Option<u64> {
    let st = statvfs_of(path)?;
    Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

/// The size of the file system that holds `path`.
#[allow(clippy::unnecessary_cast)] // the field widths differ between platforms
pub fn total_bytes(path: &Path) -> Option<u64> {
    let st = statvfs_of(path)?;
    Some((st.f_blocks as u64).saturating_mul(st.f_frsize as u64))
}

/// The warning to print before a run whose recording at `path` may not fit its disk.
pub fn space_warning(scene: &Scene, path: &Path) -> Option<String> {
    let est = recording_size(scene)?;
    let free = free_bytes(path)?;
    (est.bytes > free as f64).then(|| {
        format!(
            "the recording {} may not fit: about {} ({:.3e} frames, {}) and {} free there; \
             --log-every K records every K-th frame, --no-record none",
            path.display(),
            human(est.bytes),
            est.frames,
            est.basis,
            human(free as f64)
        )
    })
}

/// `1.2 GB`-style sizes (powers of 1000, as disks are sold).
pub fn human(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = bytes;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < UNITS.len() {
        v /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_size_is_steps_times_bytes_per_step() {
        let s = crate::scene::load("chain", &["run.t_end=100".into()])
            .unwrap()
            .scene;
        let dt = s.chain().unwrap().integrator.dt;
        let e = recording_size(&s).unwrap();
        assert!((e.frames - 100.0 / dt).abs() < 1e-6 * e.frames);
        assert!((e.bytes - e.frames * CHAIN_BYTES_PER_STEP).abs() < 1.0);
        let every =
            crate::scene::load("chain", &["run.t_end=100".into(), "record.every=10".into()])
                .unwrap()
                .scene;
        assert!((recording_size(&every).unwrap().frames - e.frames / 10.0).abs() < 1.0);
    }

    #[test]
    fn gas_collision_count_is_the_stated_one() {
        let s = crate::scene::load("gas", &["run.collisions=5000".into()])
            .unwrap()
            .scene;
        assert_eq!(recording_size(&s).unwrap().frames, 5000.0);
    }

    #[test]
    fn sizes_read_like_disks() {
        assert_eq!(human(999.0), "999 B");
        assert_eq!(human(41_000_000.0), "41.0 MB");
        assert_eq!(human(4.2e12), "4.2 TB");
    }

    #[test]
    fn free_space_of_an_existing_folder_is_known() {
        assert!(free_bytes(Path::new("/tmp/x/y/z.mcap")).is_some());
    }
}
