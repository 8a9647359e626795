//! An OBJ's materials: the MTL files its `mtllib` names and the textures
//! they name, resolved from the [`MaterialGroups`] the reader kept.
//!
//! The crate reads no files: the caller gives a [`Fetch`] that returns a
//! file's bytes by its path relative to the OBJ's folder (the CLI reads the
//! folder, the page looks among the files dropped with the OBJ). Every name
//! goes through [`relative_path`] first, so a path that leaves the folder
//! (`..`, an absolute path, a drive or a URL) is never asked for, on either
//! side. Whatever cannot be had (a missing MTL, a missing texture, a format
//! glTF does not carry) is a warning in words, never a failure: the rig is
//! written, without that material's texture.
//!
//! What is kept of a material: its name, `Kd` (base colour), `d` or `Tr`
//! (opacity) and `map_Kd` (the texture, PNG or JPEG, kept as its bytes).
//! With a texture the base colour is white: the texture is the colour the
//! artist painted, and exporters write a `Kd` of 0.8 beside it by default
//! (Blender), which would only darken it.

use super::lines::{for_each_line, number, Line};
use super::obj::{MaterialGroups, NO_MATERIAL};
use std::collections::HashMap;

/// Gives a file's bytes by its path relative to the OBJ's folder (`/`
/// between folders, no `.` or `..`), refusing one over `limit` bytes; the
/// error says why in words ("not found", "a link out of the folder").
pub type Fetch<'a> = &'a mut dyn FnMut(&str, usize) -> Result<Vec<u8>, String>;

/// An MTL file is text of a few kilobytes; 16 MB is far past any exporter's.
pub const MAX_LIBRARY_BYTES: usize = 16 << 20;
/// A texture of 8192² pixels compressed as PNG runs to 30-100 MB; the GLB
/// holds it as it is, and a browser tab holds the GLB twice while it loads.
pub const MAX_TEXTURE_BYTES: usize = 128 << 20;
/// Names listed in one warning.
const LISTED: usize = 6;

/// A material of the rigged file.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear RGBA, each in 0..=1; alpha below 1 is blended.
    pub base_colour: [f32; 4],
    /// Index in [`Materials::textures`].
    pub texture: Option<usize>,
}

/// A texture as read: PNG or JPEG bytes, not decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Its path relative to the OBJ's folder.
    pub path: String,
    pub bytes: Vec<u8>,
    /// `image/png` or `image/jpeg`.
    pub mime: &'static str,
}

/// The materials of a rigged OBJ.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Materials {
    /// One per name of [`MaterialGroups::names`], same order.
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    /// [`MaterialGroups::runs`]: which triangles use which material.
    pub runs: Vec<(u32, u32)>,
    pub warnings: Vec<String>,
}

impl Materials {
    /// No material to write: the rigged file has one primitive, as before.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty() || self.runs.is_empty()
    }

    /// Drop the textures (a mesh without texture coordinates cannot show
    /// them), saying so.
    pub fn without_textures(&mut self, why: &str) {
        if self.textures.is_empty() {
            return;
        }
        self.warnings.push(format!(
            "{} texture{} left out: {why}",
            self.textures.len(),
            if self.textures.len() == 1 { "" } else { "s" }
        ));
        self.textures.clear();
        for m in &mut self.materials {
            m.texture = None;
        }
    }
}

/// A material given as it is, not from an MTL (a glTF file's, read by the
/// page): its name, base colour and texture image, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenMaterial {
    pub name: String,
    pub base_colour: [f32; 4],
    pub image: Option<Result<Vec<u8>, String>>,
}

