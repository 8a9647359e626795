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

fn joints(bytes: &[u8]) -> Vec<[f32; 3]> {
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
