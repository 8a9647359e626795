//! The `isorig` binary on inputs it must refuse, each written here into a fresh
//! temporary folder: a non-zero exit, exactly one line on stderr naming the
//! problem, no output file, no panic. Plus usage errors, a tiny `eval` run, and
//! `isorig rig` writing GLBs that the Khronos validator accepts (when `node`
//! and `node_modules/gltf-validator` are there), and the rules for files
//! (module `files`): no output over the input or another output, devices and
//! pipes written in place, failed writes reported, devices and pipes refused as
//! inputs.
//!
//! Some cases (one triangle, a cube, a sphere) go through the whole pipeline:
//! they are refused because the core tells a human from a box.

#![allow(clippy::unwrap_used, clippy::expect_used)]

// The OBJ writer with texture coordinates the core's GLB tests use too.
#[path = "../crates/isorig-core/tests/common/uv_obj.rs"]
mod uv_obj;
mod validator;

use isorig_core::mannequin::{self, Pose, PoseName};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};
use uv_obj::obj_text_with_uvs;

/// A fresh folder under the system temp dir, removed on drop.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(name: &str) -> Scratch {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("isorig-cli-test-{}-{n}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Scratch { dir }
    }

    fn file(&self, name: &str, contents: &[u8]) -> PathBuf {
        let p = self.dir.join(name);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).unwrap();
        }
        fs::write(&p, contents).unwrap();
        p
    }

    /// Names of the files in the folder (top level), sorted.
    fn listing(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

fn isorig(args: &[&std::ffi::OsStr], cwd: Option<&Path>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_isorig"));
    cmd.args(args);
    if let Some(d) = cwd {
        cmd.current_dir(d);
    }
    cmd.output().unwrap()
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Non-zero exit `code`, exactly one stderr line that starts with `isorig: `,
/// names `mentions` and contains one of `any_of` (case-insensitive), no panic.
fn assert_one_line_failure(out: &Output, code: i32, mentions: &str, any_of: &[&str]) {
    let err = stderr_of(out);
    assert!(!err.contains("panicked"), "panic: {err}");
    assert_eq!(out.status.code(), Some(code), "exit status; stderr: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "exactly one stderr line, got: {err:?}");
    let line = lines[0];
    assert!(line.starts_with("isorig: "), "{line}");
    assert!(line.contains(mentions), "'{line}' should name '{mentions}'");
    let lower = line.to_lowercase();
    assert!(
        any_of.iter().any(|w| lower.contains(&w.to_lowercase())),
        "'{line}' should say one of {any_of:?}"
    );
}

/// Run `isorig extract IN` on `contents` (default output beside it, and again
/// with `-o` to stdout); check the failure and that no file appeared.
fn refuses(name: &str, contents: &[u8], any_of: &[&str]) {
    let s = Scratch::new(name);
    let input = s.file("in.obj", contents);
    let before = s.listing();

    let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
    assert_one_line_failure(&out, 1, "in.obj", any_of);
    assert_eq!(s.listing(), before, "no output file may be written");

    let explicit = s.dir.join("out.json");
    let out = isorig(
        &[
            "extract".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            explicit.as_os_str(),
            "-q".as_ref(),
        ],
        None,
    );
    assert_one_line_failure(&out, 1, "in.obj", any_of);
    assert!(!explicit.exists());
    assert_eq!(s.listing(), before);

    let out = isorig(
        &[
            "extract".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            "-".as_ref(),
        ],
        None,
    );
    assert_one_line_failure(&out, 1, "in.obj", any_of);
    assert!(out.stdout.is_empty(), "nothing on stdout on failure");
}

// ---------------------------------------------------------------- meshes

fn cube_obj() -> String {
    let mut s =
        String::from("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n");
    for f in [
        [1, 3, 2],
        [1, 4, 3],
        [5, 6, 7],
        [5, 7, 8],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 4, 8],
        [3, 8, 7],
        [4, 1, 5],
        [4, 5, 8],
    ] {
        s.push_str(&format!("f {} {} {}\n", f[0], f[1], f[2]));
    }
    s
}

fn uv_sphere_obj(rings: usize, segments: usize) -> String {
    let mut s = String::new();
    s.push_str("v 0 1 0\n");
    for r in 1..rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for k in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * k as f64 / segments as f64;
            s.push_str(&format!(
                "v {:.6} {:.6} {:.6}\n",
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin()
            ));
        }
    }
    s.push_str("v 0 -1 0\n");
    let ring = |r: usize, k: usize| 2 + (r - 1) * segments + (k % segments);
    let bottom = 2 + (rings - 1) * segments;
    for k in 0..segments {
        s.push_str(&format!("f 1 {} {}\n", ring(1, k + 1), ring(1, k)));
        s.push_str(&format!(
            "f {bottom} {} {}\n",
            ring(rings - 1, k),
            ring(rings - 1, k + 1)
        ));
    }
    for r in 1..rings - 1 {
        for k in 0..segments {
            let (a, b, c, d) = (
                ring(r, k),
                ring(r, k + 1),
                ring(r + 1, k),
                ring(r + 1, k + 1),
            );
            s.push_str(&format!("f {a} {b} {d}\nf {a} {d} {c}\n"));
        }
    }
    s
}

