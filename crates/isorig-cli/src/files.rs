//! Reading inputs with clear refusals, writing outputs whole or not at all, and
//! turning a panic in the pipeline into one line of text.

use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Larger inputs are refused before reading. The core stops at 5M vertices and
/// 10M triangles: as `v x y z` and `f a b c` lines at full float precision,
/// about 40 and 26 bytes a line, that is 200 + 260 MB, so a mesh at the core's
/// limits fits. The whole file is held in memory while it is parsed, on top of
/// the mesh itself; 512 MB keeps a run's peak under about 1 GB. Normals and
/// texture coordinates can take a mesh near the vertex limit past the cap; such
/// a mesh is far finer than a skeleton needs.
pub const MAX_INPUT_BYTES: u64 = 512 * 1024 * 1024;

fn io_reason(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file".into(),
        io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            // Drop the "(os error N)" tail: the words are what the user needs.
            let s = e.to_string();
            match s.find(" (os error") {
                Some(i) => s[..i].to_string(),
                None => s,
            }
        }
    }
}

fn megabytes(bytes: u64) -> u64 {
    bytes / (1024 * 1024)
}

/// What a path that is not a regular file is, for messages.
fn kind_of(t: fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Read a whole input file, refusing directories, missing files, anything that
/// is not a regular file, and files over [`MAX_INPUT_BYTES`]. The message names
/// the problem, not the path.
///
/// Pipes and devices are refused rather than read with a cap and a timeout: a
/// named pipe with no writer blocks in `open` itself, a device such as
/// `/dev/zero` never ends, and neither has a size to check before reading;
/// a mesh can always be saved to a file first.
pub fn read_input(path: &Path) -> Result<Vec<u8>, String> {
    let meta = fs::metadata(path).map_err(|e| io_reason(&e))?;
    if meta.is_dir() {
        return Err("is a directory, not an OBJ file".into());
    }
    if !meta.is_file() {
        return Err(format!(
            "is {}, not a regular file; save the mesh to a file and give that",
            kind_of(meta.file_type())
        ));
    }
    let limit = megabytes(MAX_INPUT_BYTES);
    if meta.len() > MAX_INPUT_BYTES {
        return Err(format!(
            "the file is {} MB, larger than the {limit} MB limit; decimate the mesh first",
            megabytes(meta.len())
        ));
    }
    let file = File::open(path).map_err(|e| io_reason(&e))?;
    // The size is a hint (a file may grow while it is read, and files under
    // /proc say 0): reading stops one byte past the limit whatever it says, and
    // the buffer grows as bytes arrive beyond it.
    let mut bytes = Vec::with_capacity(meta.len() as usize + 1);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read it: {}", io_reason(&e)))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(format!(
            "the file grew past the {limit} MB limit while it was read; decimate the mesh first"
        ));
    }
    Ok(bytes)
}

/// Write `contents` to `path` through a temporary file in the same folder and a
/// rename, so `path` is either the old file, absent, or the whole new file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), String> {
    let tmp = temp_path_for(path);
    let result = (|| -> io::Result<()> {
        let mut f = File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        format!("cannot write {}: {}", path.display(), io_reason(&e))
    })
}

/// Several outputs that appear together or not at all (as far as a rename allows):
/// every file is written to its temporary first, then all are renamed.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), String> {
    let mut written: Vec<PathBuf> = Vec::new();
    let cleanup = |written: &[PathBuf]| {
        for t in written {
            let _ = fs::remove_file(t);
        }
    };
    for (path, contents) in files {
        let tmp = temp_path_for(path);
        let r = (|| -> io::Result<()> {
            let mut f = File::create(&tmp)?;
            f.write_all(contents)?;
            f.sync_all()
        })();
        if let Err(e) = r {
            let _ = fs::remove_file(&tmp);
            cleanup(&written);
            return Err(format!(
                "cannot write {}: {}",
                path.display(),
                io_reason(&e)
            ));
        }
        written.push(tmp);
    }
    for (i, (path, _)) in files.iter().enumerate() {
        if let Err(e) = fs::rename(&written[i], path) {
            cleanup(&written[i..]);
            return Err(format!(
                "cannot write {}: {}",
                path.display(),
                io_reason(&e)
            ));
        }
    }
    Ok(())
}

fn temp_path_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

thread_local! {
    /// Set while [`catch_panic`] runs: it reports the panic itself.
    static CATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Replace the default panic printout (several lines on stderr) with a hook that
/// keeps the message for [`catch_panic`] to report on one line.
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let line = format!("{}{at}", msg.replace('\n', " "));
        if !CATCHING.with(|c| c.get()) {
            eprintln!("isorig: internal error (please report): panicked: {line}");
            return;
        }
        if let Ok(mut slot) = LAST_PANIC.lock() {
            *slot = Some(line);
        }
    }));
}

/// Run `f`; a panic becomes `Err("internal error: the pipeline panicked: ...")`.
/// The word "panicked" stays in the message on purpose: it is a bug to report.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    let was = CATCHING.with(|c| c.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(was));
    result.map_err(|_| {
        let what = LAST_PANIC
            .lock()
            .ok()
            .and_then(|mut s| s.take())
            .unwrap_or_else(|| "unknown cause".into());
        format!("internal error (please report): the pipeline panicked: {what}")
    })
}

/// IN's file stem + `suffix`, in IN's folder: output files are named after their input.
pub fn beside(input: &std::path::Path, suffix: &str) -> std::path::PathBuf {
    let stem = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".into());
    input.with_file_name(format!("{stem}{suffix}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("isorig-files-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn refuses_directories_and_missing_files() {
        let dir = scratch("refuse");
        assert!(read_input(&dir).unwrap_err().contains("directory"));
        assert_eq!(
            read_input(&dir.join("nope.obj")).unwrap_err(),
            "no such file"
        );
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = scratch("atomic");
        let out = dir.join("a.json");
        write_atomic(&out, b"{}").unwrap();
        assert_eq!(fs::read(&out).unwrap(), b"{}");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
        // A folder that does not exist: error, nothing created.
        assert!(write_atomic(&dir.join("no/such/b.json"), b"{}").is_err());
        let _ = fs::remove_dir_all(&dir);
    }
}
