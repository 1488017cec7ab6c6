//! Atomic file writes, shared by every module that saves a user's files.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically: a temporary file in the same directory is written,
/// synced and renamed over `path`, so readers never see a half-written file and a failed write
/// leaves the old file untouched. Missing parent directories are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_sibling(path)?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

// create the parent directories of `path` and name its temporary sibling.
fn temporary_sibling(path: &Path) -> std::io::Result<std::path::PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let file_name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        )
    })?;
    Ok(dir.join(format!(
        ".{}.tmp{}",
        file_name.to_string_lossy(),
        std::process::id()
    )))
}

/// Checks, before a long run, that [`write_atomic`] will be able to write `path`, creating
/// nothing that stays: an existing directory at `path` (or a path ending in a separator) is an
/// error; when the parent directory exists, the temporary sibling is created and removed; when
/// it does not, its nearest existing ancestor must be a directory that a file can be created in
/// ([`write_atomic`] creates the missing ones). `path` itself is not touched.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let separator = path
        .as_os_str()
        .to_string_lossy()
        .ends_with(std::path::is_separator);
    if path.is_dir() || separator {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a directory, not a file",
        ));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if dir.is_dir() {
        let tmp = temporary_sibling(path)?;
        std::fs::File::create(&tmp)?;
        return std::fs::remove_file(&tmp);
    }
    let ancestor = dir
        .ancestors()
        .find(|a| a.as_os_str().is_empty() || a.exists())
        .filter(|a| !a.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !ancestor.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{} is not a directory", ancestor.display()),
        ));
    }
    let tmp = ancestor.join(format!(".write_check.tmp{}", std::process::id()));
    std::fs::File::create(&tmp)?;
    std::fs::remove_file(&tmp)
}

/// Checks, before a long run, that files can be written into the directory `dir`: creates it
/// (and its parents), then creates and removes a temporary file in it.
pub fn check_dir_writable(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let tmp = dir.join(format!(".write_check.tmp{}", std::process::id()));
    std::fs::File::create(&tmp)?;
    std::fs::remove_file(&tmp)
}

/// A content hash of `bytes` (64-bit FNV-1a), as `fnv1a64:<16 hex digits>`: how result and model
/// files name the inputs they were made from.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::{check_writable, write_atomic};
    use std::path::Path;

    #[test]
    fn check_writable_refuses_a_path_under_a_file_and_a_directory() {
        let dir = std::env::temp_dir().join(format!("t2m_fs_check_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // a missing folder is not created by the check (write_atomic creates it).
        let ok = dir.join("new").join("deeper").join("r.json");
        check_writable(&ok).unwrap();
        assert!(!dir.join("new").exists());
        let here = dir.join("r.json");
        check_writable(&here).unwrap();
        let file = dir.join("file");
        std::fs::write(&file, b"x").unwrap();
        assert!(check_writable(&file.join("r.json")).is_err());
        assert!(check_writable(&file.join("sub").join("r.json")).is_err());
        assert!(check_writable(&dir).is_err());
        assert!(check_writable(Path::new(&format!("{}/new/", dir.display()))).is_err());
        let left = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(left, 1, "only `file` is left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn write_atomic_replaces_and_keeps_old_file_on_failure() {
        let dir = std::env::temp_dir().join(format!("t2m_fs_{}", std::process::id()));
        let path = dir.join("sub").join("a.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        // A directory in the way of the rename: the write fails and leaves no temporary file.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("x")).unwrap();
        assert!(write_atomic(&blocked, b"three").is_err());
        assert!(blocked.join("x").is_dir());
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        assert!(write_atomic(std::path::Path::new("/"), b"x").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
