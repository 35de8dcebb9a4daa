//! The benchmark scenarios and their deterministic vertex generator (stub, being written).
