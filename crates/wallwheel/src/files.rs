//! Files for the runner and the game: input read with a size cap, output written whole or not
//! at all, and whether two paths are the same file.
//!
//! Output goes to a temporary file in the target's folder and is renamed over the target only
//! when everything was written ([`Output::commit`]): an error, a full disk or a crash leaves an
//! existing file as it was, never truncated or half-written. Symbolic links are followed, so
//! writing through a link updates what it points to. Devices and pipes (`/dev/null`,
//! `/dev/stdout`) are written directly: they cannot be renamed over and are not truncated.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The largest input file read: 64 MiB (67 108 864 bytes).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Why a file could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The operating system's error (missing file, no permission, a folder...).
    Io(io::Error),
    /// The file is longer than the cap (bytes).
    TooLarge { cap: u64 },
}

impl core::fmt::Display for ReadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "cannot read the file: {e}"),
            ReadError::TooLarge { cap } => {
                write!(f, "larger than {} MiB ({cap} bytes): not read", cap >> 20)
            }
        }
    }
}
impl std::error::Error for ReadError {}

/// Read at most `cap` bytes of `path`; a longer file (or an endless one, like `/dev/zero`) is
/// [`ReadError::TooLarge`] after reading `cap + 1` bytes, never more.
pub fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>, ReadError> {
    let file = File::open(path).map_err(ReadError::Io)?;
    let hint = file.metadata().map(|m| m.len()).unwrap_or(0);
    if hint > cap {
        return Err(ReadError::TooLarge { cap });
    }
    let mut bytes = Vec::with_capacity(hint as usize);
    file.take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > cap {
        return Err(ReadError::TooLarge { cap });
    }
    Ok(bytes)
}

