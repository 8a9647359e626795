use super::*;
use glam::Vec3;

/// The reader before this one (tobj, as the crate called it), kept as the
/// reference for the order of vertices and texture coordinates.
fn with_tobj(bytes: &[u8]) -> (TriMesh, Option<TexCoords>) {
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
    .unwrap();
    let mut mesh = TriMesh::default();
    let has_uvs = models.iter().any(|m| !m.mesh.texcoords.is_empty());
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
            if m.texcoord_indices.len() == m.indices.len() && !m.indices.is_empty() {
                uvs.uvs
                    .extend(m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]));
                uvs.triangles.extend(
                    m.texcoord_indices
                        .chunks_exact(3)
                        .map(|c| [c[0] + uv_base, c[1] + uv_base, c[2] + uv_base]),
                );
            } else if !m.indices.is_empty() {
                uvs.uvs.push([0.0, 0.0]);
                uvs.triangles
                    .extend(m.indices.chunks_exact(3).map(|_| [uv_base; 3]));
            }
        }
    }
    (mesh, has_uvs.then_some(uvs))
}

fn same_as_tobj(obj: &str) {
    let ours = parse_obj_with_uvs(obj.as_bytes(), LoadLimits::default()).unwrap();
    assert_eq!(ours, with_tobj(obj.as_bytes()), "{obj}");
    let plain = parse_obj(obj.as_bytes(), LoadLimits::default()).unwrap();
    assert_eq!(plain, ours.0);
}

#[test]
fn groups_seams_and_polygons_come_out_as_tobj_gave_them() {
    // Two groups sharing vertices, quads and a hexagon, a UV seam,
    // relative indices, v//vn corners, materials and smoothing.
    same_as_tobj(
        "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0.25\nv 2 2 2\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\n\
         o first\nusemtl skin\ns 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf 3/5 4/4 5/1\n\
         g second\nf -3/-1 -2/-2 -1/-3\nf 6/1 1/2 2/3 3/4 4/5 5/1\nf 1//1 2//1 6//1\n",
    );
    // Corners without coordinates among ones with, `vt` after the faces.
    same_as_tobj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nvt 0.25 0.75\nvt 1 1\nf 2/2 4 3/1\ng b\nf 4 1 2\n");
    // A group before any `vt` (no coordinates), one after.
    same_as_tobj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng later\nvt 0.5 0.5\nf 3/1 2/1 1/1\n");
    // No coordinates at all; points and lines skipped; empty groups.
    same_as_tobj(
        "g\ng empty\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2\nf 3\nf 1 2 3 4\ng\nf 4 3 2\n",
    );
    // Colours, or weights, after the coordinates.
    same_as_tobj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0.5 0.5 0.5\nf 1 2 3\n");
    same_as_tobj("v 0 0 0 1\nv 2 0 0 2\nv 0 0.5 0 0.5\nf 1 2 3\n");
}

#[test]
fn random_files_come_out_as_tobj_gave_them() {
    let mut rng = Lcg(7);
    for _ in 0..300 {
        same_as_tobj(&random_obj(&mut rng));
    }
}

/// A small random OBJ that both readers accept: vertices, coordinates,
/// groups and polygons of 3 to 6 corners in the forms OBJ allows.
fn random_obj(rng: &mut Lcg) -> String {
    use std::fmt::Write as _;
    let mut obj = String::new();
    let (mut v, mut vt) = (0usize, 0usize);
    for _ in 0..rng.below(40) + 5 {
        match rng.below(10) {
            0..=3 => {
                v += 1;
                let c = [rng.unit(), rng.unit(), rng.unit()];
                let _ = writeln!(obj, "v {} {:.6} {:e}", c[0], c[1], c[2] * 10.0);
            }
            4 | 5 => {
                vt += 1;
                let _ = writeln!(obj, "vt {} {}", rng.unit(), rng.unit());
            }
            6 => {
                let _ = writeln!(obj, "{} part{}", ["o", "g"][rng.below(2)], rng.below(3));
            }
            _ if v > 0 => {
                let corners = 3 + rng.below(4);
                let form = rng.below(3);
                obj.push('f');
                for _ in 0..corners {
                    let i = rng.below(v);
                    let p = if rng.below(4) == 0 {
                        format!("-{}", v - i)
                    } else {
                        (i + 1).to_string()
                    };
                    let t = if vt > 0 {
                        (rng.below(vt) + 1).to_string()
                    } else {
                        String::new()
                    };
                    let _ = match form {
                        0 => write!(obj, " {p}"),
                        1 if vt > 0 => write!(obj, " {p}/{t}"),
                        _ => write!(obj, " {p}/{t}/1"),
                    };
                }
                obj.push('\n');
            }
            _ => {}
        }
    }
    // At least one triangle.
    obj.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -3\n");
    obj
}

/// A small deterministic generator (no dependency for a test's dice).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f32 {
        (self.next() % 2_000_001) as f32 / 1e6 - 1.0
    }
}

#[test]
fn random_decimals_round_as_single_precision_reads_them() {
    let mut rng = Lcg(11);
    for _ in 0..20_000 {
        let digits = 1 + rng.below(12);
        let mantissa = rng.next() % 10u64.pow(digits as u32);
        let exponent = rng.below(80) as i32 - 40;
        let word = format!("{}{mantissa}e{exponent}", ["", "-"][rng.below(2)]);
        let single: f32 = word.parse().unwrap();
        let ours = lines_coordinate(&word) as f32;
        assert_eq!(ours.to_bits(), single.to_bits(), "{word}");
    }
}

fn lines_coordinate(word: &str) -> f64 {
    super::super::lines::coordinate(word.as_bytes()).unwrap()
}

#[test]
fn bad_inputs_get_their_own_errors() {
    let limits = LoadLimits::default();
    assert_eq!(parse_obj(b"", limits), Err(Error::EmptyInput));
    assert_eq!(parse_obj(b"  \n", limits), Err(Error::EmptyInput));
    assert_eq!(parse_obj(b"\xEF\xBB\xBF", limits), Err(Error::EmptyInput));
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

/// Every OBJ of a bench folder (`ISORIG_BENCH=DIR cargo test -- --ignored`)
/// reads as tobj read it.
#[test]
#[ignore]
fn bench_files_read_as_tobj_read_them() {
    let dir = std::env::var("ISORIG_BENCH").expect("ISORIG_BENCH names the bench folder");
    let mut files = 0;
    for model in std::fs::read_dir(dir).unwrap() {
        let Ok(entries) = std::fs::read_dir(model.unwrap().path()) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "obj") {
                let bytes = std::fs::read(&path).unwrap();
                let ours = parse_obj_with_uvs(&bytes, LoadLimits::default()).unwrap();
                assert!(ours == with_tobj(&bytes), "{}", path.display());
                files += 1;
            }
        }
    }
    assert!(files > 0);
    eprintln!("{files} files read alike");
}
