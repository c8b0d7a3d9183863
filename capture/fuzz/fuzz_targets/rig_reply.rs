//! Fuzz target: bytes from a rig controller through everything the host parses (the line assembler,
//! both framings, replies, fields, IDENTIFY/STATUS numbers, the client's reply handling). The oracle is
//! shared with the regression replay test, capture/tests/rig_fuzz_corpus.rs.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/rig_support/reply_oracle.rs"]
mod reply_oracle;

fuzz_target!(|data: &[u8]| reply_oracle::exercise(data));
