//! OBJ parsing (with tobj): polygons triangulated, texture coordinates kept
//! per triangle corner, oversized and binary files refused before parsing.

use super::LoadLimits;
use crate::{Error, TriMesh};
use glam::Vec3;

/// Texture coordinates of a parsed OBJ. OBJ indexes them apart from the
/// positions (`f v/vt`), so one vertex can carry different coordinates on
/// different faces (a UV seam): they are kept per triangle corner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TexCoords {
    /// The coordinates as in the file (`vt u v`; v grows upwards).
    pub uvs: Vec<[f32; 2]>,
    /// For each triangle of the parsed mesh (same order), the `uvs` index of
    /// each corner.
    pub triangles: Vec<[u32; 3]>,
}

/// Parse OBJ bytes. Polygons are triangulated; points and lines are ignored.
pub fn parse_obj(bytes: &[u8], limits: LoadLimits) -> Result<TriMesh, Error> {
    parse_obj_inner(bytes, limits, false).map(|(mesh, _)| mesh)
}

/// [`parse_obj`], also returning the texture coordinates when the file has any
/// (`None` otherwise). The mesh is the same as [`parse_obj`]'s.
pub fn parse_obj_with_uvs(
    bytes: &[u8],
    limits: LoadLimits,
) -> Result<(TriMesh, Option<TexCoords>), Error> {
    parse_obj_inner(bytes, limits, true)
}

fn parse_obj_inner(
    bytes: &[u8],
    limits: LoadLimits,
    want_uvs: bool,
) -> Result<(TriMesh, Option<TexCoords>), Error> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(Error::EmptyInput);
    }
    // A cheap pre-scan: refuse binary data and oversized files before the parser
    // allocates for them.
    if bytes.contains(&0) {
        return Err(Error::NotObj("it contains binary data".into()));
    }
    let (mut v_lines, mut f_lines) = (0usize, 0usize);
    for line in bytes.split(|&b| b == b'\n') {
        let line = line.trim_ascii_start();
        if line.starts_with(b"v ") || line.starts_with(b"v\t") {
            v_lines += 1;
        } else if line.starts_with(b"f ") || line.starts_with(b"f\t") {
            f_lines += 1;
        }
    }
    if v_lines == 0 {
        return Err(Error::NotObj("it has no vertex ('v') lines".into()));
    }
    if v_lines > limits.max_vertices {
        return Err(Error::TooLarge {
            what: "vertices",
            count: v_lines,
            limit: limits.max_vertices,
        });
    }
    if f_lines == 0 {
        return Err(Error::NoFaces);
    }
    if f_lines > limits.max_faces {
        return Err(Error::TooLarge {
            what: "faces",
            count: f_lines,
            limit: limits.max_faces,
        });
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| match e {
        tobj::LoadError::FaceVertexOutOfBounds => {
            Error::BadIndex("a face index is out of range".into())
        }
        tobj::LoadError::ReadError => Error::NotObj("it is not valid UTF-8 text".into()),
        other => Error::NotObj(other.to_string()),
    })?;
    let mut mesh = TriMesh::default();
    // tobj gives every group the file's texture coordinates when there are any,
    // or none to any group; a group whose corners do not line up gets (0, 0).
    let has_uvs = want_uvs && models.iter().any(|m| !m.mesh.texcoords.is_empty());
    let mut uvs = TexCoords::default();
    for model in &models {
        let base = mesh.positions.len() as u32;
        let m = &model.mesh;
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        mesh.triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|c| [c[0] + base, c[1] + base, c[2] + base]),
        );
        if has_uvs {
            let uv_base = uvs.uvs.len() as u32;
            let count = (m.texcoords.len() / 2) as u32;
            let corners_ok = m.texcoord_indices.len() == m.indices.len()
                && m.texcoord_indices.iter().all(|&i| i < count);
            if corners_ok {
                uvs.uvs
                    .extend(m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]));
                uvs.triangles.extend(
                    m.texcoord_indices
                        .chunks_exact(3)
                        .map(|c| [c[0] + uv_base, c[1] + uv_base, c[2] + uv_base]),
                );
            } else {
                uvs.uvs.push([0.0, 0.0]);
                uvs.triangles
                    .extend(m.indices.chunks_exact(3).map(|_| [uv_base; 3]));
            }
        }
    }
    mesh.validate()?;
    if mesh.triangles.is_empty() {
        return Err(Error::NoFaces);
    }
    Ok((mesh, has_uvs.then_some(uvs)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_inputs_get_their_own_errors() {
        let limits = LoadLimits::default();
        assert_eq!(parse_obj(b"", limits), Err(Error::EmptyInput));
        assert_eq!(parse_obj(b"  \n", limits), Err(Error::EmptyInput));
        assert!(matches!(
            parse_obj(b"hello world\n", limits),
            Err(Error::NotObj(_))
        ));
        assert!(matches!(
            parse_obj(&[0x89, b'P', b'N', b'G', 0, 1, 2], limits),
            Err(Error::NotObj(_))
        ));
        assert_eq!(
            parse_obj(b"v 0 0 0\nv 1 0 0\n", limits),
            Err(Error::NoFaces)
        );
        assert_eq!(
            parse_obj(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", limits),
            Err(Error::NonFiniteVertex(2))
        );
        assert_eq!(
            parse_obj(b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", limits),
            Err(Error::NonFiniteVertex(2))
        );
        assert!(matches!(
            parse_obj(b"v 0 0 0\nv 1 0 0\nf 1 2 7\n", limits),
            Err(Error::BadIndex(_))
        ));
        let small = LoadLimits {
            max_vertices: 2,
            max_faces: 10,
        };
        assert!(matches!(
            parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", small),
            Err(Error::TooLarge { .. })
        ));
    }
}