/// [`Materials`] from materials given as they are, and the material of each
/// triangle (an index into `given`; any other number is none).
pub fn given_materials(given: Vec<GivenMaterial>, per_triangle: &[u32]) -> Materials {
    let mut out = Materials::default();
    if given.is_empty() || given.len() > super::obj::MAX_MATERIALS {
        if !given.is_empty() {
            out.warnings.push(format!(
                "{} materials, more than the {} kept: written without them",
                given.len(),
                super::obj::MAX_MATERIALS
            ));
        }
        return out;
    }
    for (t, &m) in per_triangle.iter().enumerate() {
        let m = if (m as usize) < given.len() {
            m
        } else {
            NO_MATERIAL
        };
        if out.runs.last().map(|r| r.1) != Some(m) {
            out.runs.push((t as u32, m));
        }
    }
    for g in given {
        let colour = g.base_colour.map(|c| {
            if c.is_finite() {
                c.clamp(0.0, 1.0)
            } else {
                1.0
            }
        });
        let texture = match g.image {
            None => None,
            Some(Ok(bytes)) => match image_type(&bytes) {
                Some(mime) => {
                    out.textures.push(Texture {
                        path: g.name.clone(),
                        bytes,
                        mime,
                    });
                    Some(out.textures.len() - 1)
                }
                None => {
                    out.warnings.push(format!(
                        "the texture of material '{}' is neither PNG nor JPEG (the only images a GLB carries); left out",
                        shown(&g.name)
                    ));
                    None
                }
            },
            Some(Err(why)) => {
                out.warnings.push(format!(
                    "the texture of material '{}' {why}; left out",
                    shown(&g.name)
                ));
                None
            }
        };
        out.materials.push(Material {
            name: g.name,
            base_colour: colour,
            texture,
        });
    }
    out
}

/// A material as an MTL file defines it.
#[derive(Debug, Clone, Default, PartialEq)]
struct Defined {
    diffuse: Option<[f32; 3]>,
    /// `d`, or 1 - `Tr`.
    opacity: Option<f32>,
    /// `map_Kd`'s file name as written.
    map: Option<String>,
    /// The MTL file's folder, relative to the OBJ's ("" beside it).
    folder: String,
}

/// Read the MTL files and textures `groups` names, through `fetch`.
pub fn resolve_materials(groups: &MaterialGroups, fetch: Fetch) -> Materials {
    let mut out = Materials {
        runs: groups.runs.clone(),
        ..Materials::default()
    };
    if groups.runs.is_empty() {
        return out;
    }
    let defined = read_libraries(&groups.libraries, fetch, &mut out.warnings);
    let mut missing = Vec::new();
    let mut textures: HashMap<String, Option<usize>> = HashMap::new();
    for name in &groups.names {
        let mut material = Material {
            name: name.clone(),
            base_colour: [1.0; 4],
            texture: None,
        };
        match defined.get(name.as_str()) {
            None => missing.push(name.as_str()),
            Some(d) => {
                if let Some([r, g, b]) = d.diffuse {
                    material.base_colour = [r, g, b, 1.0];
                }
                if let Some(map) = &d.map {
                    material.texture = texture(map, d, fetch, &mut textures, &mut out);
                    if material.texture.is_some() {
                        material.base_colour = [1.0; 4];
                    }
                }
                material.base_colour[3] = d.opacity.unwrap_or(1.0);
            }
        }
        out.materials.push(material);
    }
    if !missing.is_empty() && !defined.is_empty() {
        out.warnings.push(format!(
            "material{} {} not defined in the MTL; written plain white",
            if missing.len() == 1 { "" } else { "s" },
            listed(&missing)
        ));
    } else if !missing.is_empty() && groups.libraries.is_empty() {
        out.warnings.push(format!(
            "the OBJ uses material{} {} but names no MTL file (mtllib); written plain white",
            if missing.len() == 1 { "" } else { "s" },
            listed(&missing)
        ));
    }
    if groups.dropped > 0 {
        out.warnings.push(format!(
            "{} more materials past the first {}: their faces are written without a material",
            groups.dropped,
            super::obj::MAX_MATERIALS
        ));
    }
    out
}

