//! `isorig rig` on an OBJ with an MTL and a PNG beside it, all written here:
//! the GLB (and the VRM) carries the materials, the PNG's bytes as they are
//! and the texture coordinates, and the Khronos validator passes it (when
//! `node` and `node_modules/gltf-validator` are there). Paths that leave the
//! OBJ's folder (`..`, absolute, a link out) are warned about and not read;
//! a missing MTL or texture is a warning and the rig is written.

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../crates/isorig-core/tests/common/uv_obj.rs"]
mod uv_obj;
mod validator;

use isorig_core::gltf::parse_glb;
use isorig_core::mannequin::{self, Pose, PoseName};
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use validator::assert_valid;

/// A fresh folder under the system temp dir, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!(
            "isorig-materials-test-{}-{name}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("model/tex")).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn isorig(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_isorig"))
        .args(args)
        .output()
        .unwrap()
}

/// A PNG of `size` × `size` RGBA pixels, written by hand: zlib with stored
/// (uncompressed) deflate blocks, CRC-32 per chunk.
fn png(size: u32) -> Vec<u8> {
    let mut raw = Vec::new();
    for y in 0..size {
        raw.push(0); // no filter
        for x in 0..size {
            raw.extend_from_slice(&[(x * 255 / size) as u8, (y * 255 / size) as u8, 128, 255]);
        }
    }
    let mut zlib = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = raw.chunks(65_535).collect();
    for (k, block) in blocks.iter().enumerate() {
        let len = block.len() as u16;
        zlib.push(u8::from(k + 1 == blocks.len()));
        zlib.extend_from_slice(&len.to_le_bytes());
        zlib.extend_from_slice(&(!len).to_le_bytes());
        zlib.extend_from_slice(block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &byte in &raw {
        a = (a + u32::from(byte)) % 65_521;
        b = (b + a) % 65_521;
    }
    zlib.extend_from_slice(&((b << 16) | a).to_be_bytes());
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&size.to_be_bytes());
    ihdr.extend_from_slice(&size.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    for (kind, data) in [(b"IHDR", ihdr), (b"IDAT", zlib), (b"IEND", Vec::new())] {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let start = out.len();
        out.extend_from_slice(kind);
        out.extend_from_slice(&data);
        let crc = crc32(&out[start..]);
        out.extend_from_slice(&crc.to_be_bytes());
    }
    out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in bytes {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// The T-posed mannequin with texture coordinates, naming `man.mtl`; its
/// first half of faces in material `skin`, the rest in `cloth`.
fn textured_obj() -> String {
    let m = mannequin::build(&Pose::named(PoseName::T), 0.02);
    let text = uv_obj::obj_text_with_uvs(&m.mesh, m.height);
    let faces = text.lines().filter(|l| l.starts_with("f ")).count();
    let mut out = String::from("mtllib man.mtl\n");
    let mut face = 0;
    for line in text.lines() {
        if line.starts_with("f ") {
            if face == 0 {
                out += "usemtl skin\n";
            } else if face == faces / 2 {
                out += "usemtl cloth\n";
            }
            face += 1;
        }
        out += line;
        out += "\n";
    }
    out
}

fn glb_json(path: &Path) -> (Value, Vec<u8>) {
    parse_glb(&fs::read(path).unwrap()).unwrap()
}

fn index(v: &Value) -> usize {
    v.as_u64().unwrap() as usize
}

#[test]
fn a_textured_obj_comes_out_a_textured_glb_and_vrm() {
    let s = Scratch::new("textured");
    let dir = s.0.join("model");
    let texture = png(16);
    fs::write(dir.join("tex/skin.png"), &texture).unwrap();
    fs::write(
        dir.join("man.mtl"),
        "newmtl skin\nKd 0.8 0.8 0.8\nmap_Kd tex\\skin.png\nnewmtl cloth\nKd 0.2 0.3 0.4\n",
    )
    .unwrap();
    let input = dir.join("man.obj");
    fs::write(&input, textured_obj()).unwrap();
    let out = isorig(&["rig".as_ref(), input.as_os_str()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let vrm = dir.join("man.vrm");
    let out = isorig(&[
        "rig".as_ref(),
        input.as_os_str(),
        "--bones".as_ref(),
        "vrm".as_ref(),
        "-q".as_ref(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let glb = dir.join("man.glb");
    for file in [&glb, &vrm] {
        let (json, bin) = glb_json(file);
        let primitives = json["meshes"][0]["primitives"].as_array().unwrap();
        assert_eq!(primitives.len(), 2, "{file:?}");
        let names: Vec<&str> = primitives
            .iter()
            .map(|p| {
                json["materials"][index(&p["material"])]["name"]
                    .as_str()
                    .unwrap()
            })
            .collect();
        assert_eq!(names, ["skin", "cloth"]);
        let skin = &json["materials"][index(&primitives[0]["material"])]["pbrMetallicRoughness"];
        let cloth = &json["materials"][index(&primitives[1]["material"])]["pbrMetallicRoughness"];
        assert_eq!(
            cloth["baseColorFactor"],
            serde_json::json!([0.2f32, 0.3f32, 0.4f32, 1.0])
        );
        assert!(cloth.get("baseColorTexture").is_none());
        let t = &json["textures"][index(&skin["baseColorTexture"]["index"])];
        assert_eq!(json["samplers"].as_array().unwrap().len(), 1);
        let image = &json["images"][index(&t["source"])];
        assert_eq!(image["mimeType"], "image/png");
        let view = &json["bufferViews"][index(&image["bufferView"])];
        let at = index(&view["byteOffset"]);
        assert_eq!(index(&view["byteLength"]), texture.len());
        assert_eq!(
            &bin[at..at + texture.len()],
            &texture[..],
            "the PNG as it is"
        );
        let attributes = &primitives[0]["attributes"];
        let count = |name: &str| index(&json["accessors"][index(&attributes[name])]["count"]);
        assert_eq!(count("TEXCOORD_0"), count("POSITION"));
        assert!(count("POSITION") > 1000);
        assert_eq!(primitives[1]["attributes"], *attributes);
    }
    assert_valid(&[glb, vrm]);
}

#[test]
fn paths_out_of_the_folder_are_warned_about_and_not_read() {
    let s = Scratch::new("escape");
    let dir = s.0.join("model");
    let secret = png(8);
    fs::write(s.0.join("secret.png"), &secret).unwrap();
    fs::write(s.0.join("other.mtl"), "newmtl cloth\nKd 1 0 0\n").unwrap();
    let mut mtl = String::from("newmtl skin\nmap_Kd ../secret.png\nnewmtl cloth\nKd 0 1 0\n");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(s.0.join("secret.png"), dir.join("tex/link.png")).unwrap();
        mtl += "map_Kd tex/link.png\n";
    }
    fs::write(dir.join("man.mtl"), mtl).unwrap();
    let obj = textured_obj().replace("mtllib man.mtl\n", "mtllib ../other.mtl\nmtllib man.mtl\n");
    let input = dir.join("man.obj");
    fs::write(&input, obj).unwrap();
    let out = isorig(&["rig".as_ref(), input.as_os_str()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: material library '../other.mtl' leaves the OBJ's folder"),
        "{err}"
    );
    assert!(
        err.contains("warning: texture '../secret.png' leaves the OBJ's folder"),
        "{err}"
    );
    #[cfg(unix)]
    assert!(
        err.contains("'tex/link.png' is a link out of the OBJ's folder"),
        "{err}"
    );
    let glb = dir.join("man.glb");
    let (json, bin) = glb_json(&glb);
    assert!(json.get("images").is_none());
    assert!(!bin.windows(secret.len()).any(|w| w == secret));
    // The MTL inside the folder was read: cloth is its green, not other.mtl's red.
    let materials = json["materials"].as_array().unwrap();
    let cloth = materials.iter().find(|m| m["name"] == "cloth").unwrap();
    assert_eq!(cloth["pbrMetallicRoughness"]["baseColorFactor"][1], 1.0);
    assert_valid(&[glb]);
}

#[test]
fn a_missing_mtl_or_texture_is_a_warning_and_the_rig_is_written() {
    let s = Scratch::new("missing");
    let dir = s.0.join("model");
    let input = dir.join("man.obj");
    fs::write(&input, textured_obj()).unwrap();
    let out = isorig(&["rig".as_ref(), input.as_os_str()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: material library 'man.mtl' not found beside the OBJ"),
        "{err}"
    );
    let no_mtl = dir.join("man.glb");
    assert!(no_mtl.exists());
    fs::write(dir.join("man.mtl"), "newmtl skin\nmap_Kd gone.png\n").unwrap();
    let out_path = dir.join("again.glb");
    let out = isorig(&[
        "rig".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out_path.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("texture 'gone.png' not found"), "{err}");
    assert!(err.contains("'cloth' not defined in the MTL"), "{err}");
    assert_valid(&[no_mtl, out_path]);
}
