//! Output files written whole: through a temporary file beside the target, renamed
//! into place, so a failure or a kill leaves the earlier file as it was (or none),
//! never half of a new one; and never over one of the command's own inputs.

use std::io;
use std::path::{Path, PathBuf};

/// Whether two paths name one file: the same canonical path, or (Unix) the same device
/// and inode, so another spelling, a symbolic link or a hard link to a file is that
/// file. A path that does not exist is compared by its canonical directory and name.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b))
            && (x.dev(), x.ino()) == (y.dev(), y.ino())
        {
            return true;
        }
    }
    match (resolved(a), resolved(b)) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    }
}

/// A path's canonical form, or that of its directory joined with its name when the
/// file does not exist.
fn resolved(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(dir.join(name))
}

/// Why an output file was not written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output is one of the command's inputs.
    #[error(
        "{}: refusing to write over {}, an input of this command (give another output file)",
        output.display(),
        input.display()
    )]
    Input {
        /// The output file.
        output: PathBuf,
        /// The input it would overwrite (as the command was given it).
        input: PathBuf,
    },
    /// The output names no file (`/`, `..`).
    #[error("{}: not a file name", .0.display())]
    Name(PathBuf),
    /// A new directory's name is taken (a directory cannot be replaced in one step, so
    /// none is: [`PartialDirectory`]).
    #[error(
        "{}: already exists; this output is a new directory (remove it or give another name)",
        .0.display()
    )]
    Exists(PathBuf),
    /// Writing failed (the earlier file, if any, is left as it was).
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The output file.
        path: PathBuf,
        /// What failed.
        source: io::Error,
    },
}

/// An output file being written under a temporary name beside its target (in the same
/// directory, so the rename is atomic). [`Partial::commit`] renames it into place;
/// dropped uncommitted, it is removed, with the companions named by `companions`
/// (suffixes such as SQLite's `-wal`).
#[derive(Debug)]
pub struct Partial {
    target: PathBuf,
    partial: PathBuf,
    companions: &'static [&'static str],
    committed: bool,
}

impl Partial {
    /// Starts an output at `target`, refusing one that is any of `inputs`. A file left
    /// under the temporary name by an earlier failure is removed first.
    pub fn new(
        target: &Path,
        inputs: &[&Path],
        companions: &'static [&'static str],
    ) -> Result<Self, OutputError> {
        if let Some(input) = inputs.iter().find(|i| same_file(target, i)) {
            return Err(OutputError::Input {
                output: target.to_path_buf(),
                input: input.to_path_buf(),
            });
        }
        let name = target
            .file_name()
            .ok_or_else(|| OutputError::Name(target.to_path_buf()))?;
        let partial = Self {
            target: target.to_path_buf(),
            partial: target.with_file_name(format!(".{}.partial", name.to_string_lossy())),
            companions,
            committed: false,
        };
        partial.remove();
        Ok(partial)
    }

    /// The temporary file to write.
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// Renames the written file into place.
    pub fn commit(mut self) -> Result<(), OutputError> {
        rename_into_place(&self.partial, &self.target)?;
        self.committed = true;
        Ok(())
    }

    fn remove(&self) {
        for suffix in std::iter::once(&"").chain(self.companions) {
            let mut name = self.partial.as_os_str().to_owned();
            name.push(suffix);
            let _ = std::fs::remove_file(PathBuf::from(name));
        }
    }
}

impl Drop for Partial {
    fn drop(&mut self) {
        if !self.committed {
            self.remove();
        }
    }
}

/// Renames a finished temporary output onto its target.
fn rename_into_place(partial: &Path, target: &Path) -> Result<(), OutputError> {
    std::fs::rename(partial, target).map_err(|source| OutputError::Io {
        path: target.to_path_buf(),
        source,
    })
}

/// Writes `contents` to `path` whole (see the module), refusing a `path` that is one
/// of `inputs`. Every command that writes an output file writes it through this.
pub fn write_output(
    path: &Path,
    contents: impl AsRef<[u8]>,
    inputs: &[&Path],
) -> Result<(), OutputError> {
    let partial = Partial::new(path, inputs, &[])?;
    std::fs::write(partial.path(), contents).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    partial.commit()
}