/// The materials of every MTL file `libraries` names, by name (the first
/// definition of a name wins, as readers do).
fn read_libraries(
    libraries: &[String],
    fetch: Fetch,
    warnings: &mut Vec<String>,
) -> HashMap<String, Defined> {
    let mut defined = HashMap::new();
    for statement in libraries {
        // `mtllib a.mtl b.mtl` names two files, but exporters also write a
        // file name with spaces as it is: the whole text is tried first.
        let whole = fetch_library(statement, fetch);
        let words: Vec<&str> = statement.split_whitespace().collect();
        let found: Vec<(String, Result<Vec<u8>, String>)> = match whole {
            (path, Ok(bytes)) => vec![(path, Ok(bytes))],
            first if words.len() < 2 => vec![first],
            _ => words.iter().map(|w| fetch_library(w, fetch)).collect(),
        };
        for (path, read) in found {
            match read {
                Ok(bytes) => {
                    let folder = path.rsplit_once('/').map_or("", |(f, _)| f).to_string();
                    for (name, mut d) in parse_mtl(&bytes) {
                        d.folder.clone_from(&folder);
                        defined.entry(name).or_insert(d);
                    }
                }
                Err(why) => warnings.push(format!(
                    "material library '{}' {why}; its materials are written plain white",
                    shown(&path)
                )),
            }
        }
    }
    defined
}

/// A library's path and its bytes, or why there are none.
fn fetch_library(name: &str, fetch: Fetch) -> (String, Result<Vec<u8>, String>) {
    match relative_path("", name) {
        Ok(path) => {
            let read = fetch(&path, MAX_LIBRARY_BYTES);
            (path, read)
        }
        Err(why) => (name.to_string(), Err(why)),
    }
}

/// The texture `map` of material `d`, read once per path; `None` with a
/// warning when it cannot be had.
fn texture(
    map: &str,
    d: &Defined,
    fetch: Fetch,
    seen: &mut HashMap<String, Option<usize>>,
    out: &mut Materials,
) -> Option<usize> {
    let path = match relative_path(&d.folder, map) {
        Ok(path) => path,
        Err(why) => {
            if seen.insert(map.to_string(), None).is_none() {
                out.warnings.push(format!(
                    "texture '{}' {why}; not read, the material is untextured",
                    shown(map)
                ));
            }
            return None;
        }
    };
    if let Some(&known) = seen.get(&path) {
        return known;
    }
    let read = fetch(&path, MAX_TEXTURE_BYTES).and_then(|bytes| match image_type(&bytes) {
        Some(mime) => Ok((bytes, mime)),
        None => Err("is neither PNG nor JPEG (the only images a GLB carries)".to_string()),
    });
    let index = match read {
        Ok((bytes, mime)) => {
            out.textures.push(Texture {
                path: path.clone(),
                bytes,
                mime,
            });
            Some(out.textures.len() - 1)
        }
        Err(why) => {
            out.warnings.push(format!(
                "texture '{}' {why}; the material is untextured",
                shown(&path)
            ));
            None
        }
    };
    seen.insert(path, index);
    index
}

/// `image/png` or `image/jpeg` by the file's first bytes (a PNG's signature
/// and header chunk, a JPEG's start-of-image marker), else `None`.
pub fn image_type(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.get(12..16) == Some(b"IHDR") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else {
        None
    }
}

/// `name` (as an MTL or OBJ writes it, `\` or `/` between folders) as a path
/// relative to the OBJ's folder, from `folder` (relative to the OBJ's too).
/// Refused, in words: an absolute path, a drive or a URL, and a path whose
/// `..` climbs out of the OBJ's folder.
pub fn relative_path(folder: &str, name: &str) -> Result<String, String> {
    let name = name.trim();
    let name = name
        .strip_prefix('"')
        .and_then(|n| n.strip_suffix('"'))
        .unwrap_or(name)
        .replace('\\', "/");
    if name.is_empty() {
        return Err("is an empty name".into());
    }
    if name.contains('\0') {
        return Err("holds a NUL byte".into());
    }
    let first = name.split('/').next().unwrap_or("");
    if name.starts_with('/') || first.contains(':') {
        return Err(
            "is an absolute path (only files in the OBJ's folder or below it are read)".into(),
        );
    }
    let mut parts: Vec<&str> = folder.split('/').filter(|p| !p.is_empty()).collect();
    for part in name.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(
                        "leaves the OBJ's folder (only files in it or below it are read)".into(),
                    );
                }
            }
            p => parts.push(p),
        }
    }
    if parts.is_empty() {
        return Err("names a folder, not a file".into());
    }
    Ok(parts.join("/"))
}

