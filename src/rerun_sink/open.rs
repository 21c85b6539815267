//! Opening a Rerun recording stream for a target, with the checks that turn "no viewer here"
//! into a clear, recoverable error instead of a stream that blocks or buffers forever.

use super::{RerunError, RerunOptions, RerunTarget};
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The application id every grainline recording carries (the viewer groups by it).
pub const APP_ID: &str = "grainline";

pub fn builder(name: &str) -> RecordingStreamBuilder {
    RecordingStreamBuilder::new(APP_ID)
        .recording_name(name)
        // A grainline run asked for a stream: the RERUN env switch must not silently drop it.
        .enabled(true)
}

/// A stream writing an `.rrd` file.
pub fn save(path: &Path, name: &str) -> Result<RecordingStream, RerunError> {
    let err = |why: String| RerunError::Save {
        path: path.to_path_buf(),
        why,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(err(format!("no directory {}", dir.display())));
    }
    builder(name).save(path).map_err(|e| err(e.to_string()))
}

pub fn stream_for(
    target: &RerunTarget,
    opts: &RerunOptions,
    name: &str,
) -> Result<RecordingStream, RerunError> {
    match target {
        RerunTarget::Save(path) => save(path, name),
        RerunTarget::Connect(_) => {
            let url = target.url().expect("connect has a url");
            let addr = authority(&url);
            if !answers(addr) {
                return Err(RerunError::Unreachable(addr.to_string()));
            }
            builder(name)
                .connect_grpc_opts(url)
                .map_err(|e| RerunError::Sdk(e.to_string()))
        }
        RerunTarget::Spawn => spawn(opts, name),
    }
}

/// `host:port` of a `scheme://host:port/path` URL.
fn authority(url: &str) -> &str {
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    rest.split('/').next().unwrap_or(rest)
}

/// Does anything accept a TCP connection there (a viewer, or `rerun --serve`)?
fn answers(addr: &str) -> bool {
    let Ok(addrs) = addr.to_socket_addrs() else {
        return false;
    };
    addrs
        .into_iter()
        .any(|a: SocketAddr| TcpStream::connect_timeout(&a, Duration::from_millis(500)).is_ok())
}

fn spawn(opts: &RerunOptions, name: &str) -> Result<RecordingStream, RerunError> {
    let local = format!("127.0.0.1:{}", opts.port);
    let url = format!("rerun+http://{local}/proxy");
    // A viewer (or `rerun --serve`) already listening: stream to it, nothing to start.
    if !answers(&local) {
        let exe = match &opts.viewer {
            Some(p) if p.is_file() => p.clone(),
            Some(p) => {
                return Err(RerunError::ViewerUnavailable(format!(
                    "no viewer executable at {}",
                    p.display()
                )));
            }
            None => find_on_path("rerun").ok_or_else(|| {
                RerunError::ViewerUnavailable(
                    "no `rerun` executable on PATH (`pip install rerun-sdk==0.36.3` provides \
                     one)"
                        .into(),
                )
            })?,
        };
        if let Some(why) = no_display() {
            return Err(RerunError::ViewerUnavailable(why));
        }
        let spawn = rerun::SpawnOptions {
            port: opts.port,
            wait_for_bind: true,
            executable_path: Some(exe.to_string_lossy().into_owned()),
            hide_welcome_screen: true,
            ..Default::default()
        };
        rerun::spawn(&spawn).map_err(|e| RerunError::ViewerUnavailable(e.to_string()))?;
        if !answers(&local) {
            return Err(RerunError::ViewerUnavailable(format!(
                "{} started but nothing listens on {local}",
                exe.display()
            )));
        }
    }
    builder(name)
        .connect_grpc_opts(url)
        .map_err(|e| RerunError::Sdk(e.to_string()))
}

fn find_on_path(exe: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(exe))
        .find(|p| p.is_file())
}

/// On Linux a viewer window needs X11 or Wayland; over plain SSH there is neither.
fn no_display() -> Option<String> {
    if cfg!(target_os = "linux")
        && std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty())
        && std::env::var_os("WAYLAND_DISPLAY").is_none_or(|d| d.is_empty())
    {
        Some("no display here (DISPLAY and WAYLAND_DISPLAY are unset)".into())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn authorities() {
        assert_eq!(
            authority("rerun+http://127.0.0.1:9876/proxy"),
            "127.0.0.1:9876"
        );
        assert_eq!(authority("h:1"), "h:1");
    }

    #[test]
    fn nothing_answers_on_a_closed_port() {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = l.local_addr().unwrap().to_string();
        assert!(answers(&addr));
        drop(l);
        assert!(!answers(&addr));
        assert!(!answers("no-such-host.invalid:1"));
    }
}
