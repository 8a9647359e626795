//! OBJ files as real exporters write them read like the plain file, and
//! hostile ones are refused with the error that names their fault, before
//! memory is spent on them. Every file is made here; none is checked in.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may stop at the first surprise

use glam::DVec3;
use isorig_core::input::{load_obj, parse_obj, parse_obj_with_uvs, LoadLimits};
use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::{Error, Input, Options};

/// The T-posed mannequin as plain OBJ text.
fn mannequin_obj() -> String {
    mannequin::build(&Pose::named(PoseName::T), 0.03)
        .mesh
        .to_obj()
}

fn joints(bytes: &[u8]) -> Vec<[f64; 3]> {
    let options = Options {
        keep_debug: false,
        ..Options::default()
    };
    let extraction = isorig_core::extract(Input::Obj(bytes), &options).unwrap();
    extraction
        .skeleton
        .joints
        .iter()
        .map(|j| j.position)
        .collect()
}

/// Each line of `obj` rewritten by `f`, joined with `end`.
fn rewritten(obj: &str, end: &str, f: impl Fn(usize, &str) -> String) -> Vec<u8> {
    let mut out = String::new();
    for (i, line) in obj.lines().enumerate() {
        out += &f(i, line);
        out += end;
    }
    out.into_bytes()
}

#[test]
fn what_exporters_write_reads_as_the_plain_file() {
    let obj = mannequin_obj();
    let plain = joints(obj.as_bytes());
    let same = |l: &str| l.to_string();
    let mut latin1 = b"# mod\xe8le export\xe9 par caf\xe9\no Mod\xe8le\n".to_vec();
    latin1.extend_from_slice(obj.as_bytes());
    let variants: Vec<(&str, Vec<u8>)> = vec![
        (
            "byte-order mark",
            [b"\xEF\xBB\xBF", obj.as_bytes()].concat(),
        ),
        ("CRLF", rewritten(&obj, "\r\n", |_, l| same(l))),
        ("CR", rewritten(&obj, "\r", |_, l| same(l))),
        ("Latin-1 names and comments", latin1),
        (
            "trailing comments",
            rewritten(&obj, "\n", |i, l| format!("{l} # line {i}, caf\u{e9}")),
        ),
        (
            "continuations",
            rewritten(&obj, "\n", |_, l| l.replacen(' ', " \\\n  ", 2)),
        ),
        (
            "tabs and blanks",
            rewritten(&obj, "\n", |_, l| {
                format!("  {}\t ", l.replace(' ', "\t  "))
            }),
        ),
    ];
    for (name, bytes) in variants {
        assert_eq!(joints(&bytes), plain, "{name}");
    }
}

/// A tetrahedron, `v` lines then `f` lines, with vertex `at` (1-based)
/// replaced by `vertex`.
fn tetrahedron_with(at: usize, vertex: &str) -> String {
    let mut v = ["v 0 0 0", "v 1 0 0", "v 0 1 0", "v 0 0 1", "v 9 9 9"].map(String::from);
    v[at - 1] = vertex.to_string();
    // The faces use the vertices out of file order.
    format!("{}\nf 4 2 3\nf 1 3 2\nf 1 4 3\nf 1 2 4\n", v.join("\n"))
}

/// The error `bytes` give, its message, and a check that it holds `words`.
fn refused(bytes: &[u8], limits: LoadLimits, words: &[&str]) -> Error {
    let e = load_obj(bytes, limits).expect_err("the file should be refused");
    let message = e.to_string();
    for w in words {
        assert!(message.contains(w), "'{message}' lacks '{w}'");
    }
    let options = Options {
        limits,
        ..Options::default()
    };
    let through = isorig_core::extract(Input::Obj(bytes), &options)
        .err()
        .unwrap();
    assert_eq!(through, e, "the pipeline reports the loader's error");
    e
}

