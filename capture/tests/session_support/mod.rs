//! Comparing session folders in the scan tests: what a resume could get wrong, file by file.
#![allow(dead_code)]

use std::path::Path;

/// Everything a session holds that a resume could get wrong: the schedule, the journal, every journaled
/// frame, and that no frame file is left over beside them.
pub fn session_contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let journal = std::fs::read_to_string(dir.join("journal.csv")).unwrap();
    let mut files = vec!["session.json".to_string(), "journal.csv".to_string()];
    let mut indices = Vec::new();
    for line in journal.lines().skip(2) {
        let cols: Vec<&str> = line.split(',').collect();
        indices.push(cols[0].parse::<u64>().unwrap());
        files.push(cols[7].to_string());
    }
    let expect: Vec<u64> = (0..indices.len() as u64).collect();
    assert_eq!(indices, expect, "every frame once, in order");
    let on_disk = std::fs::read_dir(dir.join("frames"))
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            !n.to_string_lossy().starts_with('.')
        })
        .count();
    assert_eq!(on_disk, indices.len(), "frame files beside the journal");
    files
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(dir.join(&f)).unwrap();
            (f, bytes)
        })
        .collect()
}

pub fn assert_same_session(a: &Path, b: &Path) {
    let (x, y) = (session_contents(a), session_contents(b));
    assert_eq!(x.len(), y.len());
    for ((fa, ba), (fb, bb)) in x.iter().zip(&y) {
        assert_eq!(fa, fb);
        assert!(
            ba == bb,
            "{fa} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Frames journaled so far in the session at `dir` (0 when it has no journal yet).
pub fn journaled(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("journal.csv"))
        .map(|j| j.lines().count().saturating_sub(2))
        .unwrap_or(0)
}
