//! The one way an output file is written: into an unpredictable temporary file created next to the
//! target (`tempfile`'s `NamedTempFile::new_in`, opened with `O_EXCL`, so it never follows a planted
//! symlink and two writers never share it), synced, renamed over the target, then the folder synced so
//! the rename survives a power cut. Whatever goes wrong before [`AtomicFile::commit`], the temporary file
//! is removed and the target keeps its old content; a symlink at the target is replaced, not followed.
//!
//! Permissions (Unix): a new file gets the mode `File::create` would give it, `0o666 & !umask` (not
//! `tempfile`'s private `0o600`); overwriting a regular file keeps that file's permission bits
//! (`0o777`; set-id and sticky bits are dropped, as a write by a non-root user drops them too). The
//! owner is the writer's, as with any new file. A symlink at the target is not followed for its mode
//! either: the new file gets the new-file mode. On other platforms the platform's defaults apply.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A file being written; it appears under its final name only on [`AtomicFile::commit`]. Dropping it
/// uncommitted deletes the temporary file.
pub struct AtomicFile {
    target: PathBuf,
    tmp: NamedTempFile,
}

impl AtomicFile {
    /// Starts writing `target`: creates a fresh temporary file in the target's folder, with the mode
    /// the committed file will have (see the [module](self) documentation).
    pub fn create(target: impl AsRef<Path>) -> Result<AtomicFile> {
        let target = target.as_ref().to_path_buf();
        if target.file_name().is_none() {
            return Err(Error::invalid(format!(
                "{} is not a file path",
                target.display()
            )));
        }
        let dir = folder_of(&target);
        let cannot_create = |e| {
            Error::io(
                format!(
                    "cannot create a temporary file in {} for {}",
                    dir.display(),
                    target.display()
                ),
                e,
            )
        };
        let mut builder = tempfile::Builder::new();
        builder.prefix(".abtf-").suffix(".tmp");
        #[cfg(unix)]
        let kept = {
            use std::os::unix::fs::PermissionsExt;
            // Created as `File::create` would (the kernel applies the umask): never wider than the
            // final mode, which an overwritten file's mode then replaces exactly (`fchmod`, no umask).
            builder.permissions(std::fs::Permissions::from_mode(0o666));
            existing_mode(&target)
        };
        let tmp = builder.tempfile_in(dir).map_err(cannot_create)?;
        #[cfg(unix)]
        if let Some(mode) = kept {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(mode))
                .map_err(|e| {
                    Error::io(
                        format!(
                            "cannot give {} the mode {mode:o} of {}",
                            tmp.path().display(),
                            target.display()
                        ),
                        e,
                    )
                })?;
        }
        Ok(AtomicFile { target, tmp })
    }

    /// The open temporary file (read + write, positioned where the last write left it).
    pub fn file(&mut self) -> &mut File {
        self.tmp.as_file_mut()
    }

    /// The temporary file's path (for error messages).
    pub fn temp_path(&self) -> &Path {
        self.tmp.path()
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// An I/O error while writing, naming the target.
    pub fn io_error(&self, e: std::io::Error) -> Error {
        Error::io(format!("writing {}", self.target.display()), e)
    }

    /// Syncs the data, renames the temporary file over the target and syncs the folder.
    pub fn commit(self) -> Result<()> {
        self.tmp
            .as_file()
            .sync_all()
            .map_err(|e| Error::io(format!("syncing {}", self.target.display()), e))?;
        let target = self.target;
        self.tmp.persist(&target).map_err(|e| {
            Error::io(
                format!(
                    "cannot rename {} to {}",
                    e.file.path().display(),
                    target.display()
                ),
                e.error,
            )
        })?;
        sync_folder(folder_of(&target))
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    let res = f.file().write_all(bytes);
    res.map_err(|e| f.io_error(e))?;
    f.commit()
}

/// The permission bits of the regular file at `target`, which an overwrite keeps; `None` when there is
/// none (absent, a symlink — not followed —, or anything else), which gives a new file's mode.
#[cfg(unix)]
fn existing_mode(target: &Path) -> Option<u32> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::symlink_metadata(target)
        .ok()
        .filter(|m| m.file_type().is_file())
        .map(|m| m.permissions().mode() & 0o777)
}

/// The folder a relative or absolute file path lives in (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Makes a rename in `dir` durable. Unix syncs the folder; Windows cannot open a folder as a file (and
/// `MoveFileEx`, which `persist` uses, is already durable once it returns).
fn sync_folder(dir: &Path) -> Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| Error::io(format!("syncing the folder {}", dir.display()), e))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_committed_file_has_the_bytes_and_no_temporary_file_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        write_atomic(&p, b"{}").unwrap();
        write_atomic(&p, b"[1]").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"[1]");
        assert_eq!(names(dir.path()), ["out.json"]);
    }

    #[test]
    fn an_uncommitted_file_leaves_the_target_as_it_was_and_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        std::fs::write(&p, b"old").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.file().write_all(b"new, but never committed").unwrap();
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["out.bin"]);
    }

    #[test]
    fn a_missing_folder_is_an_io_error_naming_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/folder/out.png");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        assert!(e.to_string().contains("out.png"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_at_the_target_is_replaced_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, b"keep me").unwrap();
        let p = dir.path().join("out.abtf");
        std::os::unix::fs::symlink(&victim, &p).unwrap();
        write_atomic(&p, b"written").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
        assert!(!std::fs::symlink_metadata(&p).unwrap().is_symlink());
        assert_eq!(std::fs::read(&p).unwrap(), b"written");
    }

    /// Overwriting keeps the old file's permission bits exactly, whatever the umask (the kept mode is
    /// set with `fchmod`, which the umask does not touch); set-id bits are not carried over. The
    /// new-file mode under a given umask is tested in `tests/atomic_file_mode.rs`, a binary of its own
    /// because it sets the process umask.
    #[cfg(unix)]
    #[test]
    fn an_overwritten_file_keeps_its_mode() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        for (mode, kept) in [
            (0o644, 0o644),
            (0o600, 0o600),
            (0o664, 0o664),
            (0o640, 0o640),
            (0o755, 0o755),
            (0o4755, 0o755),
        ] {
            std::fs::write(&p, b"old").unwrap();
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode)).unwrap();
            write_atomic(&p, b"new").unwrap();
            let got = std::fs::metadata(&p).unwrap().permissions().mode() & 0o7777;
            assert_eq!(got, kept, "{mode:o} became {got:o}");
            assert_eq!(std::fs::read(&p).unwrap(), b"new");
        }
        // The temporary file has the final mode from the start, before any byte is written.
        let f = AtomicFile::create(&p).unwrap();
        let tmp = std::fs::metadata(f.temp_path())
            .unwrap()
            .permissions()
            .mode()
            & 0o7777;
        assert_eq!(tmp, 0o755);
        assert_eq!(names(dir.path()).len(), 2);
    }

    #[test]
    fn two_writers_to_one_path_do_not_share_a_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        let mut a = AtomicFile::create(&p).unwrap();
        let mut b = AtomicFile::create(&p).unwrap();
        assert_ne!(a.temp_path(), b.temp_path());
        a.file().write_all(b"aaaa").unwrap();
        b.file().write_all(b"bb").unwrap();
        a.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"aaaa");
        b.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"bb");
        assert_eq!(names(dir.path()), ["out.bin"]);
    }
}
