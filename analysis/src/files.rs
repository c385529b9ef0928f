//! Output files written whole: through a temporary file beside the target, renamed
//! into place, so a failure or a kill leaves the earlier file as it was (or none),
//! never half of a new one.

use std::io;
use std::path::Path;

/// Writes `contents` to `path` whole (see the module).
pub fn write_whole(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let partial = path.with_file_name(format!(".{}.partial", name.to_string_lossy()));
    std::fs::write(&partial, contents)
        .and_then(|()| std::fs::rename(&partial, path))
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&partial);
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_replaced_whole_and_no_partial_is_left() {
        let dir = std::env::temp_dir().join(format!("thermofrac-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        write_whole(&path, "first").unwrap();
        write_whole(&path, "second").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        // A directory in the way: the write fails, the partial file is gone.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("x")).unwrap();
        assert!(write_whole(&blocked, "text").is_err());
        assert!(!dir.join(".blocked.partial").exists());
        assert!(write_whole(Path::new("/"), "x").is_err());
    }
}
