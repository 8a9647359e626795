use super::*;
use crate::input::{read_obj_with_uvs, LoadLimits, MAX_MATERIALS, NO_MATERIAL};

const PNG: &[u8] = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\0\x01\0\0\0\x01\x08\x06\0\0\0";

/// A folder of files in memory, recording what was asked for.
struct Folder {
    files: HashMap<String, Vec<u8>>,
    asked: Vec<String>,
}

impl Folder {
    fn new(files: &[(&str, &[u8])]) -> Folder {
        Folder {
            files: files
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_vec()))
                .collect(),
            asked: Vec::new(),
        }
    }

    fn resolve(&mut self, obj: &str) -> Materials {
        let mut read = read_obj_with_uvs(obj.as_bytes(), LoadLimits::default()).unwrap();
        let groups = read.take_materials();
        let files = &self.files;
        let asked = &mut self.asked;
        resolve_materials(&groups, &mut |path: &str, limit: usize| {
            asked.push(path.to_string());
            match files.get(path) {
                Some(b) if b.len() <= limit => Ok(b.clone()),
                Some(_) => Err("is too large".into()),
                None => Err("not found".into()),
            }
        })
    }
}

const TWO_TRIANGLES: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n";

#[test]
fn usemtl_runs_follow_the_faces() {
    let obj = format!(
        "{TWO_TRIANGLES}mtllib look.mtl\nf 1 2 3\nusemtl skin\nf 1 3 4\nusemtl\nf 1 2 4\n\
         usemtl cloth\nusemtl skin\nf 2 3 4\nusemtl my coat \nf 1 2 3 4\n"
    );
    let mut read = read_obj_with_uvs(obj.as_bytes(), LoadLimits::default()).unwrap();
    let groups = read.take_materials();
    assert_eq!(groups.libraries, ["look.mtl"]);
    // An empty run (cloth, no faces) is not kept, nor is the name used.
    assert_eq!(groups.names, ["skin", "cloth", "my coat"]);
    let per: Vec<u32> = groups.per_triangle(6).collect();
    assert_eq!(per, [NO_MATERIAL, 0, NO_MATERIAL, 0, 2, 2]);
    // The plain reading keeps none.
    let plain = crate::input::read_obj(obj.as_bytes(), LoadLimits::default());
    let mut plain = plain.ok().unwrap();
    assert_eq!(plain.take_materials(), MaterialGroups::default());
}

#[test]
fn colours_textures_and_opacity_are_read() {
    let mtl = b"# made by hand\nnewmtl skin\nKd 0.8 0.6 0.5\nmap_Kd -s 1 1 1 -clamp on tex/skin map.png\n\
        newmtl glass\r\nkd 2 -1 0.5\r\nTr 0.25\r\nnewmtl ghost\nd 0\nKd 0.5\nnewmtl shade\nd -halo 0.5\n";
    let mut folder = Folder::new(&[("look.mtl", mtl), ("tex/skin map.png", PNG)]);
    let obj = format!(
        "{TWO_TRIANGLES}mtllib look.mtl\nusemtl skin\nf 1 2 3\nusemtl glass\nf 1 3 4\n\
         usemtl ghost\nf 1 2 4\nusemtl shade\nf 2 3 4\n"
    );
    let m = folder.resolve(&obj);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(m.materials.len(), 4);
    assert_eq!(
        m.materials[0].base_colour, [1.0; 4],
        "white under a texture"
    );
    assert_eq!(m.materials[0].texture, Some(0));
    assert_eq!(m.textures[0].bytes, PNG);
    assert_eq!(m.textures[0].mime, "image/png");
    assert_eq!(m.materials[1].base_colour, [1.0, 0.0, 0.5, 0.75]);
    assert_eq!(
        m.materials[2].base_colour,
        [0.5, 0.5, 0.5, 1.0],
        "d 0 not believed"
    );
    assert_eq!(m.materials[3].base_colour[3], 0.5);
    assert_eq!(m.runs.len(), 4);
}

#[test]
fn paths_out_of_the_folder_are_never_asked_for() {
    for bad in [
        "../secret.png",
        "a/../../secret.png",
        "/etc/passwd",
        "\\\\server\\share\\x.png",
        "C:\\Users\\me\\x.png",
        "c:x.png",
        "http://example.com/x.png",
        "..",
        "",
    ] {
        assert!(relative_path("", bad).is_err(), "{bad}");
    }
    assert!(relative_path("sub", "../../x.png").is_err());
    assert_eq!(relative_path("sub", "../x.png").unwrap(), "x.png");
    assert_eq!(
        relative_path("sub", ".\\tex\\x.png").unwrap(),
        "sub/tex/x.png"
    );
    assert_eq!(relative_path("", "\"my tex.png\"").unwrap(), "my tex.png");

    let mtl = b"newmtl skin\nmap_Kd ../secret.png\nnewmtl eye\nmap_Kd /abs/eye.png\n";
    let mut folder = Folder::new(&[("look.mtl", mtl), ("secret.png", PNG)]);
    let obj = format!(
        "{TWO_TRIANGLES}mtllib ../look.mtl\nmtllib look.mtl\nusemtl skin\nf 1 2 3\nusemtl eye\nf 1 3 4\n"
    );
    let m = folder.resolve(&obj);
    assert_eq!(folder.asked, ["look.mtl"], "nothing else was asked for");
    assert!(m.textures.is_empty());
    let text = m.warnings.join("\n");
    assert!(
        text.contains("'../look.mtl' leaves the OBJ's folder"),
        "{text}"
    );
    assert!(
        text.contains("'../secret.png' leaves the OBJ's folder"),
        "{text}"
    );
    assert!(
        text.contains("'/abs/eye.png' is an absolute path"),
        "{text}"
    );
}

