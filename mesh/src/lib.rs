//! Geometry that the fluid and the wall components share, so that both are packaged on the
//! same nodes: the axial grid of 1D tubes; tetrahedral meshes of tubes swept along a
//! centreline, with named regions and the wall's node order; meshes read from Gmsh and SimVascular; the mesh
//! every component uses, whatever made it, with its sections and rings; the one mesh file a scene's
//! components share; quality; VTU output.

pub mod axial;
pub mod geometry;
pub mod gmsh;
pub mod imported;
pub mod quality;
pub mod section;
pub mod shared;
pub mod simvascular;
pub mod tube;
pub mod vessel;
pub mod vtk_xml;
pub mod vtu;
