//! Public proptest strategies for lighting states and points (feature `proptest`; stub,
//! being written).
