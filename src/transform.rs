//! The vertex front end: object-space input through modelview and normal matrices (stub,
//! being written).
