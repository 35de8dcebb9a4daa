//! Verification: compare another implementation's colors or terms against the reference
//! path under the crate's tolerance rules (stub, being written).
