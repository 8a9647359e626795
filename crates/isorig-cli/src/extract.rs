//! `isorig extract`: one mesh in, one skeleton file out.

use crate::args::{ExtractArgs, Output};
use crate::files;
use crate::Failure;
use isorig_core::debug::{AttemptRecord, DebugData};
use isorig_core::{Error, Extraction, Options};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// IN's stem + `.skeleton.json`, in IN's folder.
pub fn default_output(input: &Path) -> PathBuf {
    files::beside(input, ".skeleton.json")
}

/// Exit code for a pipeline error: a bad option is the user's usage error.
pub fn exit_code(e: &Error) -> u8 {
    match e {
        Error::BadOption(_) => 2,
        _ => 1,
    }
}

/// Read the file, let its text go, then weld and extract: the text is a
/// second copy of the mesh, as large as the welding's working memory in the
/// largest files (a 434 MB file of 4.8M vertices: 1.37 GB at the peak with
/// the text kept through the run).
fn load_then_extract(bytes: Vec<u8>, options: &Options) -> Result<Extraction, Error> {
    options.validate()?;
    let start = Instant::now();
    let ms = || start.elapsed().as_secs_f64() * 1000.0;
    let read = isorig_core::input::read_obj(&bytes, options.limits)?;
    drop(bytes);
    let loaded = read.clean()?;
    let load_ms = ms();
    let mut extraction = isorig_core::extract_loaded_with(&loaded, options, &ms, &mut |_| {})?;
    let timings = &mut extraction.skeleton.timings_ms;
    timings.insert("load".into(), load_ms);
    if let Some(total) = timings.get_mut("total") {
        *total += load_ms;
    }
    Ok(extraction)
}

pub fn run(a: &ExtractArgs) -> Result<(), Failure> {
    let name = a.input.display().to_string();
    let fail = |code: u8, why: String| Failure {
        code,
        message: format!("{name}: {why}"),
    };
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| Output::File(default_output(&a.input)));
    let dump = a.dump.clone().map(Output::File);
    let mut wanted = vec![("skeleton", &output)];
    if let Some(d) = &dump {
        wanted.push(("debug dump", d));
    }
    let targets = files::plan_outputs(&a.input, &wanted).map_err(|f| fail(f.code, f.message))?;

    let bytes = files::read_input(&a.input).map_err(|why| fail(1, why))?;
    let start = Instant::now();
    let extraction = files::catch_panic(move || load_then_extract(bytes, &a.options))
        .map_err(|why| fail(101, why))?
        .map_err(|e| fail(exit_code(&e), e.to_string()))?;
    let wall_ms = start.elapsed().as_secs_f64() * 1000.0;

    let skeleton = &extraction.skeleton;
    let mut skeleton_json = skeleton.to_json();
    skeleton_json.push('\n');
    let dump_json = match &a.dump {
        None => None,
        Some(_) => {
            let fallback = DebugData::default();
            let dump = Dump {
                debug: extraction.debug.as_ref().unwrap_or(&fallback),
                attempts: &extraction.attempts,
            };
            let json = serde_json::to_string(&dump)
                .map_err(|e| fail(1, format!("cannot encode the debug data: {e}")))?;
            Some(json)
        }
    };

    let mut outputs: Vec<(&files::Target, &[u8])> = vec![(&targets[0], skeleton_json.as_bytes())];
    if let (Some(json), Some(target)) = (&dump_json, targets.get(1)) {
        outputs.push((target, json.as_bytes()));
    }
    files::write_outputs(&outputs).map_err(|why| fail(1, why))?;
    let out_label = &targets[0].shown;

    if !a.quiet {
        for w in &skeleton.warnings {
            eprintln!("isorig: {name}: warning: {w}");
        }
        if a.dump.is_some() && extraction.debug.is_none() {
            eprintln!(
                "isorig: {name}: warning: the pipeline kept no debug data; the dump is empty"
            );
        }
        let pipeline = skeleton
            .timings_ms
            .get("total")
            .map(|t| format!(" (pipeline {t:.0} ms)"))
            .unwrap_or_default();
        let dump = a
            .dump
            .as_ref()
            .map(|d| format!(", debug -> {}", d.display()))
            .unwrap_or_default();
        eprintln!(
            "isorig: {name}: {} joints in {wall_ms:.0} ms{pipeline}{} -> {out_label}{dump}",
            skeleton.joints.len(),
            surfaces_tried(extraction.attempts.len()),
        );
    }
    Ok(())
}

/// The `--dump` file: the debug data, and every working surface the search
/// tried (`attempts`: its name, milliseconds and what came of it).
#[derive(serde::Serialize)]
struct Dump<'a> {
    #[serde(flatten)]
    debug: &'a DebugData,
    attempts: &'a [AttemptRecord],
}

/// What the summary line says of the search: nothing when the first working
/// surface was the one (a clean closed mesh), how many were tried otherwise.
fn surfaces_tried(attempts: usize) -> String {
    if attempts > 1 {
        format!(", {attempts} working surfaces tried")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_output_sits_beside_the_input() {
        assert_eq!(
            default_output(Path::new("dir/sub/man.obj")),
            PathBuf::from("dir/sub/man.skeleton.json")
        );
        assert_eq!(
            default_output(Path::new("man")),
            PathBuf::from("man.skeleton.json")
        );
    }
}
