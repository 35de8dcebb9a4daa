//! Multi-core slice driver (feature `rayon`; stub, being written).
