//! Compute harness for shaders/abtf.hlsl (being written).