#[test]
fn faulty_files_name_their_fault() {
    let ok = LoadLimits::default();
    assert_eq!(refused(b"", ok, &["empty"]), Error::EmptyInput);
    assert_eq!(refused(b" \r\n\t", ok, &["empty"]), Error::EmptyInput);
    assert_eq!(refused(b"\xEF\xBB\xBF", ok, &["empty"]), Error::EmptyInput);
    refused(b"\x89PNG\r\n\x1a\n\0\0", ok, &["binary data"]);
    refused(b"\xFF\xFEv\x00 \x001\x00", ok, &["UTF-16"]);
    refused(b"hello world\n", ok, &["no vertex ('v') lines"]);
    assert_eq!(
        refused(b"v 0 0 0\nv 1 0 0\nf 1 2\n", ok, &[]),
        Error::NoFaces
    );
    // Not finite: named by the number in the file, though the faces use it
    // fourth; the lowest of two is named.
    for nan in ["v nan 0 0", "v 0 inf 0", "v 0 0 -infinity"] {
        let e = refused(tetrahedron_with(4, nan).as_bytes(), ok, &["vertex 4"]);
        assert_eq!(e, Error::NonFiniteVertex(4));
    }
    let two = tetrahedron_with(4, "v nan 0 0").replace("v 0 1 0", "v 0 nan 0");
    assert_eq!(refused(two.as_bytes(), ok, &[]), Error::NonFiniteVertex(3));
    // A vertex no face uses is not read into the mesh, whatever it holds.
    assert!(load_obj(tetrahedron_with(5, "v nan nan nan").as_bytes(), ok).is_ok());
    // Too large or too small for single precision.
    let far = tetrahedron_with(2, "v 3e38 0 0");
    refused(
        far.as_bytes(),
        ok,
        &["spans 3.0e38 units", "vertex 2", "scale it down"],
    );
    refused(
        tetrahedron_with(2, "v 1e39 0 0").as_bytes(),
        ok,
        &["vertex 2"],
    );
    let tiny = "v 0 0 0\nv 1e-9 0 0\nv 0 1e-9 0\nv 0 0 1e-9\nf 1 2 3\nf 1 2 4\n";
    refused(
        tiny.as_bytes(),
        ok,
        &["spans only 1.7e-9 units", "scale it up"],
    );
    // Face corners.
    let faces = |f: &str| format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n{f}\n");
    let bad_index = |f: &str, words: &[&str]| {
        let e = refused(faces(f).as_bytes(), ok, words);
        assert!(matches!(e, Error::BadIndex(_)), "{e:?}");
    };
    bad_index("f 1 2 0", &["line 5", "index 0"]);
    bad_index("f 1 2 9", &["line 5", "vertex 9, but the file has 4"]);
    bad_index("f -1 -2 -5", &["counts back past the first of 4"]);
    bad_index("f 1 2 99999999999999", &["line 5"]);
    refused(
        faces("f 1 2 x").as_bytes(),
        ok,
        &["line 5", "'x' is not a face corner"],
    );
    refused(faces("f 1 2 3/4/5/6").as_bytes(), ok, &["'3/4/5/6'"]);
    // Vertices.
    refused(
        b"v 1 2\nf 1 1 1\n",
        ok,
        &["line 1", "vertex 1 has 2 coordinates"],
    );
    refused(
        b"v 0 0 0\nv 1 2 abc\nf 1 2 1\n",
        ok,
        &["vertex 2 has 'abc'"],
    );
    refused(b"v 0 0 0 0\nf 1 1 1\n", ok, &["weight of 0"]);
}

