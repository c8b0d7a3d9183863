//! The mode of files written through `abtf_core::atomic_file`: a new file gets `0o666 & !umask`, as
//! `File::create` would give it, and an overwritten file keeps its own mode, under umask 022 and 077.
//!
//! This binary sets the process umask, so it holds exactly one test function: no other test of the
//! same process creates files while the umask is changed.

#![cfg(unix)]

use abtf_core::atomic_file::{write_atomic, AtomicFile};
use abtf_core::{AngleGrid, LinearImage, WriteOptions};
use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;

fn mode(path: &Path) -> u32 {
    std::fs::symlink_metadata(path)
        .unwrap()
        .permissions()
        .mode()
        & 0o7777
}

fn set_umask(mask: u32) -> u32 {
    // SAFETY: umask only swaps the process's file-creation mask; this binary's one test is the only
    // thread creating files.
    unsafe { libc::umask(mask as libc::mode_t) as u32 }
}

#[test]
fn new_files_honour_the_umask_and_overwritten_files_keep_their_mode() {
    let before = set_umask(0o022);
    let dir = tempfile::tempdir().unwrap();
    for (umask, new_mode) in [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)] {
        set_umask(umask);
        let sub = dir.path().join(format!("umask-{umask:03o}"));
        std::fs::create_dir(&sub).unwrap();

        // A new file, through write_atomic and through AtomicFile (the temporary file has the final
        // mode before any byte is written).
        let json = sub.join("session.json");
        write_atomic(&json, b"{}").unwrap();
        assert_eq!(mode(&json), new_mode, "umask {umask:03o}: session.json");
        let png = sub.join("frame.png");
        let mut f = AtomicFile::create(&png).unwrap();
        assert_eq!(
            mode(f.temp_path()),
            new_mode,
            "umask {umask:03o}: temporary"
        );
        f.file().write_all(b"png").unwrap();
        f.commit().unwrap();
        assert_eq!(mode(&png), new_mode, "umask {umask:03o}: frame.png");

        // A material, through the writer.
        let grid = AngleGrid::uniform(2, 2).unwrap();
        let layers: Vec<_> = (0..grid.measured_node_count())
            .map(|_| LinearImage::filled(2, 2, [0.5, 0.5, 0.5, 1.0]))
            .collect();
        let material = sub.join("m.abtf");
        abtf_core::write_material(&material, grid, &layers, WriteOptions::default()).unwrap();
        assert_eq!(mode(&material), new_mode, "umask {umask:03o}: material");

        // Overwriting keeps the old mode, wider or narrower than the umask's.
        for old in [0o644, 0o600, 0o640, 0o666] {
            std::fs::set_permissions(&json, std::fs::Permissions::from_mode(old)).unwrap();
            write_atomic(&json, b"[]").unwrap();
            assert_eq!(mode(&json), old, "umask {umask:03o}: overwriting {old:o}");
            assert_eq!(std::fs::read(&json).unwrap(), b"[]");
        }

        // A symlink at the target is replaced, and its target's mode is not taken.
        let victim = sub.join("victim");
        std::fs::write(&victim, b"keep").unwrap();
        std::fs::set_permissions(&victim, std::fs::Permissions::from_mode(0o604)).unwrap();
        let link = sub.join("calibration.json");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        write_atomic(&link, b"{}").unwrap();
        assert!(!std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(mode(&link), new_mode, "umask {umask:03o}: replaced symlink");
        assert_eq!(mode(&victim), 0o604);
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    }
    set_umask(before);
}