/// Whether `a` and `b` are the same file once links are followed: the same device and inode on
/// Unix (so hard links count), the same canonical path elsewhere. False when either is missing.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Where bytes written to `path` end up: the path with its symbolic links resolved, or for a
/// file that does not exist yet, its resolved folder joined with its name.
pub fn output_target(path: &Path) -> io::Result<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Ok(p);
    }
    if std::fs::symlink_metadata(path).is_ok() {
        return Err(io::Error::other(
            "a symbolic link to nothing (its target is missing)",
        ));
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::other("not a file name"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Ok(std::fs::canonicalize(dir)?.join(name))
}

/// A file being written: bytes go to a temporary file beside the target, which
/// [`Output::commit`] renames over the target. Dropped without a commit, the temporary file
/// is removed and the target is untouched.
pub struct Output {
    target: PathBuf,
    /// The temporary file; `None` when writing a device or pipe directly.
    tmp: Option<PathBuf>,
    file: Option<BufWriter<File>>,
}

impl Output {
    /// Start writing `path`. Fails (before anything is written) when the target is a folder,
    /// its folder is missing or not writable, or it is a link to nothing.
    pub fn create(path: &Path) -> io::Result<Output> {
        let target = output_target(path)?;
        match std::fs::metadata(&target) {
            Ok(m) if m.is_dir() => return Err(io::Error::other("is a folder")),
            Ok(m) if !m.is_file() => {
                // A device or a pipe: written in place.
                let f = OpenOptions::new().write(true).open(&target)?;
                return Ok(Output {
                    target,
                    tmp: None,
                    file: Some(BufWriter::new(f)),
                });
            }
            _ => {}
        }
        let dir = target.parent().unwrap_or(Path::new("."));
        let name = target
            .file_name()
            .map_or("output".into(), |n| n.to_string_lossy().into_owned());
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let mut tries = 0;
        let (tmp, file) = loop {
            let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let tmp = dir.join(format!(".{name}.{}-{n}.tmp", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&tmp) {
                Ok(f) => break (tmp, f),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && tries < 100 => tries += 1,
                Err(e) => return Err(e),
            }
        };
        // A replaced file keeps its permissions.
        if let Ok(m) = std::fs::metadata(&target) {
            let _ = file.set_permissions(m.permissions());
        }
        Ok(Output {
            target,
            tmp: Some(tmp),
            file: Some(BufWriter::new(file)),
        })
    }

    /// The file that [`Output::commit`] writes (symbolic links resolved).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flush, sync to disk, and rename the temporary file over the target.
    pub fn commit(mut self) -> io::Result<()> {
        let w = self
            .file
            .take()
            .expect("an uncommitted output has its file");
        let f = w.into_inner().map_err(|e| e.into_error())?;
        if let Some(tmp) = &self.tmp {
            sync_and_close(f)?;
            std::fs::rename(tmp, &self.target)?;
            self.tmp = None;
        }
        Ok(())
    }

    fn writer(&mut self) -> &mut BufWriter<File> {
        self.file
            .as_mut()
            .expect("an uncommitted output has its file")
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer().write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer().write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // Close before removing (Windows cannot remove an open file).
        drop(self.file.take());
        if let Some(tmp) = &self.tmp {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Write `bytes` to `path` whole or not at all (see [`Output`]).
pub fn write_whole(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut out = Output::create(path)?;
    out.write_all(bytes)?;
    out.commit()
}

/// Sync `f` to disk and close it (before the rename over the target). A function rather than
/// `drop(f)`: on wasm32 a `File` has nothing to drop, and clippy flags the `drop`.
fn sync_and_close(f: File) -> io::Result<()> {
    f.sync_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("wallwheel-files-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn listing(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn an_output_dropped_before_commit_leaves_the_old_file_whole() {
        let d = dir("drop");
        let p = d.join("out.csv");
        std::fs::write(&p, "old contents\n").unwrap();
        {
            let mut o = Output::create(&p).unwrap();
            o.write_all(b"half of the new").unwrap();
            // Dropped: an error happened.
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old contents\n");
        assert_eq!(listing(&d), ["out.csv"], "the temporary file is removed");
        let mut o = Output::create(&p).unwrap();
        o.write_all(b"new\n").unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new\n");
        assert_eq!(listing(&d), ["out.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_output_into_a_missing_folder_or_onto_a_folder_fails_at_create() {
        let d = dir("bad");
        assert!(Output::create(&d.join("nope/out.csv")).is_err());
        let e = Output::create(&d).err().unwrap();
        assert!(e.to_string().contains("folder"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn links_are_followed_and_hard_links_are_the_same_file() {
        let d = dir("links");
        let real = d.join("real.csv");
        std::fs::write(&real, "x").unwrap();
        let soft = d.join("soft.csv");
        std::os::unix::fs::symlink(&real, &soft).unwrap();
        let hard = d.join("hard.csv");
        std::fs::hard_link(&real, &hard).unwrap();
        assert!(same_file(&real, &soft) && same_file(&real, &hard));
        assert!(same_file(&real, &d.join(".").join("real.csv")));
        assert!(!same_file(&real, &d.join("other.csv")));
        // Writing through the symbolic link updates its target; the link stays a link.
        write_whole(&soft, b"through the link").unwrap();
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "through the link");
        assert!(std::fs::symlink_metadata(&soft)
            .unwrap()
            .file_type()
            .is_symlink());
        let dangling = d.join("dangling.csv");
        std::os::unix::fs::symlink(d.join("missing.csv"), &dangling).unwrap();
        assert!(Output::create(&dangling).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn an_endless_input_is_refused_after_the_cap() {
        match read_capped(Path::new("/dev/zero"), 1000) {
            Err(ReadError::TooLarge { cap: 1000 }) => {}
            other => panic!("{other:?}"),
        }
        let d = dir("cap");
        let p = d.join("big.toml");
        std::fs::write(&p, vec![b'#'; 2000]).unwrap();
        assert!(matches!(
            read_capped(&p, 1999),
            Err(ReadError::TooLarge { .. })
        ));
        assert_eq!(read_capped(&p, 2000).unwrap().len(), 2000);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_in_place() {
        // Not committed: even if this broke, nothing would be renamed over /dev/null.
        let o = Output::create(Path::new("/dev/null")).unwrap();
        assert!(
            o.tmp.is_none(),
            "a device is written in place, not replaced"
        );
        assert_eq!(o.target(), Path::new("/dev/null"));
    }
}