/// Writes `contents` to `path` whole (see the module): [`write_output`] with no inputs.
pub fn write_whole(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    write_output(path, contents, &[]).map_err(|e| match e {
        OutputError::Io { source, .. } => source,
        other => io::Error::new(io::ErrorKind::InvalidInput, other.to_string()),
    })
}

/// Refuses a path that is taken (by a file, a directory or a link): the check a new
/// directory's command makes before it runs.
pub fn refuse_existing(target: &Path) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(target) {
        Ok(_) => Err(OutputError::Exists(target.to_path_buf())),
        Err(_) => Ok(()),
    }
}

/// A new output directory being filled under a temporary name beside its target (the
/// rename is atomic): [`PartialDirectory::commit`] renames it into place; dropped
/// uncommitted, it is removed. A target that exists is refused, never replaced.
#[derive(Debug)]
pub struct PartialDirectory {
    target: PathBuf,
    partial: PathBuf,
    committed: bool,
}

impl PartialDirectory {
    /// Starts a new directory at `target` (one left under the temporary name by an
    /// earlier failure is removed first).
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        refuse_existing(target)?;
        let name = target
            .file_name()
            .ok_or_else(|| OutputError::Name(target.to_path_buf()))?;
        let partial = target.with_file_name(format!(".{}.partial", name.to_string_lossy()));
        let _ = std::fs::remove_dir_all(&partial);
        std::fs::create_dir(&partial).map_err(|source| OutputError::Io {
            path: target.to_path_buf(),
            source,
        })?;
        Ok(Self {
            target: target.to_path_buf(),
            partial,
            committed: false,
        })
    }

    /// The temporary directory to fill.
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// Renames the filled directory into place (refused if the target appeared since).
    pub fn commit(mut self) -> Result<(), OutputError> {
        refuse_existing(&self.target)?;
        rename_into_place(&self.partial, &self.target)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for PartialDirectory {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.partial);
        }
    }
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

    #[test]
    fn an_input_is_never_written_over_whatever_its_spelling() {
        let dir = std::env::temp_dir().join(format!("thermofrac-inputs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("plan.toml");
        std::fs::write(&input, "plan").unwrap();
        let hard = dir.join("hard.toml");
        std::fs::hard_link(&input, &hard).unwrap();
        let soft = dir.join("soft.toml");
        std::os::unix::fs::symlink(&input, &soft).unwrap();
        let spellings = [
            input.clone(),
            dir.join("sub/../plan.toml"),
            dir.join("./plan.toml"),
            hard,
            soft,
        ];
        for out in &spellings {
            let e = write_output(out, "script", &[&input]).unwrap_err();
            assert!(
                matches!(e, OutputError::Input { .. }),
                "{}: {e}",
                out.display()
            );
            assert!(e.to_string().contains("refusing to write over"), "{e}");
        }
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "plan");
        // A new file and another existing file are written.
        write_output(&dir.join("new.sh"), "script", &[&input]).unwrap();
        assert!(!same_file(&dir.join("new.sh"), &input));
        assert!(same_file(&dir.join("sub/../absent"), &dir.join("absent")));
        let _ = std::fs::remove_dir_all(&dir);
    }
    #[test]
    fn a_new_directory_appears_whole_and_an_existing_one_is_refused() {
        let dir = std::env::temp_dir().join(format!("thermofrac-newdir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir(&dir).unwrap();
        let target = dir.join("frames");
        let partial = PartialDirectory::new(&target).unwrap();
        std::fs::write(partial.path().join("a.svg"), "x").unwrap();
        assert!(!target.exists(), "nothing at the target before the commit");
        partial.commit().unwrap();
        assert_eq!(std::fs::read_to_string(target.join("a.svg")).unwrap(), "x");
        assert!(matches!(
            PartialDirectory::new(&target),
            Err(OutputError::Exists(_))
        ));
        assert_eq!(std::fs::read_to_string(target.join("a.svg")).unwrap(), "x");
        // Dropped uncommitted: nothing is left, not even the temporary directory.
        let other = dir.join("other");
        let abandoned = PartialDirectory::new(&other).unwrap();
        let temporary = abandoned.path().to_path_buf();
        drop(abandoned);
        assert!(!other.exists() && !temporary.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
