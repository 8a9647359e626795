//! The files an OBJ's materials name, read from its folder: the MTL files
//! and textures, by their paths relative to the folder (the core has already
//! refused `..` out of it and absolute paths, [`isorig_core::input::mtl`]).
//! A link that leads out of the folder is refused here, by comparing the
//! file's real path with the folder's.

use std::fs::{self, File};
use std::io::Read;
use std::path::{Path, PathBuf};

/// A fetch over `folder` (the OBJ's), for [`isorig_core::input::resolve_materials`].
pub fn folder_fetch(folder: &Path) -> impl FnMut(&str, usize) -> Result<Vec<u8>, String> {
    let folder = if folder.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        folder.to_path_buf()
    };
    let root = fs::canonicalize(&folder);
    move |relative: &str, limit: usize| {
        let root = root
            .as_ref()
            .map_err(|e| format!("cannot be looked for: the OBJ's folder cannot be read ({e})"))?;
        let path = folder.join(relative);
        let real = fs::canonicalize(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => "not found beside the OBJ".to_string(),
            _ => format!("cannot be opened ({e})"),
        })?;
        if !real.starts_with(root) {
            return Err(
                "is a link out of the OBJ's folder (only files in it or below it are read)".into(),
            );
        }
        let meta = fs::metadata(&real).map_err(|e| format!("cannot be opened ({e})"))?;
        if !meta.is_file() {
            return Err("is not a regular file".into());
        }
        if meta.len() > limit as u64 {
            return Err(format!(
                "is {:.1} MB, over the {} MB read for one",
                meta.len() as f64 / 1048576.0,
                limit >> 20
            ));
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        File::open(&real)
            .and_then(|f| f.take(limit as u64 + 1).read_to_end(&mut bytes))
            .map_err(|e| format!("cannot be read ({e})"))?;
        if bytes.len() > limit {
            return Err(format!("grew past {} MB while it was read", limit >> 20));
        }
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_below_the_folder_are_read_and_links_out_refused() {
        let base = std::env::temp_dir().join(format!("isorig-mtl-{}", std::process::id()));
        let folder = base.join("model");
        fs::create_dir_all(folder.join("tex")).unwrap();
        fs::write(base.join("secret.png"), b"secret").unwrap();
        fs::write(folder.join("tex/a.png"), b"texture").unwrap();
        let mut fetch = folder_fetch(&folder);
        assert_eq!(fetch("tex/a.png", 100).unwrap(), b"texture");
        assert!(fetch("tex/a.png", 3).unwrap_err().contains("MB"));
        assert!(fetch("none.png", 100).unwrap_err().contains("not found"));
        assert!(fetch("tex", 100)
            .unwrap_err()
            .contains("not a regular file"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(base.join("secret.png"), folder.join("link.png")).unwrap();
            std::os::unix::fs::symlink(folder.join("tex/a.png"), folder.join("inside.png"))
                .unwrap();
            let why = fetch("link.png", 100).unwrap_err();
            assert!(why.contains("link out of the OBJ's folder"), "{why}");
            assert_eq!(fetch("inside.png", 100).unwrap(), b"texture");
        }
        fs::remove_dir_all(&base).unwrap();
    }
}
