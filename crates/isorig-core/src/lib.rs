//! isorig-core: pose-independent skeleton extraction from a human triangle mesh.
//!
//! Three entry points, over one [`Input`] (OBJ bytes or arrays) and one
//! [`Options`]: [`extract`] (the named skeleton), [`rig`] (the skeleton, skin
//! weights and a rigged GLB) and [`bind`] (skin weights and a GLB for joints
//! the caller gives). Each has a `_with` form that takes a clock and a
//! progress callback.
//!
//! The stages are modules, in the order they run: [`mesh`] (load, weld,
//! clean) → [`surfaces`] (the working surfaces tried, in order; the solid
//! proxy of [`volume`]; [`contacts`] cuts open the loops a hand resting on
//! the body makes) → [`geodesic`] → [`features`] (five extremities, left and
//! right) → [`isolines`] → [`centreline`] (with [`fused`] for legs pressed
//! together) → [`limbs`] (limb joints by the method's rules) → [`skeleton`]
//! → [`skin`] → [`rig`] → [`gltf`]. [`pipeline`] runs them on each surface
//! the search tries and times them; [`debug`] keeps what the viewer draws;
//! [`options`] holds every setting, with its range, in one place.
//! [`mannequin`] builds procedural test humans with known joints.
//!
//! The crate knows nothing of files or the web: it takes bytes or arrays and
//! returns plain data.

pub mod centreline;
pub mod contacts;
pub mod debug;
pub mod error;
pub mod features;
pub mod fused;
pub mod geodesic;
pub mod gltf;
pub mod input;
pub mod isolines;
pub mod limbs;
pub mod mannequin;
pub mod mesh;
pub mod options;
pub mod pipeline;
pub mod rig;
pub mod roles;
pub mod skeleton;
pub mod skin;
pub mod surfaces;
pub mod volume;
pub mod voxel;

pub use error::{Error, Refusal};
pub use input::Input;
pub use mesh::TriMesh;
pub use options::{GivenEnds, Options};
pub use pipeline::{Clock, Extraction};
pub use rig::{bind_arrays, bind_obj, Bound, Rigged};

use glam::DVec3;

/// The named skeleton of a human mesh.
pub fn extract(input: Input, options: &Options) -> Result<Extraction, Error> {
    let clock = pipeline::native_clock();
    extract_with(input, options, &clock, &mut |_| {})
}

/// [`extract`] with a caller's clock (milliseconds; `std::time` is not there
/// in wasm) and a progress callback told the name of each stage as it starts
/// ([`pipeline::STAGES`]).
pub fn extract_with(
    input: Input,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    pipeline::extract(input, options, clock, progress)
}

/// [`extract_with`] on a mesh the caller has loaded ([`input::load_obj`],
/// [`input::load_arrays`]) and keeps: a viewer shows the mesh the core read,
/// so what is shown is what was rigged. The load time is the caller's to
/// report; `progress` hears the stages after `load`.
pub fn extract_loaded_with(
    loaded: &input::LoadedMesh,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Extraction, Error> {
    pipeline::extract_from_loaded(loaded, options, clock, progress)
}

/// The skeleton, skin weights and a rigged GLB of a human mesh.
pub fn rig(input: Input, options: &Options) -> Result<Rigged, Error> {
    let clock = pipeline::native_clock();
    rig_with(input, options, &clock, &mut |_| {})
}

/// [`rig`] with a caller's clock and a progress callback: the skeleton's
/// stages, then `weights` and `export`.
pub fn rig_with(
    input: Input,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
) -> Result<Rigged, Error> {
    rig::rig(input, options, clock, progress)
}

/// [`rig_with`] on a mesh the caller has loaded
/// ([`input::ReadObj::clean_with_uvs`]), with its texture coordinates and
/// its materials ([`input::resolve_materials`], one primitive each), up to
/// the file: the caller can let the file's bytes go first, and stream the
/// GLB to its destination ([`rig::Binding::glb`]). `start` is the clock's
/// reading when loading began, for the timings.
pub fn rig_loaded_with(
    loaded: &input::LoadedMesh,
    uvs: Option<&input::TexCoords>,
    materials: Option<input::Materials>,
    options: &Options,
    clock: Clock,
    progress: &mut dyn FnMut(&str),
    start: f64,
) -> Result<rig::Unwritten, Error> {
    rig::rig_loaded_unwritten(loaded, uvs, materials, options, clock, progress, start)
}

/// Skin weights and a rigged GLB for joints the caller gives (22 canonical
/// joints in [`skeleton::JOINT_NAMES`] order, the input's frame): an edited or
/// imported skeleton.
pub fn bind(input: Input, joints: &[DVec3; 22], options: &Options) -> Result<Bound, Error> {
    rig::bind(input, joints, options)
}
