//! Where the mesh lies and how large it is: coordinates far from the origin
//! are re-centred in double precision before single precision rounds them,
//! and a mesh too large or too small for the single precision the stages
//! compute in is refused with its size.

use crate::Error;
use glam::{DVec3, Vec3};

/// Seam duplicates closer than this share of the bounding box diagonal are
/// welded (see [`super::clean`]).
pub(super) const WELD_SHARE: f32 = 1e-6;

/// The sizes (bounding box diagonal, in the file's units) the stages rig
/// reliably. Measured on a bench figure (1.8 units tall) scaled by powers of
/// ten: the skeleton scaled back stays the same from 1e-9 to 1e9.5 times,
/// drifts by 3 % of the height at 1e10 and falls apart at 1e11 and at 1e-10
/// (no faces below 1e-10.5); these limits keep three decades inside both
/// ends, and span every unit a human is modelled in (kilometres to
/// micrometres).
pub const MIN_SIZE: f64 = 1e-6;
pub const MAX_SIZE: f64 = 1e7;

/// The point to re-centre on, or zero when the mesh lies close enough to the
/// origin: single precision spaces its values farther apart the larger they
/// are, and once that spacing at the mesh's farthest coordinate exceeds the
/// weld tolerance the file's coordinates would be rounded into seams and
/// steps (about 8 times the diagonal away from the origin). Bench figures lie
/// within one diagonal of the origin and are left as they are.
pub(super) fn origin_for(lo: DVec3, hi: DVec3) -> DVec3 {
    let far = lo.abs().max(hi.abs()).max_element();
    let diagonal = (hi - lo).length();
    let single = far as f32;
    let spacing = f32::from_bits(single.to_bits() + 1) - single;
    if !spacing.is_finite() || spacing as f64 > WELD_SHARE as f64 * diagonal {
        (lo + hi) * 0.5
    } else {
        DVec3::ZERO
    }
}

/// A position of the stages (single precision, re-centred on `origin`) in
/// the input's frame, in double precision. With no re-centring each value is
/// the shortest decimal that reads back as the single-precision one, so a
/// file written from it shows `0.1`, not `0.10000000149011612`.
pub fn in_input_frame(p: Vec3, origin: DVec3) -> [f64; 3] {
    let shortest = |x: f32| x.to_string().parse::<f64>().unwrap_or(x as f64);
    [
        origin.x + shortest(p.x),
        origin.y + shortest(p.y),
        origin.z + shortest(p.z),
    ]
}

/// A position in the input's frame (double precision) in the frame of the
/// stages, re-centred on `origin`.
pub fn in_mesh_frame(p: DVec3, origin: DVec3) -> Vec3 {
    (p - origin).as_vec3()
}

/// Refuse a mesh whose bounding box diagonal is outside [`MIN_SIZE`],
/// [`MAX_SIZE`]; `farthest` names the vertex with the largest coordinate
/// (1-based number, position in the file's frame), the likely stray one. A
/// mesh with no extent at all is left to the caller ("all vertices are at
/// one point").
pub(super) fn check_size(
    diagonal: f64,
    farthest: impl FnOnce() -> (usize, DVec3),
) -> Result<(), Error> {
    if diagonal > MAX_SIZE || diagonal.is_nan() {
        let (number, p) = farthest();
        return Err(Error::OutOfRange(format!(
            "it spans {diagonal:.1e} units (vertex {number} lies at {:.3e}, {:.3e}, {:.3e}), more than the {MAX_SIZE:.0e} that single precision rigs reliably: scale it down, or remove stray vertices",
            p.x, p.y, p.z
        )));
    }
    if diagonal > 0.0 && diagonal < MIN_SIZE {
        return Err(Error::OutOfRange(format!(
            "it spans only {diagonal:.1e} units, less than the {MIN_SIZE:.0e} that single precision rigs reliably: scale it up"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_meshes_far_from_their_size_are_re_centred() {
        let human = |offset: f64| {
            let lo = DVec3::new(-0.3, 0.0, -0.2) + offset;
            (lo, lo + DVec3::new(0.6, 1.8, 0.4))
        };
        for offset in [0.0, -1.0, 5.0] {
            let (lo, hi) = human(offset);
            assert_eq!(origin_for(lo, hi), DVec3::ZERO, "{offset}");
        }
        for offset in [100.0, 1e7, -1e12] {
            let (lo, hi) = human(offset);
            assert_eq!(origin_for(lo, hi), (lo + hi) * 0.5, "{offset}");
        }
        // Huge, but as large as it is far: no re-centring helps.
        let big = DVec3::splat(1e30);
        assert_eq!(origin_for(-big, big), DVec3::ZERO);
    }

    #[test]
    fn sizes_out_of_range_are_refused_with_the_farthest_vertex() {
        let far = || (7, DVec3::new(3e38, 0.0, 0.0));
        assert_eq!(check_size(1.8, far), Ok(()));
        assert_eq!(check_size(0.0, far), Ok(()));
        let Err(Error::OutOfRange(why)) = check_size(3e38, far) else {
            panic!("a huge mesh passed");
        };
        assert!(
            why.contains("vertex 7") && why.contains("scale it down"),
            "{why}"
        );
        let Err(Error::OutOfRange(why)) = check_size(1e-9, far) else {
            panic!("a tiny mesh passed");
        };
        assert!(why.contains("scale it up"), "{why}");
    }
}