#[test]
fn missing_files_and_formats_are_warnings() {
    let obj = format!("{TWO_TRIANGLES}mtllib gone.mtl\nusemtl skin\nf 1 2 3\n");
    let m = Folder::new(&[]).resolve(&obj);
    assert_eq!(m.materials.len(), 1);
    assert_eq!(m.materials[0].base_colour, [1.0; 4]);
    assert!(
        m.warnings[0].contains("'gone.mtl' not found"),
        "{:?}",
        m.warnings
    );

    let mtl = b"newmtl skin\nmap_Kd skin.tga\nnewmtl hair\nmap_Kd hair.png\n";
    let tga = b"\0\0\x02\0\0\0\0\0";
    let mut folder = Folder::new(&[("look.mtl", mtl), ("skin.tga", tga)]);
    let obj = format!(
        "{TWO_TRIANGLES}mtllib look.mtl\nusemtl skin\nf 1 2 3\nusemtl hair\nf 1 3 4\nusemtl eyes\x1b[2J\nf 1 2 4\n"
    );
    let m = folder.resolve(&obj);
    let text = m.warnings.join("\n");
    assert!(
        text.contains("'skin.tga' is neither PNG nor JPEG"),
        "{text}"
    );
    assert!(text.contains("'hair.png' not found"), "{text}");
    assert!(text.contains("'eyes?[2J' not defined"), "{text}");
    assert!(!text.contains('\x1b'));
    assert!(m.textures.is_empty());

    // usemtl without any mtllib: named, plain, and said.
    let obj = format!("{TWO_TRIANGLES}usemtl skin\nf 1 2 3\n");
    let m = Folder::new(&[]).resolve(&obj);
    assert!(
        m.warnings[0].contains("names no MTL file"),
        "{:?}",
        m.warnings
    );
}

#[test]
fn a_flood_of_material_names_is_capped() {
    let mut obj = TWO_TRIANGLES.to_string();
    for k in 0..MAX_MATERIALS + 10 {
        obj += &format!("usemtl m{k}\nf 1 2 3\n");
    }
    let mut read = read_obj_with_uvs(obj.as_bytes(), LoadLimits::default()).unwrap();
    let groups = read.take_materials();
    assert_eq!(groups.names.len(), MAX_MATERIALS);
    assert_eq!(groups.dropped, 10);
    let per: Vec<u32> = groups.per_triangle(MAX_MATERIALS + 10).collect();
    assert_eq!(per[MAX_MATERIALS - 1], MAX_MATERIALS as u32 - 1);
    assert_eq!(per[MAX_MATERIALS], NO_MATERIAL);
    let m = Folder::new(&[]).resolve(&obj);
    assert!(m.warnings.iter().any(|w| w.contains("10 more materials")));
}

#[test]
fn a_library_name_with_spaces_or_several_names() {
    let mut folder = Folder::new(&[
        ("my look.mtl", b"newmtl a\nKd 1 0 0\n"),
        ("b.mtl", b"newmtl b\nKd 0 1 0\n"),
        ("c.mtl", b"newmtl b\nKd 0 0 1\nnewmtl c\nKd 0 0 1\n"),
    ]);
    let obj = format!(
        "{TWO_TRIANGLES}mtllib my look.mtl\nmtllib b.mtl c.mtl\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 4\nusemtl c\nf 1 2 4\n"
    );
    let m = folder.resolve(&obj);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let colours: Vec<[f32; 4]> = m.materials.iter().map(|m| m.base_colour).collect();
    assert_eq!(
        colours,
        [
            [1.0, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0, 1.0]
        ],
        "the first definition of b wins"
    );
}

#[test]
fn images_are_known_by_their_first_bytes() {
    assert_eq!(image_type(PNG), Some("image/png"));
    assert_eq!(
        image_type(b"\xFF\xD8\xFF\xE0\0\x10JFIF"),
        Some("image/jpeg")
    );
    // A PNG signature without its header chunk, a GIF, a WebP, nothing.
    assert_eq!(image_type(&PNG[..12]), None);
    assert_eq!(image_type(b"GIF89a"), None);
    assert_eq!(image_type(b"RIFF\0\0\0\0WEBP"), None);
    assert_eq!(image_type(b""), None);
}
