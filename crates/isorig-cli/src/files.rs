//! Reading inputs with clear refusals, writing outputs whole or not at all, and
//! turning a panic in the pipeline into one line of text.

use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::args::Output;
use crate::Failure;

/// Larger inputs are refused before reading. The core stops at 5M vertices and
/// 10M triangles: as `v x y z` and `f a b c` lines at full float precision,
/// about 40 and 26 bytes a line, that is 200 + 260 MB, so a mesh at the core's
/// limits fits. The text is held while it is parsed and let go before the
/// mesh is welded, and the cap bounds its share. Measured peaks (release
/// build): a 512 MB file of comments around a 52k-vertex human, 0.55 GB; a
/// 512 MB file of one face of 10M corners, 0.64 GB; 434 MB of text for 4.8M
/// vertices and 9.6M triangles, 0.95 GB extracting and rigging alike (the
/// welding's peak; the rigged file is streamed to disk, not held), and
/// 0.96 GB at the limits (5.0M vertices, 10M triangles, 433 MB). A 459 MB
/// file whose every triangle corner has its own texture coordinates (10M,
/// the limit, so 9.9M vertices exported) rigs in 0.94 GB. Normals and
/// texture coordinates can take a mesh near the vertex limit past the cap;
/// such a mesh is far finer than a skeleton needs.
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

/// Rounded up to a tenth, so a file one byte over the limit does not read as
/// the limit itself.
fn megabytes(bytes: u64) -> f64 {
    (bytes as f64 / (1024.0 * 1024.0) * 10.0).ceil() / 10.0
}

fn is_char_device(t: fs::FileType) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        t.is_char_device()
    }
    #[cfg(not(unix))]
    {
        let _ = t;
        false
    }
}