#[test]
fn limits_count_triangles_and_hold_before_parsing() {
    let few = LoadLimits {
        max_vertices: 10,
        max_faces: 1000,
    };
    // One polygon of 1003 corners is 1001 triangles.
    let corners: Vec<String> = (0..1003).map(|i| (i % 4 + 1).to_string()).collect();
    let polygon = format!(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf {}\n",
        corners.join(" ")
    );
    assert_eq!(
        refused(
            polygon.as_bytes(),
            few,
            &["1001 triangles", "limit of 1000"]
        ),
        Error::TooLarge {
            what: "triangles",
            count: 1001,
            limit: 1000
        }
    );
    // Continued over many lines, the same.
    let continued = polygon.replace(' ', " \\\n");
    refused(continued.as_bytes(), few, &["1001 triangles"]);
    let within = LoadLimits {
        max_faces: 1001,
        ..few
    };
    assert_eq!(
        parse_obj(polygon.as_bytes(), within)
            .unwrap()
            .triangles
            .len(),
        1001
    );
    let many_v = "v 0 0 0\n".repeat(11) + "f 1 2 3\n";
    refused(many_v.as_bytes(), few, &["11 vertices", "limit of 10"]);
    let many_vt = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string() + &"vt 0 0\n".repeat(21);
    refused(
        many_vt.as_bytes(),
        few,
        &["21 texture coordinates", "limit of 20"],
    );
    // A long line of nothing a reader keeps, and one of a single huge number.
    let long = "x".repeat(1 << 22);
    refused(long.as_bytes(), LoadLimits::default(), &["no vertex"]);
    let long = format!("v {}\nf 1 1 1\n", "9".repeat(1 << 22));
    refused(
        long.as_bytes(),
        LoadLimits::default(),
        &["vertex 1 has 1 coordinates"],
    );
}

#[test]
fn a_mesh_far_from_its_origin_keeps_its_shape() {
    // The mannequin 10 000 km away, written in double precision: single
    // precision would round it to whole units.
    let offset = DVec3::new(1e7, -2e6, 3e7);
    let obj = mannequin::build(&Pose::named(PoseName::T), 0.03).mesh;
    let mut text = String::new();
    for p in &obj.positions {
        let q = p.as_dvec3() + offset;
        text += &format!("v {} {} {}\n", q.x, q.y, q.z);
    }
    for t in &obj.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let loaded = load_obj(text.as_bytes(), LoadLimits::default()).unwrap();
    let (lo, hi) = obj.bounds();
    let centre = (lo.as_dvec3() + hi.as_dvec3()) * 0.5 + offset;
    assert!(
        (loaded.origin - centre).length() < 1e-6,
        "{}",
        loaded.origin
    );
    // Near the origin, nothing moves.
    let near = load_obj(obj.to_obj().as_bytes(), LoadLimits::default()).unwrap();
    assert_eq!(near.origin, DVec3::ZERO);
    assert_eq!(
        near.input_positions,
        parse_obj(obj.to_obj().as_bytes(), LoadLimits::default())
            .unwrap()
            .positions
    );
    // Far out, every vertex is where it was, to single precision of the
    // mesh's size rather than of its distance.
    let mut worst = 0.0f64;
    for (p, q) in near.input_positions.iter().zip(&loaded.input_positions) {
        let back = q.as_dvec3() + loaded.origin - offset;
        worst = worst.max((back - p.as_dvec3()).length());
    }
    assert!(worst < 1e-6, "{worst} units off");
    // In the file's frame, as `parse_obj` gives it, single precision rounds.
    let rounded = parse_obj(text.as_bytes(), LoadLimits::default()).unwrap();
    assert!(rounded.positions.iter().all(|p| p.x.fract() == 0.0));
}

/// `mesh` as OBJ text with every vertex moved by `offset`, in double precision.
fn offset_obj(mesh: &isorig_core::TriMesh, offset: DVec3) -> String {
    let mut text = String::new();
    for p in &mesh.positions {
        let q = p.as_dvec3() + offset;
        text += &format!("v {} {} {}\n", q.x, q.y, q.z);
    }
    for t in &mesh.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    text
}