/// The materials an MTL file defines, in file order.
fn parse_mtl(bytes: &[u8]) -> Vec<(String, Defined)> {
    let mut out: Vec<(String, Defined)> = Vec::new();
    // Never fails: the closure returns Ok for every line.
    let _ = for_each_line(bytes, |line| {
        let mut words = line.words();
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        let keyword = keyword.to_ascii_lowercase();
        if keyword == b"newmtl" {
            let name = String::from_utf8_lossy(line.rest()).into_owned();
            out.push((name, Defined::default()));
            return Ok(());
        }
        let Some((_, d)) = out.last_mut() else {
            return Ok(());
        };
        match keyword.as_slice() {
            b"kd" => d.diffuse = colour(words).or(d.diffuse),
            b"d" => d.opacity = fraction(words.find(|w| *w != b"-halo")).or(d.opacity),
            b"tr" if d.opacity.is_none() => d.opacity = fraction(words.next()).map(|t| 1.0 - t),
            b"map_kd" => {
                let file = map_file(line);
                if !file.is_empty() {
                    d.map = Some(String::from_utf8_lossy(file).into_owned());
                }
            }
            _ => {}
        }
        Ok(())
    });
    for (_, d) in &mut out {
        // A material all but invisible is more likely an exporter writing
        // `Tr` the wrong way round than a body meant to vanish.
        if d.opacity.is_some_and(|o| o < MIN_OPACITY) {
            d.opacity = None;
        }
    }
    out
}

/// Opacity below which `d` or `Tr` is not believed (see [`parse_mtl`]).
const MIN_OPACITY: f32 = 0.05;

/// `Kd r g b` (one number is grey), each clamped to 0..=1.
fn colour<'a>(mut words: impl Iterator<Item = &'a [u8]>) -> Option<[f32; 3]> {
    let r = fraction(words.next())?;
    let (g, b) = match (fraction(words.next()), fraction(words.next())) {
        (Some(g), Some(b)) => (g, b),
        _ => (r, r),
    };
    Some([r, g, b])
}

fn fraction(word: Option<&[u8]>) -> Option<f32> {
    let x = number(word?)? as f32;
    x.is_finite().then(|| x.clamp(0.0, 1.0))
}

/// `map_Kd`'s file name: the line after the keyword and its options
/// (`-s 1 1 1`, `-clamp on`, ...), spaces in the name kept.
fn map_file<'a>(line: &Line<'a>) -> &'a [u8] {
    let mut rest = line.rest();
    loop {
        let (word, after) = split_word(rest);
        let arguments = match word.to_ascii_lowercase().as_slice() {
            b"-blendu" | b"-blendv" | b"-cc" | b"-clamp" | b"-imfchan" | b"-texres" | b"-boost"
            | b"-bm" | b"-type" => 1,
            b"-mm" => 2,
            b"-o" | b"-s" | b"-t" => 3,
            _ => return rest,
        };
        rest = after;
        for _ in 0..arguments {
            let (argument, after) = split_word(rest);
            // -o, -s and -t take one to three numbers.
            if arguments == 3 && number(argument).is_none() {
                break;
            }
            rest = after;
        }
    }
}

/// The first word of `text` (which starts with no blank) and what follows
/// it, its leading blanks skipped.
fn split_word(text: &[u8]) -> (&[u8], &[u8]) {
    let blank = |b: &u8| matches!(b, b' ' | b'\t' | 0x0b | 0x0c);
    let end = text.iter().position(blank).unwrap_or(text.len());
    let rest = &text[end..];
    let skip = rest.iter().position(|b| !blank(b)).unwrap_or(rest.len());
    (&text[..end], &rest[skip..])
}

/// A name for a warning: control characters replaced, cut short.
pub fn shown(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    match clean.char_indices().nth(60) {
        Some((cut, _)) => format!("{}…", &clean[..cut]),
        None => clean,
    }
}

fn listed(names: &[&str]) -> String {
    let mut text: Vec<String> = names
        .iter()
        .take(LISTED)
        .map(|n| format!("'{}'", shown(n)))
        .collect();
    if names.len() > LISTED {
        text.push(format!("and {} more", names.len() - LISTED));
    }
    text.join(", ")
}

#[cfg(test)]
mod tests;
