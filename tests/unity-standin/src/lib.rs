//! Test-only stand-in for Unity (being written).
