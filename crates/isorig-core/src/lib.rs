//! isorig-core: pose-independent skeleton extraction from a human triangle mesh.
//!
//! The pipeline reads as the module list, in the order it runs:
//! [`mesh`] (load, weld, clean) → [`volume`] (a watertight working surface for
//! many-piece inputs; [`contacts`] cuts open the loops a hand resting on the
//! body makes) → [`geodesic`] → [`features`] (five extremities, left and
//! right) → [`isolines`] → [`centreline`] (with [`fused`] for legs pressed
//! together) → [`joints`] → [`skeleton`]; [`pipeline`]
//! runs them in order and times each stage. [`mannequin`] builds procedural test
//! humans with known joints.
//!
//! The crate knows nothing of files or the web: it takes bytes or arrays and
//! returns plain data.

pub mod centreline;
pub mod contacts;
pub mod error;
pub mod features;
pub mod fused;
pub mod geodesic;
pub mod gltf;
pub mod input;
pub mod isolines;
pub mod joints;
pub mod mannequin;
pub mod mesh;
pub mod pipeline;
pub mod skeleton;
pub mod skin;
pub mod volume;
pub mod voxel;

pub use error::Error;
pub use mesh::TriMesh;
