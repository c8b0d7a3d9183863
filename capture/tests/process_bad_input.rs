//! `abtf process` on bad input fails with an error that names the problem, and leaves no output
//! file (nor a temporary or scratch file) behind.

mod process_support;

use abtf_capture::process::{process, ProcessOptions};
use abtf_capture::session::ScheduleRoi;
use process_support::{simulate, Setup};
use std::path::Path;

/// Runs process into a fresh output folder; returns the error chain and checks the folder is empty.
fn fails(session: &Path) -> String {
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("out.abtf");
    let err = process(&ProcessOptions::new(session, &out))
        .unwrap_err()
        .chain();
    eprintln!("error: {err}");
    let left: Vec<_> = std::fs::read_dir(out_dir.path()).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?} ({err})");
    err
}

fn session() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s");
    simulate(&s, &Setup::small());
    (dir, s)
}

#[test]
fn a_missing_frame_file_is_named() {
    let (_d, s) = session();
    std::fs::remove_file(s.join("frames/000011.png")).unwrap();
    let err = fails(&s);
    assert!(err.contains("frame 11") && err.contains("missing"), "{err}");
}

#[test]
fn a_session_without_some_scheduled_frames_is_incomplete_naming_the_first() {
    let (_d, s) = session();
    let journal = std::fs::read_to_string(s.join("journal.csv")).unwrap();
    let cut: Vec<&str> = journal.lines().take(journal.lines().count() - 1).collect();
    std::fs::write(s.join("journal.csv"), cut.join("\n") + "\n").unwrap();
    let err = fails(&s);
    assert!(
        err.contains("incomplete") && err.contains("rotation 2") && err.contains("LED 5"),
        "{err}"
    );
}

#[test]
fn a_corrupt_frame_is_named() {
    let (_d, s) = session();
    // Truncated in the middle of its pixel data: the header still reads, decoding fails.
    let path = s.join("frames/000010.png");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = fails(&s);
    assert!(err.contains("frame 10"), "{err}");
    // Garbage from the start: caught by the header check before anything is written.
    std::fs::write(&path, b"not a png at all").unwrap();
    let err = fails(&s);
    assert!(
        err.contains("frame 10") && err.contains("not a readable PNG"),
        "{err}"
    );
}

#[test]
fn an_empty_frame_file_is_named() {
    let (_d, s) = session();
    for (index, file) in [(0, "000000.png"), (10, "000010.png")] {
        let path = s.join("frames").join(file);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, b"").unwrap();
        let err = fails(&s);
        assert!(
            err.contains(&format!("frame {index}")) && err.contains(file),
            "{err}"
        );
        std::fs::write(&path, bytes).unwrap();
    }
}

#[test]
fn a_roi_outside_a_rotated_frame_says_by_how_many_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s");
    let mut setup = Setup::small();
    // The whole frame: its corners leave the frame as soon as the table turns.
    setup.roi = ScheduleRoi {
        x: 0,
        y: 0,
        width: 128,
        height: 128,
    };
    simulate(&s, &setup);
    let err = fails(&s);
    assert!(
        err.contains("ROI") && err.contains("px outside") && err.contains("rotation 1"),
        "{err}"
    );
}

#[test]
fn a_journal_from_another_schedule_is_refused() {
    let (_d, s) = session();
    let other = tempfile::tempdir().unwrap();
    let mut setup = Setup::small();
    setup.table_deg = vec![0.0, 90.0, 180.0];
    simulate(other.path(), &setup);
    std::fs::copy(other.path().join("journal.csv"), s.join("journal.csv")).unwrap();
    let err = fails(&s);
    assert!(err.contains("another schedule"), "{err}");
}

#[test]
fn an_edited_schedule_is_refused_because_its_hash_no_longer_matches() {
    let (_d, s) = session();
    let text = std::fs::read_to_string(s.join("session.json")).unwrap();
    std::fs::write(
        s.join("session.json"),
        text.replace("\"dark_frames\": 4", "\"dark_frames\": 3"),
    )
    .unwrap();
    let err = fails(&s);
    assert!(
        err.contains("hash") && err.contains("another schedule"),
        "{err}"
    );
}

#[test]
fn a_journal_line_that_disagrees_with_the_schedule_is_named() {
    let (_d, s) = session();
    let journal = std::fs::read_to_string(s.join("journal.csv")).unwrap();
    // Rotation 1 is commanded to 120° in the schedule; claim 100°.
    let edited = journal.replacen(",1,0,120,", ",1,0,100,", 1);
    assert_ne!(edited, journal);
    std::fs::write(s.join("journal.csv"), edited).unwrap();
    let err = fails(&s);
    assert!(
        err.contains("commanded to 100") && err.contains("another schedule"),
        "{err}"
    );
}

#[test]
fn a_folder_that_is_not_a_session_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let err = fails(&dir.path().join("nothing"));
    assert!(err.contains("not a session folder"), "{err}");
    let err = fails(dir.path());
    assert!(err.contains("session.json"), "{err}");
}
