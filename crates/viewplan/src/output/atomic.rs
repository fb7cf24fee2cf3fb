//! Atomic output: every file viewplan writes goes to a temporary file (or folder) beside its
//! destination first and is renamed into place, so a failed run never leaves a half-written
//! result and an earlier one survives it.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

fn output_error(path: &Path, problem: String) -> Error {
    Error::Output {
        path: path.display().to_string(),
        problem,
    }
}

/// The folder a path lies in (`.` for a bare file name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = parent_of(path);
    std::fs::create_dir_all(&dir)
        .map_err(|e| output_error(&dir, format!("cannot create the output folder ({e})")))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".viewplan-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|e| output_error(&dir, format!("cannot create a temporary file here ({e})")))?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| output_error(path, format!("cannot write ({e})")))?;
    tmp.persist(path).map_err(|e| {
        output_error(
            path,
            format!("cannot move the finished output here ({})", e.error),
        )
    })?;
    Ok(())
}

/// Serialises `value` as pretty JSON and writes it atomically.
pub fn write_json_atomic<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), Error> {
    let mut text = serde_json::to_vec_pretty(value)
        .map_err(|e| output_error(path, format!("cannot serialise ({e})")))?;
    text.push(b'\n');
    write_atomic(path, &text)
}

/// Writes `files` (name, bytes) into `dir` so that either all of them appear or none: they
/// go to a fresh temporary folder beside `dir`, which then takes `dir`'s place.
pub fn write_dir_atomically(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<(), Error> {
    let parent = parent_of(dir);
    std::fs::create_dir_all(&parent).map_err(|e| output_error(&parent, format!("cannot create ({e})")))?;
    let tmp = tempfile::Builder::new()
        .prefix(".viewplan-out-")
        .tempdir_in(&parent)
        .map_err(|e| output_error(&parent, format!("cannot create a temporary folder here ({e})")))?;
    for (name, bytes) in files {
        let p = tmp.path().join(name);
        std::fs::write(&p, bytes)
            .map_err(|e| output_error(&dir.join(name), format!("cannot write ({e})")))?;
    }
    let staged = tmp.keep();
    if dir.exists() {
        if !dir.is_dir() {
            let _ = std::fs::remove_dir_all(&staged);
            return Err(output_error(dir, "exists and is not a folder".into()));
        }
        // Replace an earlier plan: move it aside, move the new one in, then delete the old.
        let old = parent.join(format!(".viewplan-old-{}", std::process::id()));
        std::fs::rename(dir, &old).map_err(|e| output_error(dir, format!("cannot replace ({e})")))?;
        if let Err(e) = std::fs::rename(&staged, dir) {
            let _ = std::fs::rename(&old, dir);
            let _ = std::fs::remove_dir_all(&staged);
            return Err(output_error(dir, format!("cannot move the plan here ({e})")));
        }
        let _ = std::fs::remove_dir_all(&old);
    } else {
        std::fs::rename(&staged, dir)
            .map_err(|e| output_error(dir, format!("cannot move the plan here ({e})")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        // No temporary files are left behind.
        let n = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(n, 1);
    }

    #[test]
    fn a_folder_is_replaced_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("plan");
        write_dir_atomically(&out, &[("a.txt", b"1".to_vec()), ("b.txt", b"2".to_vec())]).unwrap();
        write_dir_atomically(&out, &[("c.txt", b"3".to_vec())]).unwrap();
        let mut names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["c.txt"], "the earlier folder's files are gone with it");
        // Beside it, nothing is left over.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // A file in the way is an error that names it, and it stays untouched.
        let file = dir.path().join("file");
        std::fs::write(&file, b"keep").unwrap();
        let e = write_dir_atomically(&file, &[("x", vec![])])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a folder"), "{e}");
        assert_eq!(std::fs::read(&file).unwrap(), b"keep");
    }
}
