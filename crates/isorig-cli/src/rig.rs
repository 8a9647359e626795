//! `isorig rig`: one mesh in, one rigged and skinned GLB out.

use crate::args::{Output, RigArgs};
use crate::extract::exit_code;
use crate::files;
use crate::materials::folder_fetch;
use crate::Failure;
use isorig_core::gltf::BoneNames;
use isorig_core::rig::Unwritten;
use isorig_core::{Error, Options};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// IN's stem + `.glb` (`.vrm` with VRM bone names: a VRM 1.0 file), in IN's folder.
pub fn default_output(input: &Path, bones: BoneNames) -> PathBuf {
    files::beside(
        input,
        if bones == BoneNames::Vrm {
            ".vrm"
        } else {
            ".glb"
        },
    )
}

/// Read the file, let its text go, read the materials it names from
/// `folder` (the OBJ's), then weld, extract and bind (see
/// `extract::load_then_extract`; a 434 MB file of 4.8M vertices: 1.95 GB at
/// the peak with the text kept through the run). The GLB is left for `run`
/// to stream to its destination once the loaded mesh is let go: held whole,
/// it took the same file's peak from 0.95 to 1.52 GB.
fn load_then_rig(bytes: Vec<u8>, folder: &Path, options: &Options) -> Result<Unwritten, Error> {
    options.validate()?;
    let start = Instant::now();
    let ms = || start.elapsed().as_secs_f64() * 1000.0;
    let mut read = isorig_core::input::read_obj_with_uvs(&bytes, options.limits)?;
    drop(bytes);
    let materials =
        isorig_core::input::resolve_materials(&read.take_materials(), &mut folder_fetch(folder));
    let (loaded, uvs) = read.clean_with_uvs()?;
    isorig_core::rig_loaded_with(
        &loaded,
        uvs.as_ref(),
        Some(materials),
        options,
        &ms,
        &mut |_| {},
        0.0,
    )
}

pub fn run(a: &RigArgs) -> Result<(), Failure> {
    let name = a.input.display().to_string();
    let fail = |code: u8, why: String| Failure {
        code,
        message: format!("{name}: {why}"),
    };
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| Output::File(default_output(&a.input, a.options.bones)));
    let kind = if a.options.bones == BoneNames::Vrm {
        "VRM"
    } else {
        "GLB"
    };
    let targets =
        files::plan_outputs(&a.input, &[(kind, &output)]).map_err(|f| fail(f.code, f.message))?;

    let bytes = files::read_input(&a.input).map_err(|why| fail(1, why))?;
    let start = Instant::now();
    let folder = a.input.parent().unwrap_or(Path::new("")).to_path_buf();
    let rigged = files::catch_panic(move || load_then_rig(bytes, &folder, &a.options))
        .map_err(|why| fail(101, why))?
        .map_err(|e| fail(exit_code(&e), e.to_string()))?;
    // Streamed from the mesh: a GLB of millions of vertices is as large as
    // the mesh, and is never held whole in memory.
    let export_start = Instant::now();
    let glb = rigged
        .binding
        .glb()
        .map_err(|e| fail(exit_code(&e), e.to_string()))?;
    files::stream_outputs(&[(&targets[0], &|out| glb.write_to(out))])
        .map_err(|why| fail(1, why))?;
    let export_ms = export_start.elapsed().as_secs_f64() * 1000.0;
    let wall_ms = start.elapsed().as_secs_f64() * 1000.0;
    let out_label = &targets[0].shown;

    if !a.quiet {
        for w in &rigged.warnings {
            eprintln!("isorig: {name}: warning: {w}");
        }
        let ms = |k: &str| rigged.timings_ms.get(k).copied().unwrap_or(0.0);
        eprintln!(
            "isorig: {name}: {} vertices, {} joints ({} names) in {wall_ms:.0} ms \
             (skeleton {:.0} ms, weights {:.0} ms, export {export_ms:.0} ms) -> {out_label} ({:.0} KB)",
            rigged.binding.mesh.positions.len(),
            rigged.binding.rig.joints.len(),
            a.options.bones.name(),
            ms("load") + ms("extract"),
            ms("weights"),
            glb.len() as f64 / 1024.0
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_output_sits_beside_the_input() {
        assert_eq!(
            default_output(Path::new("dir/man.obj"), BoneNames::Canonical),
            PathBuf::from("dir/man.glb")
        );
        assert_eq!(
            default_output(Path::new("man"), BoneNames::Mixamo),
            PathBuf::from("man.glb")
        );
        assert_eq!(
            default_output(Path::new("dir/man.obj"), BoneNames::Vrm),
            PathBuf::from("dir/man.vrm")
        );
    }
}