// ---------------------------------------------------------------- refusals

#[test]
fn empty_file() {
    refuses("empty", b"", &["empty"]);
}

#[test]
fn random_bytes() {
    // A fixed LCG: the same "random" bytes each run, zeros included.
    let mut x: u32 = 12345;
    let bytes: Vec<u8> = (0..4096)
        .map(|_| {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (x >> 16) as u8
        })
        .collect();
    refuses("random", &bytes, &["obj"]);
}

#[test]
fn plain_text_file() {
    refuses(
        "text",
        b"Dear reader,\nthis is a letter, not a mesh.\nfoo bar\n",
        &["obj"],
    );
}

#[test]
fn vertices_without_faces() {
    refuses(
        "nofaces",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n",
        &["no faces"],
    );
}

#[test]
fn nan_coordinate() {
    refuses("nan", b"v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n", &["nan"]);
}

#[test]
fn infinite_coordinate() {
    refuses(
        "inf",
        b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n",
        &["infinite"],
    );
}

#[test]
fn face_index_out_of_range() {
    refuses(
        "badindex",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        &["missing vertex", "out of range"],
    );
}

#[test]
fn one_triangle() {
    refuses(
        "triangle",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        // Said of the input, before any surface is tried (an open mesh is
        // tried itself last, and would be refused for its three vertices).
        &["no volume to rig: it is flat"],
    );
}

#[test]
fn cube() {
    refuses(
        "cube",
        cube_obj().as_bytes(),
        &["does not look like a human"],
    );
}

#[test]
fn uv_sphere() {
    refuses(
        "sphere",
        uv_sphere_obj(16, 32).as_bytes(),
        &["does not look like a human"],
    );
}

#[test]
fn missing_file() {
    let s = Scratch::new("missing");
    let input = s.dir.join("nowhere.obj");
    let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
    assert_one_line_failure(&out, 1, "nowhere.obj", &["no such file"]);
    assert!(s.listing().is_empty());
}

#[test]
fn directory_instead_of_file() {
    let s = Scratch::new("dir");
    let input = s.dir.join("folder.obj");
    fs::create_dir_all(&input).unwrap();
    let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
    assert_one_line_failure(&out, 1, "folder.obj", &["directory"]);
    assert_eq!(s.listing(), vec!["folder.obj".to_string()]);
}

#[test]
fn more_vertices_than_the_limit() {
    // The core's LoadLimits default is 5,000,000 vertices: one more, ~40 MB.
    let s = Scratch::new("toomany");
    let input = s.dir.join("in.obj");
    {
        let mut w = std::io::BufWriter::new(fs::File::create(&input).unwrap());
        for _ in 0..5_000_001 {
            w.write_all(b"v 0 0 0\n").unwrap();
        }
        w.write_all(b"f 1 2 3\n").unwrap();
        w.flush().unwrap();
    }
    let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
    assert_one_line_failure(&out, 1, "in.obj", &["limit"]);
    assert_eq!(s.listing(), vec!["in.obj".to_string()]);
}

#[test]
fn file_over_the_size_limit() {
    // A sparse file one byte over the 512 MB cap: no disk used, refused from its
    // size before any reading.
    let s = Scratch::new("huge");
    let input = s.dir.join("huge.obj");
    let f = fs::File::create(&input).unwrap();
    if f.set_len(512 * 1024 * 1024 + 1).is_err() {
        eprintln!("skipped: this filesystem cannot hold a 512 MB sparse file");
        return;
    }
    drop(f);
    let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
    assert_one_line_failure(&out, 1, "huge.obj", &["512 MB limit"]);
    assert_eq!(s.listing(), vec!["huge.obj".to_string()]);
}

// ---------------------------------------------------------------- files

/// Outputs that must not touch the input or each other, outputs that are not
/// regular files, failed writes, inputs that are not regular files.
#[cfg(unix)]
mod files {
    use super::*;
    use std::os::unix::fs::{symlink, FileTypeExt, PermissionsExt};
    use std::process::Stdio;
    use std::time::{Duration, Instant};

