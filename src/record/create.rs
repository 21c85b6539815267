//! Where a recording's bytes go, decided once for every caller (`run`, TUI restarts): files
//! are created exclusively, so two runs never write one file and nothing is overwritten by
//! accident; default names take a counter until the exclusive create succeeds; `--force`
//! replaces an earlier *recording* only, and only once the new run has started (it writes a
//! temporary sibling that is renamed over the old file); the scene file being run is never
//! a target. Every file a run writes carries an advisory `flock`, so a `--force` can tell a
//! recording still being written from a finished one.

use super::RecordError;
use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Read};
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};

/// What the caller asks for.
#[derive(Clone, Debug, Default)]
pub struct Target {
    /// `--record FILE`; `None` = a default name under `sessions/runs/`.
    pub path: Option<PathBuf>,
    /// `--force`: an existing recording at `path` may be replaced.
    pub force: bool,
    /// The scene file being run (never a target, even with `force`).
    pub scene_file: Option<PathBuf>,
}

/// A file created for a recording, locked, and where it ends up.
#[derive(Debug)]
pub struct Created {
    pub file: File,
    /// The path the finished recording has.
    pub path: PathBuf,
    /// Set when an existing recording is being replaced: the file is written under a
    /// temporary name until `commit`.
    pub pending: Option<Pending>,
}

/// A replacement not yet made: the temporary sibling being written and a lock on the old
/// recording (held so no other run replaces it meanwhile).
#[derive(Debug)]
pub struct Pending {
    pub temp: PathBuf,
    _old: File,
}

impl Pending {
    /// Move the new recording over the old one (the run has started cleanly).
    pub fn commit(self, path: &Path) -> Result<(), RecordError> {
        std::fs::rename(&self.temp, path).map_err(|error| RecordError::Io {
            action: "replace",
            path: path.display().to_string(),
            error,
        })
    }

    /// The run never started: drop the temporary file, the old recording stays.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.temp);
    }
}

/// The MCAP magic every recording (ours or another writer's) starts with.
const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// Default names tried per scene and second before giving up (a counter is appended).
const MAX_TRIES: u32 = 100_000;