#[test]
fn far_from_the_origin_every_output_comes_back_moved() {
    // At 1e7 single precision spaces values 1 unit apart, more than the
    // mannequin's height: joints rounded there would land on whole units.
    let offset = DVec3::new(1e7, -1e7, 1e7);
    let m = mannequin::build(&Pose::named(PoseName::T), 0.03);
    let height = m.height as f64;
    let (near_obj, far_obj) = (
        offset_obj(&m.mesh, DVec3::ZERO),
        offset_obj(&m.mesh, offset),
    );
    let options = Options {
        keep_debug: true,
        ..Options::default()
    };
    let near = isorig_core::extract(Input::Obj(near_obj.as_bytes()), &options).unwrap();
    let far = isorig_core::extract(Input::Obj(far_obj.as_bytes()), &options).unwrap();
    // The skeleton file: each joint where the unmoved one is, plus the
    // offset, to 0.05 % of the height (measured: 0.008 %, at the shoulders;
    // the re-centred mesh rounds differently from the unmoved one).
    for (a, b) in near.skeleton.joints.iter().zip(&far.skeleton.joints) {
        let moved = DVec3::from_array(a.position) + offset;
        let off = (DVec3::from_array(b.position) - moved).length();
        assert!(off < 5e-4 * height, "{}: {off} units off", a.name);
    }
    let json: serde_json::Value = serde_json::from_str(&far.skeleton.to_json()).unwrap();
    let x = json["joints"][0]["position"][0].as_f64().unwrap();
    assert!((x - (near.skeleton.joints[0].position[0] + offset.x)).abs() < 1e-3 * height);
    let head = DVec3::from_array(far.skeleton.features.head);
    assert!(
        (head - DVec3::from_array(near.skeleton.features.head) - offset).length() < 1e-3 * height
    );
    // The debug dump, in single precision: within the spacing there (1 unit).
    let (dn, df) = (near.debug.unwrap(), far.debug.unwrap());
    let (cn, cf) = (&dn.centrelines[0].1, &df.centrelines[0].1);
    assert_eq!(cn.len(), cf.len());
    for (a, b) in cn.iter().zip(cf) {
        let moved = glam::Vec3::from_array(*a).as_dvec3() + offset;
        assert!((glam::Vec3::from_array(*b).as_dvec3() - moved).length() < 2.0);
    }
    // The GLB: the mesh in its re-centred frame, the root joint carrying the
    // origin in double precision; binding the far skeleton's own joints gives
    // the rig's weights.
    let rig_options = Options {
        skin: isorig_core::skin::SkinOptions {
            resolution: 48,
            ..Default::default()
        },
        ..Options::default()
    };
    let near_rig = isorig_core::rig(Input::Obj(near_obj.as_bytes()), &rig_options).unwrap();
    let far_rig = isorig_core::rig(Input::Obj(far_obj.as_bytes()), &rig_options).unwrap();
    assert_eq!(near_rig.mesh.origin, DVec3::ZERO);
    for (a, b) in near_rig.mesh.positions.iter().zip(&far_rig.mesh.positions) {
        let back = b.as_dvec3() + far_rig.mesh.origin;
        assert!((back - a.as_dvec3() - offset).length() < 1e-6 * height);
    }
    let root = |glb: &[u8]| {
        let (json, _) = isorig_core::gltf::parse_glb(glb).unwrap();
        let t = &json["nodes"][1]["translation"];
        DVec3::from_array([0, 1, 2].map(|k| t[k].as_f64().unwrap()))
    };
    let off = (root(&far_rig.glb) - root(&near_rig.glb) - offset).length();
    assert!(off < 1e-3 * height, "the GLB root is {off} units off");
    let joints: [DVec3; 22] =
        std::array::from_fn(|k| DVec3::from_array(far_rig.skeleton.joints[k].position));
    let bound = isorig_core::bind(Input::Obj(far_obj.as_bytes()), &joints, &rig_options).unwrap();
    assert_eq!(bound.skin.joints, far_rig.skin.joints);
    assert!((root(&bound.glb) - root(&far_rig.glb)).length() < 1e-9 * offset.length());
}

#[test]
fn texture_coordinates_survive_every_line_end() {
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    let plain = parse_obj_with_uvs(obj.as_bytes(), LoadLimits::default()).unwrap();
    assert!(plain.1.is_some());
    for variant in [
        obj.replace('\n', "\r"),
        obj.replace('\n', " # uv\r\n"),
        format!("\u{feff}{obj}"),
    ] {
        let read = parse_obj_with_uvs(variant.as_bytes(), LoadLimits::default()).unwrap();
        assert_eq!(read, plain);
    }
}