    /// A T-pose mannequin the pipeline rigs, as OBJ text, built once.
    fn human_obj() -> &'static str {
        static OBJ: std::sync::OnceLock<String> = std::sync::OnceLock::new();
        OBJ.get_or_init(|| {
            use isorig_core::mannequin::{self, Pose, PoseName};
            mannequin::build(&Pose::named(PoseName::T), 0.03)
                .mesh
                .to_obj()
        })
    }

    fn os(s: &str) -> &std::ffi::OsStr {
        s.as_ref()
    }

    /// The input is still a regular file holding `before`.
    fn assert_unchanged(input: &Path, before: &[u8]) {
        let meta = fs::symlink_metadata(input).unwrap();
        assert!(
            meta.is_file(),
            "{} is no longer a regular file",
            input.display()
        );
        assert_eq!(
            fs::read(input).unwrap(),
            before,
            "{} changed",
            input.display()
        );
    }

    /// A device node made with `mknod` in the scratch folder (a private `/dev/null`
    /// or `/dev/full`, so that a bug replaces it and not the system's); `None`
    /// where `mknod` is not allowed.
    fn device(s: &Scratch, name: &str, major: u32, minor: u32) -> Option<PathBuf> {
        let p = s.dir.join(name);
        let made = Command::new("mknod")
            .arg(&p)
            .args(["c", &major.to_string(), &minor.to_string()])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|st| st.success());
        if made && fs::OpenOptions::new().write(true).open(&p).is_ok() {
            Some(p)
        } else {
            eprintln!("skipped the {name} device: mknod is not allowed here");
            let _ = fs::remove_file(&p);
            None
        }
    }

    fn is_char_device(p: &Path) -> bool {
        fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
    }

    fn mkfifo(p: &Path) {
        let st = Command::new("mkfifo").arg(p).status().unwrap();
        assert!(st.success(), "mkfifo {}", p.display());
    }

    /// Wait for `child` at most `limit`; kill it and fail past that.
    fn wait_within(mut child: std::process::Child, limit: Duration) -> Output {
        let start = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > limit {
                let _ = child.kill();
                let _ = child.wait();
                panic!("isorig still ran after {limit:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        child.wait_with_output().unwrap()
    }

    #[test]
    fn output_over_the_input_is_refused_in_any_spelling() {
        let s = Scratch::new("overinput");
        let input = s.file("dir/h.obj", cube_obj().as_bytes());
        let before = fs::read(&input).unwrap();
        let dir = s.dir.join("dir");
        symlink("h.obj", dir.join("link.obj")).unwrap();
        let absolute = input.to_str().unwrap().to_string();
        let cases: Vec<(Vec<&str>, &str)> = vec![
            (vec!["extract", "h.obj", "-o", "./h.obj"], "skeleton"),
            (vec!["extract", "h.obj", "-o", &absolute], "skeleton"),
            (vec!["extract", "h.obj", "-o", "../dir/h.obj"], "skeleton"),
            (vec!["extract", "link.obj", "-o", "h.obj"], "skeleton"),
            (vec!["extract", "h.obj", "-o", "link.obj"], "skeleton"),
            (vec!["extract", "h.obj", "--dump", "./h.obj"], "debug dump"),
            (vec!["rig", "h.obj", "-o", "./h.obj"], "GLB"),
            (vec!["rig", "link.obj", "-o", "../dir/h.obj"], "GLB"),
        ];
        for (args, what) in cases {
            let argv: Vec<&std::ffi::OsStr> = args.iter().map(|a| os(a)).collect();
            let out = isorig(&argv, Some(&dir));
            assert_one_line_failure(
                &out,
                2,
                &format!("refusing to write the {what} over the input"),
                &["is the same file"],
            );
            assert_unchanged(&input, &before);
            let mut listing: Vec<String> = fs::read_dir(&dir)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            listing.sort();
            assert_eq!(listing, ["h.obj", "link.obj"], "{args:?} left a file");
        }
    }

    #[test]
    fn an_output_through_a_link_replaces_the_file_keeping_the_link() {
        let s = Scratch::new("throughlink");
        let input = s.file("man.obj", human_obj().as_bytes());
        let before = fs::read(&input).unwrap();
        let real = s.file("real.json", b"old\n");
        fs::set_permissions(&real, fs::Permissions::from_mode(0o640)).unwrap();
        symlink("real.json", s.dir.join("link.json")).unwrap();
        // A link to a file not there yet: the file is created where it points.
        symlink("new.json", s.dir.join("dangling.json")).unwrap();
        let out = isorig(
            &[
                os("extract"),
                os("man.obj"),
                os("-o"),
                os("link.json"),
                os("--dump"),
                os("dangling.json"),
                os("-q"),
            ],
            Some(&s.dir),
        );
        assert!(out.status.success(), "{}", stderr_of(&out));
        for link in ["link.json", "dangling.json"] {
            let meta = fs::symlink_metadata(s.dir.join(link)).unwrap();
            assert!(meta.file_type().is_symlink(), "{link} is no longer a link");
        }
        let json: serde_json::Value = serde_json::from_slice(&fs::read(&real).unwrap()).unwrap();
        assert!(json["joints"].is_array());
        let mode = fs::metadata(&real).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640, "the replaced file keeps its permissions");
        assert!(s.dir.join("new.json").is_file());
        assert_eq!(
            s.listing(),
            [
                "dangling.json",
                "link.json",
                "man.obj",
                "new.json",
                "real.json"
            ]
        );
        assert_unchanged(&input, &before);
    }

    #[test]
    fn skeleton_and_dump_to_one_file_is_refused_up_front() {
        let s = Scratch::new("onefile");
        let input = s.file("h.obj", cube_obj().as_bytes());
        let before = fs::read(&input).unwrap();
        // Neither exists yet: the same path in two spellings.
        let out = isorig(
            &[
                os("extract"),
                os("h.obj"),
                os("-o"),
                os("d.json"),
                os("--dump"),
                os("./d.json"),
            ],
            Some(&s.dir),
        );
        assert_one_line_failure(
            &out,
            2,
            "refusing to write the skeleton and the debug dump to the same file",
            &["d.json and ./d.json"],
        );
        assert_eq!(s.listing(), ["h.obj"]);
        assert_unchanged(&input, &before);

        // It exists, and the dump reaches it through a link.
        let old = s.file("d.json", b"{}\n");
        symlink("d.json", s.dir.join("d-link.json")).unwrap();
        let out = isorig(
            &[
                os("extract"),
                os("h.obj"),
                os("-o"),
                os("d.json"),
                os("--dump"),
                os("d-link.json"),
            ],
            Some(&s.dir),
        );
        assert_one_line_failure(&out, 2, "the same file", &["d-link.json"]);
        assert_eq!(fs::read(&old).unwrap(), b"{}\n");
        assert_eq!(s.listing(), ["d-link.json", "d.json", "h.obj"]);
        assert_unchanged(&input, &before);
    }

    #[test]
    fn devices_and_pipes_as_outputs_are_written_in_place() {
        let s = Scratch::new("inplace");
        let input = s.file("man.obj", human_obj().as_bytes());
        let before = fs::read(&input).unwrap();

        // A named pipe: read by a thread, still a pipe afterwards.
        let fifo = s.dir.join("out.fifo");
        mkfifo(&fifo);
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(&fifo).unwrap())
        };
        let out = isorig(
            &[os("extract"), input.as_os_str(), os("-o"), fifo.as_os_str()],
            None,
        );
        assert!(out.status.success(), "{}", stderr_of(&out));
        let json: serde_json::Value = serde_json::from_slice(&reader.join().unwrap()).unwrap();
        assert!(json["joints"].is_array(), "{json}");
        assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());

        // /dev/stdout, a link to the test's pipe: written through, kept.
        let is_link = |p: &str| fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink());
        if is_link("/dev/stdout") {
            let out = isorig(
                &[
                    os("extract"),
                    input.as_os_str(),
                    os("-o"),
                    os("/dev/stdout"),
                ],
                None,
            );
            assert!(out.status.success(), "{}", stderr_of(&out));
            let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert!(json["joints"].is_array(), "{json}");
            assert!(is_link("/dev/stdout"));
        }

        // A private /dev/null for the skeleton and the dump at once: it stays a
        // character device, and the GLB goes there too.
        if let Some(null) = device(&s, "null", 1, 3) {
            let out = isorig(
                &[
                    os("extract"),
                    input.as_os_str(),
                    os("-o"),
                    null.as_os_str(),
                    os("--dump"),
                    null.as_os_str(),
                ],
                None,
            );
            assert!(out.status.success(), "{}", stderr_of(&out));
            assert!(is_char_device(&null));
            let out = isorig(
                &[os("rig"), input.as_os_str(), os("-o"), null.as_os_str()],
                None,
            );
            assert!(out.status.success(), "{}", stderr_of(&out));
            assert!(is_char_device(&null));
        }
        let mut expected = vec!["man.obj".to_string(), "out.fifo".to_string()];
        if s.dir.join("null").exists() {
            expected.insert(1, "null".into());
        }
        assert_eq!(s.listing(), expected);
        assert_unchanged(&input, &before);
    }

    #[test]
    fn a_failed_write_is_an_error_and_leaves_nothing_behind() {
        let s = Scratch::new("failedwrite");
        let input = s.file("man.obj", human_obj().as_bytes());
        let before = fs::read(&input).unwrap();

        // stdout on /dev/full: the test opens it, so nothing can replace it.
        let full = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_isorig"))
            .args([os("extract"), input.as_os_str(), os("-o"), os("-")])
            .stdout(Stdio::from(full))
            .output()
            .unwrap();
        assert_one_line_failure(&out, 1, "cannot write to stdout", &["no space left"]);

        // The skeleton to a file, the dump to a full device: the skeleton's
        // temporary is removed, nothing is renamed into place.
        if let Some(full) = device(&s, "full", 1, 7) {
            let skeleton = s.dir.join("man.skeleton.json");
            let out = isorig(
                &[
                    os("extract"),
                    input.as_os_str(),
                    os("-o"),
                    skeleton.as_os_str(),
                    os("--dump"),
                    full.as_os_str(),
                ],
                None,
            );
            assert_one_line_failure(&out, 1, "cannot write", &["no space left"]);
            let out = isorig(
                &[os("rig"), input.as_os_str(), os("-o"), full.as_os_str()],
                None,
            );
            assert_one_line_failure(&out, 1, "cannot write", &["no space left"]);
            assert!(is_char_device(&full));
            assert_eq!(s.listing(), ["full", "man.obj"]);
        }
        assert_unchanged(&input, &before);
    }

    #[test]
    fn stdout_closed_or_broken_is_an_error() {
        let s = Scratch::new("stdout");
        let input = s.file("man.obj", human_obj().as_bytes());
        let before = fs::read(&input).unwrap();
        let dump = s.dir.join("man.debug.json");

        // Closed (`>&-`): refused before the pipeline runs.
        let out = Command::new("sh")
            .args(["-c", r#"exec "$0" "$@" >&-"#])
            .arg(env!("CARGO_BIN_EXE_isorig"))
            .args([os("extract"), input.as_os_str(), os("-o"), os("-")])
            .output()
            .unwrap();
        assert_one_line_failure(&out, 1, "stdout", &["it is closed"]);

        // Appended to the input itself (`>> man.obj`).
        let out = Command::new("sh")
            .args(["-c", r#"exec "$0" "$@" >> "$2""#])
            .arg(env!("CARGO_BIN_EXE_isorig"))
            .args([os("extract"), input.as_os_str(), os("-o"), os("-")])
            .output()
            .unwrap();
        assert_one_line_failure(&out, 2, "to stdout", &["stdout is the input file"]);
        assert_unchanged(&input, &before);

        // A pipe whose reader has gone: the write fails, the dump is not left.
        let mut child = Command::new(env!("CARGO_BIN_EXE_isorig"))
            .args([
                os("extract"),
                input.as_os_str(),
                os("-o"),
                os("-"),
                os("--dump"),
                dump.as_os_str(),
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert_one_line_failure(&out, 1, "cannot write to stdout", &["broken pipe"]);

        assert_eq!(s.listing(), ["man.obj"]);
        assert_unchanged(&input, &before);
    }

    #[test]
    fn devices_and_pipes_as_inputs_are_refused_at_once() {
        let s = Scratch::new("inputs");
        for dev in ["/dev/zero", "/dev/urandom"] {
            let start = Instant::now();
            let child = Command::new(env!("CARGO_BIN_EXE_isorig"))
                .args(["extract", dev, "-o", "-"])
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let out = wait_within(child, Duration::from_secs(5));
            assert_one_line_failure(&out, 1, dev, &["is a character device, not a regular file"]);
            assert!(out.stdout.is_empty());
            assert!(
                start.elapsed() < Duration::from_secs(2),
                "{dev} took {:?}",
                start.elapsed()
            );
            assert!(is_char_device(Path::new(dev)));
        }

        // A named pipe with no writer: opening it would block forever.
        let fifo = s.dir.join("in.obj");
        mkfifo(&fifo);
        let child = Command::new(env!("CARGO_BIN_EXE_isorig"))
            .args([os("extract"), fifo.as_os_str()])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = wait_within(child, Duration::from_secs(5));
        assert_one_line_failure(&out, 1, "in.obj", &["is a pipe, not a regular file"]);
        assert_eq!(s.listing(), ["in.obj"]);
    }
}

// ---------------------------------------------------------------- usage

#[test]
fn unknown_flag_is_a_usage_error() {
    let out = isorig(
        &[
            "extract".as_ref(),
            "x.obj".as_ref(),
            "--frobnicate".as_ref(),
        ],
        None,
    );
    assert_one_line_failure(&out, 2, "--frobnicate", &["unknown option"]);
    let out = isorig(&["--frobnicate".as_ref()], None);
    assert_one_line_failure(&out, 2, "--frobnicate", &["unknown option"]);
}

#[test]
fn other_usage_errors() {
    for args in [
        vec![],
        vec!["frobnicate"],
        vec!["extract"],
        vec!["extract", "a.obj", "--levels", "zero"],
        vec!["extract", "a.obj", "--method", "guess"],
        vec!["extract", "a.obj", "--geodesic"],
        vec!["eval", "--methods", "paper,guess"],
    ] {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
        let out = isorig(&args, None);
        assert_one_line_failure(&out, 2, "isorig: ", &[""]);
    }
}

#[test]
fn help_texts() {
    let out = isorig(&["--help".as_ref()], None);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("isorig extract") && text.contains("isorig eval"),
        "{text}"
    );

    let out = isorig(&["extract".as_ref(), "--help".as_ref()], None);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "-o",
        "--method",
        "--geodesic",
        "--levels",
        "--window",
        "--angle-threshold",
        "--dump",
    ] {
        assert!(text.contains(flag), "extract --help should list {flag}");
    }

    let out = isorig(&["eval".as_ref(), "--help".as_ref()], None);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in ["--methods", "--model", "--json", "--out-dir"] {
        assert!(text.contains(flag), "eval --help should list {flag}");
    }
}

// ---------------------------------------------------------------- eval

/// A bench of two fake models: `cubeman` (a cube with four ground-truth joints:
/// extraction fails, so every joint is a miss) and `blob` (a sphere, no truth).
fn fake_bench(s: &Scratch) -> PathBuf {
    let bench = s.dir.join("bench");
    s.file("bench/cubeman/rest.obj", cube_obj().as_bytes());
    s.file(
        "bench/cubeman/rest.json",
        br#"{
  "model": "cubeman", "pose": "rest", "units": "metres", "up_axis": "+Y",
  "height": 1.0, "vertices": 8, "has_ground_truth": true,
  "canonical": {
    "elbow_l": {"pos": [0.8, 0.6, 0.5]},
    "wrist_l": {"pos": [0.9, 0.5, 0.5]},
    "knee_r":  {"pos": [0.4, 0.3, 0.5]},
    "head":    {"pos": [0.5, 0.9, 0.5]}
  }
}"#,
    );
    s.file("bench/blob/pose.obj", uv_sphere_obj(8, 12).as_bytes());
    s.file(
        "bench/blob/pose.json",
        br#"{"model": "blob", "pose": "pose", "height": 2.0, "has_ground_truth": false}"#,
    );
    // Not a pose: no JSON beside it.
    s.file("bench/blob/stray.obj", b"v 0 0 0\n");
    bench
}

#[test]
fn eval_counts_a_failed_pose_as_misses() {
    let s = Scratch::new("eval");
    let bench = fake_bench(&s);

    let out = isorig(
        &[
            "eval".as_ref(),
            bench.as_os_str(),
            "--methods".as_ref(),
            "paper,perimeter".as_ref(),
            "-q".as_ref(),
        ],
        None,
    );
    let err = stderr_of(&out);
    assert!(out.status.success(), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("cubeman"), "{text}");
    assert!(text.contains("blob/pose"), "{text}");
    assert!(text.contains("FAILED"), "{text}");
    assert!(!text.contains("stray"), "{text}");
    // The per-model row of cubeman: 8 vertices, 1 pose, 1 failed, 4 misses.
    let row = text
        .lines()
        .find(|l| l.starts_with("cubeman"))
        .unwrap_or_else(|| panic!("no cubeman row in {text}"));
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells[1..4], ["8", "1", "1"], "{row}");
    assert_eq!(cells[7], "4", "misses in {row}");

    let out = isorig(
        &[
            "eval".as_ref(),
            bench.as_os_str(),
            "--methods=paper,perimeter".as_ref(),
            "--json".as_ref(),
            "-q".as_ref(),
        ],
        None,
    );
    assert!(out.status.success(), "stderr: {}", stderr_of(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["models"], 2);
    assert_eq!(report["poses"], 2);
    assert_eq!(report["poses_with_ground_truth"], 1);
    let models = report["per_model"].as_array().unwrap();
    assert_eq!(models.len(), 2, "one cubeman row per method");
    for m in models {
        assert_eq!(m["model"], "cubeman");
        assert_eq!(m["failed"], 1);
        assert_eq!(m["all"]["misses"], 4);
        assert_eq!(m["all"]["n"], 0);
        assert_eq!(m["limb"]["misses"], 3);
        // A refusal's cost is reported too: none rigged, one failed.
        assert!(m["median_ms"].is_null(), "{m}");
        assert!(
            m["median_failed_ms"].as_f64().is_some_and(|ms| ms >= 0.0),
            "{m}"
        );
    }
    for summary in report["summary"].as_array().unwrap() {
        let all = summary["groups"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["group"] == "all joints")
            .unwrap();
        assert_eq!(all["misses"], 4);
        assert!(all["mean"].is_null());
    }
    // Both poses failed under both methods.
    assert_eq!(report["failures"].as_array().unwrap().len(), 4);
    let detail = report["poses_detail"].as_array().unwrap();
    let cube = detail.iter().find(|p| p["model"] == "cubeman").unwrap();
    assert!(cube["errors"]["elbow_l"].is_null());
    assert_eq!(cube["ok"], false);
    assert!(
        cube["ms"].as_f64().is_some(),
        "a failed pose's time: {cube}"
    );
}

/// A bench of one pose the search named wrongly when this was written: the
/// varied figure 25 (a cartoon figure in a long coat, its right hand taken
/// for its head; refused since two hands named on one arm are no reading),
/// with its exact joints as ground truth.
fn misnamed_bench(s: &Scratch) -> PathBuf {
    use isorig_core::mannequin::Figure;
    use isorig_core::skeleton::JOINT_NAMES;
    let figure = Figure::from_seed(25);
    let pose = figure
        .pose(PoseName::A)
        .expect("the A pose clears the body");
    let m = figure.build(&pose, 0.02);
    s.file("bench/coat/a.obj", m.mesh.to_obj().as_bytes());
    let canonical: serde_json::Map<String, serde_json::Value> = JOINT_NAMES
        .iter()
        .zip(&m.joints)
        .map(|(name, p)| (name.to_string(), serde_json::json!({ "pos": p.to_array() })))
        .collect();
    let truth = serde_json::json!({
        "model": "coat", "pose": "a", "height": m.height,
        "has_ground_truth": true, "canonical": canonical,
    });
    s.file("bench/coat/a.json", truth.to_string().as_bytes());
    s.dir.join("bench")
}

#[test]
fn eval_with_the_ends_from_the_truth_scores_placement_alone() {
    let s = Scratch::new("evalends");
    let bench = misnamed_bench(&s);
    let head_error = |marked: bool| {
        let mut args = vec![
            "eval".as_ref(),
            bench.as_os_str(),
            "--methods=isorig".as_ref(),
            "--json".as_ref(),
            "-q".as_ref(),
        ];
        if marked {
            args.push("--ends-from-truth".as_ref());
        }
        let out = isorig(&args, None);
        assert!(out.status.success(), "stderr: {}", stderr_of(&out));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(report["options"]["ends_from_truth"], marked);
        let pose = &report["poses_detail"][0];
        pose["errors"]["head_top"].as_f64()
    };
    // Whatever the search makes of it (a wrong reading, or none), the marks
    // put the head where it is.
    head_error(false);
    let marked = head_error(true).expect("the marked pose is rigged");
    assert!(marked < 5.0, "the marked head top is {marked:.1} % off");
    let out = isorig(
        &[
            "eval".as_ref(),
            bench.as_os_str(),
            "--methods=isorig".as_ref(),
            "--ends-from-truth".as_ref(),
            "-q".as_ref(),
        ],
        None,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Ends marked from the ground truth"), "{text}");
}

#[test]
fn eval_without_a_folder_says_to_give_one() {
    // The default ../shared/bench does not exist beside a fresh temp folder.
    let s = Scratch::new("evaldefault");
    let cwd = s.dir.join("work");
    fs::create_dir_all(&cwd).unwrap();
    let out = isorig(&["eval".as_ref()], Some(&cwd));
    assert_one_line_failure(&out, 2, "shared/bench", &["give one"]);
}

#[test]
fn eval_on_an_empty_folder_or_unknown_model() {
    let s = Scratch::new("evalempty");
    let out = isorig(&["eval".as_ref(), s.dir.as_os_str()], None);
    assert_one_line_failure(&out, 1, "isorig: ", &["no poses"]);
    let bench = fake_bench(&s);
    let out = isorig(
        &[
            "eval".as_ref(),
            bench.as_os_str(),
            "--model".as_ref(),
            "nobody".as_ref(),
        ],
        None,
    );
    assert_one_line_failure(&out, 1, "nobody", &["no poses"]);
}

// ---------------------------------------------------------------- rig

#[test]
fn isorig_rig_writes_a_valid_glb_beside_the_input() {
    let s = Scratch::new("rig");
    let dir = &s.dir;
    let m = mannequin::build(&Pose::named(PoseName::T), 0.02);
    let input = dir.join("man.obj");
    fs::write(&input, m.mesh.to_obj()).unwrap();
    let out = isorig(&["rig".as_ref(), input.as_os_str()], None);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let glb = dir.join("man.glb");
    let bytes = fs::read(&glb).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let summary = err.lines().last().unwrap();
    assert!(
        summary.contains("vertices") && summary.contains("weights") && summary.contains("man.glb"),
        "{summary}"
    );

    let mut files = vec![glb];
    for names in ["mixamo", "vrm"] {
        let path = dir.join(format!("man.{names}.glb"));
        let out = isorig(
            &[
                "rig".as_ref(),
                input.as_os_str(),
                "-o".as_ref(),
                path.as_os_str(),
                "--bones".as_ref(),
                names.as_ref(),
                "-q".as_ref(),
            ],
            None,
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stderr.is_empty());
        files.push(path);
    }
    let uv_input = dir.join("man_uv.obj");
    fs::write(&uv_input, obj_text_with_uvs(&m.mesh, m.height)).unwrap();
    let out = isorig(&["rig".as_ref(), uv_input.as_os_str(), "-q".as_ref()], None);
    assert!(out.status.success());
    files.push(dir.join("man_uv.glb"));
    // Far from the origin: re-centred, the root joint carrying the origin.
    let far_input = dir.join("man_far.obj");
    let mut far = String::new();
    for p in &m.mesh.positions {
        let [x, y, z] = p.to_array().map(|c| c as f64 + 1e7);
        far += &format!("v {x} {y} {z}\n");
    }
    for t in &m.mesh.triangles {
        far += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    fs::write(&far_input, far).unwrap();
    let out = isorig(
        &["rig".as_ref(), far_input.as_os_str(), "-q".as_ref()],
        None,
    );
    assert!(out.status.success());
    files.push(dir.join("man_far.glb"));

    validator::assert_valid(&files);
}

#[test]
fn isorig_rig_refuses_bad_input_in_one_line_and_writes_nothing() {
    let s = Scratch::new("rigbad");
    let dir = &s.dir;
    let input = dir.join("empty.obj");
    fs::write(&input, "").unwrap();
    let out = isorig(&["rig".as_ref(), input.as_os_str()], None);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("isorig: ") && err.contains("empty"),
        "{err}"
    );
    assert!(!dir.join("empty.glb").exists());
    let out = isorig(
        &[
            "rig".as_ref(),
            input.as_os_str(),
            "--bones".as_ref(),
            "unreal".as_ref(),
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
}

/// The summary line says how many working surfaces the search tried when it
/// tried more than the first: a figure in pieces with its hands on its hips
/// tries several, a clean
/// closed one only itself.
#[test]
fn the_summary_says_how_many_surfaces_were_tried() {
    let s = Scratch::new("surfaces-tried");
    let summary = |name: &str, obj: String| {
        let input = s.file(name, obj.as_bytes());
        let out = isorig(&["extract".as_ref(), input.as_os_str()], None);
        assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
        let err = stderr_of(&out);
        err.lines().last().unwrap_or_default().to_string()
    };
    let clean = summary(
        "clean.obj",
        mannequin::build(&Pose::named(PoseName::T), 0.03)
            .mesh
            .to_obj(),
    );
    assert!(clean.contains("22 joints in"), "{clean}");
    assert!(!clean.contains("surfaces tried"), "{clean}");
    let pieces = summary(
        "pieces.obj",
        mannequin::build_in_pieces(&Pose::hands_on_hips(true), 0.03)
            .mesh
            .to_obj(),
    );
    let tried: usize = pieces
        .split_once(" working surfaces tried")
        .and_then(|(before, _)| before.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of surfaces tried in: {pieces}"));
    assert!(tried >= 2, "{pieces}");
}

#[test]
fn swap_sides_gives_each_left_joint_its_right_twins_place() {
    let s = Scratch::new("swap-sides");
    let obj = mannequin::build(&Pose::named(PoseName::T), 0.03)
        .mesh
        .to_obj();
    let input = s.file("t.obj", obj.as_bytes());
    let extract = |name: &str, swap: bool| {
        let output = s.dir.join(name);
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "extract".as_ref(),
            input.as_os_str(),
            "-q".as_ref(),
            "-o".as_ref(),
            output.as_os_str(),
        ];
        if swap {
            args.push("--swap-sides".as_ref());
        }
        let out = isorig(&args, None);
        assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
        let text = std::fs::read_to_string(&output).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()
    };
    let plain = extract("plain.json", false);
    let swapped = extract("swapped.json", true);
    let joint = |file: &serde_json::Value, name: &str| {
        file["joints"]
            .as_array()
            .unwrap()
            .iter()
            .find(|j| j["name"] == name)
            .map(|j| j["position"].clone())
            .unwrap()
    };
    for (l, r) in [
        ("elbow_l", "elbow_r"),
        ("knee_l", "knee_r"),
        ("hand_tip_l", "hand_tip_r"),
    ] {
        assert_eq!(joint(&swapped, l), joint(&plain, r), "{l}");
        assert_eq!(joint(&swapped, r), joint(&plain, l), "{r}");
    }
    assert_eq!(joint(&swapped, "pelvis"), joint(&plain, "pelvis"));
    assert_eq!(swapped["features"]["hand_l"], plain["features"]["hand_r"]);
    assert_eq!(swapped["sides_swapped"], true);
    assert!(plain.get("sides_swapped").is_none(), "{plain}");
}