/// Create the file for a recording of the scene called `scene_name`, as `target` asks.
pub fn create(target: &Target, scene_name: &str) -> Result<Created, RecordError> {
    let Some(path) = &target.path else {
        return create_default(scene_name);
    };
    if let Some(scene) = &target.scene_file
        && same_file(scene, path)
    {
        return Err(RecordError::Refused {
            path: path.display().to_string(),
            why: "it is the scene file being run; name another file".into(),
        });
    }
    make_parent(path)?;
    // A path that appears between the checks below is looked at again (bounded).
    for _ in 0..8 {
        match exclusive(path) {
            Ok(file) => {
                return Ok(Created {
                    file,
                    path: path.clone(),
                    pending: None,
                });
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => {}
            Err(error) => return Err(io("create", path, error)),
        }
        if !target.force {
            return Err(RecordError::Refused {
                path: path.display().to_string(),
                why: "it exists; --force replaces an earlier recording".into(),
            });
        }
        match replace(path)? {
            Some(created) => return Ok(created),
            None => continue,
        }
    }
    Err(RecordError::Refused {
        path: path.display().to_string(),
        why: "it keeps changing while it is being replaced".into(),
    })
}

/// `sessions/runs/<scene>-<time>.mcap`, then `…-<time>-2.mcap`, … until one is new.
fn create_default(scene_name: &str) -> Result<Created, RecordError> {
    let base = super::default_path(scene_name);
    make_parent(&base)?;
    let stem = base.with_extension("");
    for n in 1..=MAX_TRIES {
        let path = if n == 1 {
            base.clone()
        } else {
            PathBuf::from(format!("{}-{n}.mcap", stem.display()))
        };
        match exclusive(&path) {
            Ok(file) => {
                return Ok(Created {
                    file,
                    path,
                    pending: None,
                });
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
            Err(error) => return Err(io("create", &path, error)),
        }
    }
    Err(RecordError::Refused {
        path: base.display().to_string(),
        why: format!("{MAX_TRIES} recordings of this scene already started this second"),
    })
}

/// `--force` onto an existing path: `Ok(None)` if it changed under us (look again).
fn replace(path: &Path) -> Result<Option<Created>, RecordError> {
    let refuse = |why: String| RecordError::Refused {
        path: path.display().to_string(),
        why,
    };
    let link = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(None),
        Err(error) => return Err(io("look at", path, error)),
    };
    if !link.file_type().is_file() {
        return Err(refuse(format!(
            "it is {}, not a recording; even --force replaces only recordings",
            describe_type(&link)
        )));
    }
    let mut old = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(None),
        Err(error) => return Err(io("open", path, error)),
    };
    let mut head = [0u8; 8];
    let n = read_up_to(&mut old, &mut head).map_err(|error| io("read", path, error))?;
    if n < MAGIC.len() || &head != MAGIC {
        return Err(refuse(format!(
            "it is {}, not a recording; even --force replaces only recordings",
            describe_content(&head[..n], link.len())
        )));
    }
    if !try_lock(&old) {
        return Err(refuse(
            "another run is writing it; wait for it or name another file".into(),
        ));
    }
    // Locked: still the file at `path`? (Another run may have replaced it meanwhile.)
    let now = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(_) => return Ok(None),
    };
    let held = old.metadata().map_err(|error| io("look at", path, error))?;
    if (now.dev(), now.ino()) != (held.dev(), held.ino()) {
        return Ok(None);
    }
    let base = path.as_os_str().to_string_lossy().into_owned();
    for n in 0..MAX_TRIES {
        let temp = PathBuf::from(format!("{base}.partial-{}-{n}", std::process::id()));
        match exclusive(&temp) {
            Ok(file) => {
                return Ok(Some(Created {
                    file,
                    path: path.to_path_buf(),
                    pending: Some(Pending { temp, _old: old }),
                }));
            }
            Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
            Err(error) => return Err(io("create", &temp, error)),
        }
    }
    Err(refuse("no free temporary name beside it".into()))
}

/// Create `path` only if nothing is there, and lock it for as long as it is open.
fn exclusive(path: &Path) -> std::io::Result<File> {
    let file = OpenOptions::new().write(true).create_new(true).open(path)?;
    // Blocking: someone holding it now is a `--force` looking at an empty file, which it
    // refuses and lets go of at once.
    // SAFETY: flock on a descriptor this File owns.
    unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) };
    Ok(file)
}

/// Take the lock without waiting; false if another process holds it.
fn try_lock(f: &File) -> bool {
    // SAFETY: flock on a descriptor `f` owns.
    unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) == 0 }
}

fn read_up_to(f: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match f.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

fn describe_type(m: &std::fs::Metadata) -> &'static str {
    let t = m.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_symlink() {
        "a symbolic link"
    } else {
        "a device or other special file"
    }
}

fn describe_content(head: &[u8], len: u64) -> String {
    if len == 0 {
        "an empty file".into()
    } else if std::str::from_utf8(head).is_ok_and(|s| !s.contains('\0')) {
        format!("a text file ({len} bytes)")
    } else {
        format!("a {len}-byte file that is not MCAP")
    }
}

/// Whether two paths name one file (through links, hard or symbolic; a path that does not
/// exist is no file).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => (a.dev(), a.ino()) == (b.dev(), b.ino()),
        _ => false,
    }
}

fn make_parent(path: &Path) -> Result<(), RecordError> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|error| io("create folder", dir, error)),
        None => Ok(()),
    }
}

fn io(action: &'static str, path: &Path, error: std::io::Error) -> RecordError {
    RecordError::Io {
        action,
        path: path.display().to_string(),
        error,
    }
}
