//! Geometry that the fluid and the wall components share, so that both are packaged on the
//! same nodes. For now: the axial grid of a straight 1D tube.

pub mod axial;
