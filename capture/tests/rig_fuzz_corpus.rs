//! Replays the rig fuzz target's seeds (capture/fuzz/seeds/rig_reply) and every input it ever found a
//! problem with (capture/tests/corpus_rig) through the same oracle, so a fixed bug stays fixed.

mod rig_support;

#[test]
fn every_seed_and_regression_input_passes_the_reply_oracle() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for dir in ["fuzz/seeds/rig_reply", "tests/corpus_rig"] {
        let mut paths: Vec<_> = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{dir}: {e}"))
            .map(|e| e.unwrap().path())
            .collect();
        paths.sort();
        for p in paths {
            let data = std::fs::read(&p).unwrap();
            rig_support::reply_oracle::exercise(&data);
            n += 1;
        }
    }
    assert!(n >= 10, "only {n} inputs replayed");
}