/// What a path that is not a regular file is, for messages.
fn kind_of(t: fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a pipe";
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
    let limit = MAX_INPUT_BYTES / (1024 * 1024);
    if meta.len() > MAX_INPUT_BYTES {
        return Err(format!(
            "the file is {:.1} MB, larger than the {limit} MB limit; decimate the mesh first",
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

// ---------------------------------------------------------------- outputs

/// Identity of an existing file, links followed: device and inode. Two paths
/// name the same file exactly when their identities are equal, whatever their
/// spelling (`./h.obj`, an absolute path, `../dir/h.obj`, a symlink, a hard
/// link).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileId(u64, u64);

#[cfg(unix)]
fn file_id(meta: &fs::Metadata) -> Option<FileId> {
    use std::os::unix::fs::MetadataExt;
    Some(FileId(meta.dev(), meta.ino()))
}

#[cfg(not(unix))]
fn file_id(_meta: &fs::Metadata) -> Option<FileId> {
    None
}

/// How an output is written.
#[derive(Debug)]
enum Sink {
    /// `-`.
    Stdout,
    /// An existing file that is not a regular file (a character device such as
    /// `/dev/null`, a named pipe): opened and written in place, never created,
    /// truncated or replaced.
    InPlace(PathBuf),
    /// A regular file, existing or not, at its resolved path (links followed,
    /// so a symlink stays a symlink): written to a temporary beside it, then
    /// renamed over it, keeping an existing file's permissions.
    Replace {
        path: PathBuf,
        permissions: Option<fs::Permissions>,
    },
}

/// One output of a command, checked before the pipeline runs.
#[derive(Debug)]
pub struct Target {
    /// What it holds, for messages: "skeleton", "debug dump", "GLB".
    what: &'static str,
    /// The path as the user gave it, or `stdout`.
    pub shown: String,
    sink: Sink,
    /// Identity of the file it writes to, when that file exists (for stdout,
    /// whatever file descriptor 1 is).
    id: Option<FileId>,
    /// Writing twice to a character device (`/dev/null`, a terminal) is
    /// harmless; to any other file, the second write would undo the first.
    shareable: bool,
}

impl Target {
    fn resolved(&self) -> Option<&Path> {
        match &self.sink {
            Sink::Stdout => None,
            Sink::InPlace(p) | Sink::Replace { path: p, .. } => Some(p),
        }
    }

    fn destination(&self) -> String {
        match self.sink {
            Sink::Stdout => "to stdout".into(),
            _ => self.shown.clone(),
        }
    }
}

/// Where `path` leads, and its metadata if it exists. A regular file is its
/// canonical path, links resolved; anything else that exists is written
/// through `path` itself (which also keeps `/dev/stdout` a pipe's or a
/// terminal's, whose link leads to no path). A link to a file that does not
/// exist yet leads to where the link points; a file that does not exist yet is
/// its folder's resolved path plus its name.
fn resolve(path: &Path) -> io::Result<(PathBuf, Option<fs::Metadata>)> {
    let mut path = path.to_path_buf();
    // Bounded like the kernel bounds a chain of links.
    for _ in 0..40 {
        match fs::metadata(&path) {
            Ok(meta) if meta.is_file() => return Ok((fs::canonicalize(&path)?, Some(meta))),
            Ok(meta) => return Ok((path, Some(meta))),
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        if let Ok(target) = fs::read_link(&path) {
            path = match path.parent() {
                Some(dir) => dir.join(target),
                None => target,
            };
            continue;
        }
        let name = path
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "it names no file"))?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let dir = fs::canonicalize(dir).map_err(|e| match e.kind() {
            io::ErrorKind::NotFound => io::Error::other("its folder does not exist"),
            _ => e,
        })?;
        return Ok((dir.join(name), None));
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// The Rust runtime reopens a closed standard descriptor on `/dev/null` for
/// reading and writing before `main` runs, so a closed stdout would swallow the
/// output and report success. A shell's `>/dev/null` opens it for writing
/// only, so `/dev/null` open for both is taken as a closed stdout (the rare
/// `1<>/dev/null` is refused with it).
#[cfg(target_os = "linux")]
fn stdout_was_closed(stdout: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    let is_null = fs::metadata("/dev/null")
        .is_ok_and(|null| is_char_device(stdout.file_type()) && stdout.rdev() == null.rdev());
    let read_write = || {
        let info = fs::read_to_string("/proc/self/fdinfo/1").unwrap_or_default();
        info.lines()
            .find_map(|l| l.strip_prefix("flags:"))
            .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
            // O_ACCMODE and O_RDWR.
            .is_some_and(|flags| flags & 3 == 2)
    };
    is_null && read_write()
}

#[cfg(not(target_os = "linux"))]
fn stdout_was_closed(_stdout: &fs::Metadata) -> bool {
    false
}

fn stdout_target(what: &'static str) -> Result<Target, String> {
    #[cfg(unix)]
    let meta = {
        use std::os::fd::AsFd;
        io::stdout()
            .as_fd()
            .try_clone_to_owned()
            .map(File::from)
            .and_then(|f| f.metadata())
    };
    #[cfg(not(unix))]
    let meta: io::Result<fs::Metadata> = Err(io::ErrorKind::Unsupported.into());
    let (id, shareable) = match &meta {
        // EBADF: where the runtime leaves a closed stdout closed.
        #[cfg(unix)]
        Err(e) if e.raw_os_error() == Some(9) => {
            return Err(format!("cannot write the {what} to stdout: it is closed"))
        }
        Err(_) => (None, false),
        Ok(m) if stdout_was_closed(m) => {
            return Err(format!("cannot write the {what} to stdout: it is closed"))
        }
        Ok(m) => (file_id(m), is_char_device(m.file_type())),
    };
    Ok(Target {
        what,
        shown: "stdout".into(),
        sink: Sink::Stdout,
        id,
        shareable,
    })
}

fn file_target(what: &'static str, path: &Path) -> Result<Target, String> {
    let shown = path.display().to_string();
    let (resolved, meta) =
        resolve(path).map_err(|e| format!("cannot write {shown}: {}", io_reason(&e)))?;
    let Some(meta) = meta else {
        return Ok(Target {
            what,
            shown,
            sink: Sink::Replace {
                path: resolved,
                permissions: None,
            },
            id: None,
            shareable: false,
        });
    };
    if meta.is_dir() {
        return Err(format!(
            "cannot write the {what} to {shown}: it is a directory"
        ));
    }
    let sink = if meta.is_file() {
        Sink::Replace {
            path: resolved,
            permissions: Some(meta.permissions()),
        }
    } else {
        Sink::InPlace(resolved)
    };
    Ok(Target {
        what,
        shown,
        sink,
        id: file_id(&meta),
        shareable: is_char_device(meta.file_type()),
    })
}

/// Check a command's outputs before anything is read or run: each is usable,
/// none is the input (in any spelling, links followed), no two are the same
/// file. `outputs` pairs what each holds ("skeleton") with where it goes.
/// A refusal to write over the input or twice to one file is a usage error
/// (exit 2); an output that cannot be written at all is exit 1.
pub fn plan_outputs(
    input: &Path,
    outputs: &[(&'static str, &Output)],
) -> Result<Vec<Target>, Failure> {
    let refuse = |message: String| Failure { code: 2, message };
    let unusable = |message: String| Failure { code: 1, message };
    let input_meta = fs::metadata(input).ok();
    let input_id = input_meta.as_ref().and_then(file_id);
    let mut targets: Vec<Target> = Vec::new();
    for &(what, output) in outputs {
        let target = match output {
            Output::Stdout => stdout_target(what),
            Output::File(path) => file_target(what, path),
        }
        .map_err(unusable)?;
        if target.id.is_some() && target.id == input_id {
            return Err(refuse(match target.sink {
                Sink::Stdout => {
                    format!("refusing to write the {what} to stdout: stdout is the input file")
                }
                _ => format!(
                    "refusing to write the {what} over the input: {} is the same file",
                    target.shown
                ),
            }));
        }
        for earlier in &targets {
            let same = match (earlier.id, target.id) {
                (Some(a), Some(b)) => a == b && !(earlier.shareable && target.shareable),
                (None, None) => {
                    earlier.resolved().is_some() && earlier.resolved() == target.resolved()
                }
                _ => false,
            };
            if same {
                return Err(refuse(format!(
                    "refusing to write the {} and the {what} to the same file: {} and {}",
                    earlier.what, earlier.shown, target.shown
                )));
            }
        }
        targets.push(target);
    }
    Ok(targets)
}

/// A temporary file beside `dest`, created new (never one that exists).
fn create_temp_beside(dest: &Path) -> io::Result<(File, PathBuf)> {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    for n in 0..100 {
        let tmp = dest.with_file_name(format!(".{name}.{}-{n}.tmp", std::process::id()));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::ErrorKind::AlreadyExists.into())
}

/// Writes an output's contents: its bytes, or a large file streamed from
/// the data it is made of rather than held whole in memory.
pub type Contents<'a> = &'a dyn Fn(&mut dyn Write) -> io::Result<()>;

/// `contents` to `out` through a buffer, flushed (a failed flush is an error).
fn buffered(out: impl Write, contents: Contents) -> io::Result<()> {
    let mut out = io::BufWriter::with_capacity(1 << 16, out);
    contents(&mut out)?;
    out.flush()
}

/// `contents` in a new temporary beside `dest`, synced; removed on failure.
fn write_temp(
    dest: &Path,
    contents: Contents,
    permissions: Option<&fs::Permissions>,
) -> io::Result<PathBuf> {
    let (mut f, tmp) = create_temp_beside(dest)?;
    let written = (|| {
        buffered(&mut f, contents)?;
        if let Some(p) = permissions {
            f.set_permissions(p.clone())?;
        }
        f.sync_all()
    })();
    match written {
        Ok(()) => Ok(tmp),
        Err(e) => {
            drop(f);
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn write_in_place(path: &Path, contents: Contents) -> io::Result<()> {
    buffered(fs::OpenOptions::new().write(true).open(path)?, contents)
}

fn write_stdout(contents: Contents) -> io::Result<()> {
    buffered(io::stdout().lock(), contents)
}

/// Write each output whole, or leave every regular file as it was: the regular
/// files go to temporaries first; then stdout and files written in place (which
/// cannot be taken back, so only once every temporary is whole); then every
/// temporary is renamed over its file. On any failure the temporaries are
/// removed. A failed or short write is an error, stdout's included.
pub fn write_outputs(outputs: &[(&Target, &[u8])]) -> Result<(), String> {
    let writes: Vec<_> = outputs
        .iter()
        .map(|&(_, bytes)| move |out: &mut dyn Write| out.write_all(bytes))
        .collect();
    let streamed: Vec<(&Target, Contents)> = outputs
        .iter()
        .zip(&writes)
        .map(|(&(target, _), write)| (target, write as Contents))
        .collect();
    stream_outputs(&streamed)
}

/// [`write_outputs`], each output's contents written by a function.
pub fn stream_outputs(outputs: &[(&Target, Contents)]) -> Result<(), String> {
    let mut temps: Vec<(PathBuf, &Path, &Target)> = Vec::new();
    let remove = |temps: &[(PathBuf, &Path, &Target)]| {
        for (tmp, _, _) in temps {
            let _ = fs::remove_file(tmp);
        }
    };
    let failed =
        |t: &Target, e: &io::Error| format!("cannot write {}: {}", t.destination(), io_reason(e));
    for &(target, contents) in outputs {
        if let Sink::Replace { path, permissions } = &target.sink {
            match write_temp(path, contents, permissions.as_ref()) {
                Ok(tmp) => temps.push((tmp, path, target)),
                Err(e) => {
                    remove(&temps);
                    return Err(failed(target, &e));
                }
            }
        }
    }
    for &(target, contents) in outputs {
        let written = match &target.sink {
            Sink::Stdout => write_stdout(contents),
            Sink::InPlace(path) => write_in_place(path, contents),
            Sink::Replace { .. } => continue,
        };
        if let Err(e) = written {
            remove(&temps);
            return Err(failed(target, &e));
        }
    }
    for (i, (tmp, path, target)) in temps.iter().enumerate() {
        if let Err(e) = fs::rename(tmp, path) {
            remove(&temps[i..]);
            return Err(failed(target, &e));
        }
    }
    Ok(())
}

/// Write one file on its own (the per-pose copies of `eval`), by the rules of
/// [`write_outputs`].
pub fn write_file(path: &Path, contents: &[u8]) -> Result<(), String> {
    let target = file_target("output", path)?;
    write_outputs(&[(&target, contents)])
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
        write_file(&out, b"{}").unwrap();
        assert_eq!(fs::read(&out).unwrap(), b"{}");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
        // A folder that does not exist: error, nothing created.
        assert!(write_file(&dir.join("no/such/b.json"), b"{}").is_err());
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_stream_that_fails_halfway_leaves_the_old_file() {
        let dir = scratch("stream");
        let out = dir.join("a.glb");
        fs::write(&out, b"old").unwrap();
        let target = file_target("GLB", &out).unwrap();
        let half = |w: &mut dyn Write| {
            w.write_all(&[7; 100_000])?;
            Err(io::Error::other("the mesh ran out"))
        };
        let why = stream_outputs(&[(&target, &half)]).unwrap_err();
        assert!(why.contains("the mesh ran out"), "{why}");
        assert_eq!(fs::read(&out).unwrap(), b"old");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "no temporary left");
        let whole = |w: &mut dyn Write| {
            for _ in 0..3 {
                w.write_all(&[7; 100_000])?;
            }
            Ok(())
        };
        stream_outputs(&[(&target, &whole)]).unwrap();
        assert_eq!(fs::read(&out).unwrap(), vec![7; 300_000]);
        let _ = fs::remove_dir_all(&dir);
    }
}
