//! Output files: checked before any work is done (extension, not a directory or device, not a file the command
//! read), then written to a temporary file beside the target and renamed into place only once complete, so a failed
//! write never truncates or half-replaces anything.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output cannot be (or was not) written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WriteError {
    /// The extension is not one this output is written as.
    #[error("cannot write {}: {what} must end in {}", path.display(), expected.join(" or "))]
    Extension {
        /// The target.
        path: PathBuf,
        /// What is written there, e.g. "the PNG image".
        what: &'static str,
        /// Accepted extensions, with the dot.
        expected: Vec<&'static str>,
    },
    /// The target exists and is not a regular file.
    #[error("cannot write {}: it is {what}; outputs are regular files", path.display())]
    NotRegular {
        /// The target.
        path: PathBuf,
        /// "a directory", "a character device", ...
        what: &'static str,
    },
    /// The target is one of the files the command read.
    #[error("refusing to write {}: it is an input of this command ({})", path.display(), input.display())]
    IsInput {
        /// The target.
        path: PathBuf,
        /// The input it is (as the command read it).
        input: PathBuf,
    },
    /// The OS refused to create, write or rename.
    #[error("cannot write {}: {message}", path.display())]
    Io {
        /// The target.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
}

/// What an output is written as: a name for messages and the extensions it accepts (lower case, with the dot).
#[derive(Clone, Copy, Debug)]
pub struct OutputKind {
    /// "the PNG image", "the float file", ...
    pub what: &'static str,
    /// Accepted extensions.
    pub extensions: &'static [&'static str],
}

/// A PNG image (`render`, `montage`, previews, screenshots).
pub const PNG: OutputKind = OutputKind { what: "the PNG image", extensions: &[".png"] };
/// A `PWF32` float file (float snapshots).
pub const FLOAT_FILE: OutputKind = OutputKind { what: "the float file", extensions: &[".bin"] };
/// A reference image (`reference -o`): the `PWF32` float file, or EXR and NPY with the same four channels.
pub const REFERENCE_FILE: OutputKind = OutputKind { what: "the reference file", extensions: &[".bin", ".exr", ".npy"] };
/// A markdown report (`profile --out`, `hard-cases --out`).
pub const MARKDOWN: OutputKind = OutputKind { what: "the markdown report", extensions: &[".md"] };

fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Checks `path` as an output of `kind` before anything is computed: its extension, that it is not a directory or
/// device, and that it is none of `inputs` (the files the command read).
pub fn check_output(path: &Path, kind: OutputKind, inputs: &[PathBuf]) -> Result<(), WriteError> {
    let extension = path.extension().map(|e| format!(".{}", e.to_string_lossy().to_lowercase()));
    if !extension.as_deref().is_some_and(|e| kind.extensions.contains(&e)) {
        return Err(WriteError::Extension {
            path: path.to_owned(),
            what: kind.what,
            expected: kind.extensions.to_vec(),
        });
    }
    if let Ok(metadata) = std::fs::metadata(path)
        && !metadata.is_file()
    {
        return Err(WriteError::NotRegular {
            path: path.to_owned(),
            what: super::read::describe(metadata.file_type()),
        });
    }
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
        return Err(WriteError::IsInput { path: path.to_owned(), input: input.clone() });
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory (created if needed), flushed, then
/// renamed over `path`. An existing target keeps its permissions; on any error it is left as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let io = |e: &dyn std::fmt::Display| WriteError::Io { path: path.to_owned(), message: e.to_string() };
    if let Ok(metadata) = std::fs::metadata(path)
        && !metadata.is_file()
    {
        return Err(WriteError::NotRegular {
            path: path.to_owned(),
            what: super::read::describe(metadata.file_type()),
        });
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| io(&e))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    ignore_file_size_signal();
    remove_stale_temps(dir, &name);
    let mut temp =
        tempfile::Builder::new().prefix(&format!(".{name}.")).suffix(".tmp").tempfile_in(dir).map_err(|e| io(&e))?;
    temp.write_all(bytes).and_then(|()| temp.flush()).map_err(|e| io(&e))?;
    let permissions = std::fs::metadata(path).map(|m| m.permissions()).ok().or_else(default_permissions);
    if let Some(permissions) = permissions {
        // Best effort: a file system without permissions still gets the data.
        let _ = temp.as_file().set_permissions(permissions);
    }
    temp.persist(path).map_err(|e| io(&e.error))?;
    Ok(())
}

/// What `File::create` gives under the usual umask 022 (a temporary file is 0600).
/// A temporary file of ours this old is left from a write that never finished (the process was killed); the next
/// write beside it removes it. Far longer than any write takes, so a write in progress keeps its file.
pub const STALE_TEMP_AGE: std::time::Duration = std::time::Duration::from_secs(600);

/// Removes `.NAME.XXXXXX.tmp` files (the names [`write_atomic`] and [`write_new`] give their temporary files) in
/// `dir` older than [`STALE_TEMP_AGE`]. Best effort: a file that cannot be removed stays.
fn remove_stale_temps(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(random) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)?.strip_suffix(".tmp")) else {
            continue;
        };
        // tempfile's default: six ASCII letters and digits.
        if random.len() != 6 || !random.bytes().all(|b| b.is_ascii_alphanumeric()) {
            continue;
        }
        let stale = entry.metadata().ok().filter(std::fs::Metadata::is_file).and_then(|m| m.modified().ok());
        if stale.and_then(|modified| modified.elapsed().ok()).is_some_and(|age| age > STALE_TEMP_AGE) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Ignores SIGXFSZ (once per process): past `ulimit -f` a write then fails with EFBIG, and the temporary file is
/// removed, instead of the signal killing the process with the file left behind. [`write_atomic`] and [`write_new`]
/// call it; the CLI calls it at start, since the driver writes its shader cache before any output.
pub fn ignore_file_size_signal() {
    #[cfg(unix)]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // SAFETY: SIG_IGN installs no handler code; SIGXFSZ is a valid signal on every Unix.
            unsafe {
                libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            }
        });
    }
}

#[cfg(unix)]
fn default_permissions() -> Option<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions() -> Option<std::fs::Permissions> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_are_checked_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("scene.ron");
        std::fs::write(&input, "x").unwrap();
        let error = check_output(&input, FLOAT_FILE, &[]).unwrap_err();
        assert!(matches!(error, WriteError::Extension { .. }), "{error}");
        let copy = dir.path().join("scene.bin");
        std::fs::write(&copy, "x").unwrap();
        let error = check_output(&copy, FLOAT_FILE, std::slice::from_ref(&copy)).unwrap_err();
        assert!(matches!(error, WriteError::IsInput { .. }), "{error}");
        let error = check_output(&dir.path().join("d.png"), PNG, &[]);
        assert!(error.is_ok());
        std::fs::create_dir(dir.path().join("d.png")).unwrap();
        let error = check_output(&dir.path().join("d.png"), PNG, &[]).unwrap_err();
        assert!(error.to_string().contains("it is a directory"), "{error}");
    }

    #[test]
    fn atomic_write_replaces_whole_files_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("out.md");
        write_atomic(&path, b"first").unwrap();
        // A hard link keeps the old inode: a rename leaves it whole, an in-place write would change it.
        let link = dir.path().join("link.md");
        std::fs::hard_link(&path, &link).unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(std::fs::read(&link).unwrap(), b"first", "the old file was written in place");
        // A failing write (the target is a directory) leaves no temporary file behind.
        assert!(write_atomic(dir.path(), b"x").is_err());
        let names: Vec<_> =
            std::fs::read_dir(path.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.md")]);
    }
}

/// Writes `bytes` to the first of `candidates` that does not exist yet, never over an existing file: a temporary
/// file in the candidates' directory, flushed, then linked into place only where nothing is (a file created meanwhile
/// under a candidate's name is skipped, not replaced). Returns the path written.
pub fn write_new(
    dir: &Path,
    candidates: impl IntoIterator<Item = PathBuf>,
    bytes: &[u8],
) -> Result<PathBuf, WriteError> {
    let io = |path: &Path, e: &dyn std::fmt::Display| WriteError::Io { path: path.to_owned(), message: e.to_string() };
    ignore_file_size_signal();
    remove_stale_temps(dir, "pipewright");
    let mut temp =
        tempfile::Builder::new().prefix(".pipewright.").suffix(".tmp").tempfile_in(dir).map_err(|e| io(dir, &e))?;
    temp.write_all(bytes).and_then(|()| temp.flush()).map_err(|e| io(dir, &e))?;
    let mut last = dir.to_path_buf();
    for path in candidates {
        match temp.persist_noclobber(&path) {
            Ok(_) => return Ok(path),
            Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => {
                temp = e.file;
                last = path;
            }
            Err(e) => return Err(io(&path, &e.error)),
        }
    }
    Err(io(&last, &"every candidate name is taken"))
}

#[cfg(test)]
mod write_new_tests {
    use super::*;

    #[test]
    fn write_new_takes_the_first_free_name_and_never_replaces_a_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let names = || (1..=3).map(|n| dir.path().join(format!("p.edited-{n}.ron")));
        std::fs::write(dir.path().join("p.edited-1.ron"), "keep me").expect("write");
        let written = write_new(dir.path(), names(), b"new").expect("written");
        assert_eq!(written, dir.path().join("p.edited-2.ron"));
        assert_eq!(std::fs::read_to_string(&written).expect("read"), "new");
        assert_eq!(std::fs::read_to_string(dir.path().join("p.edited-1.ron")).expect("read"), "keep me");
        std::fs::write(dir.path().join("p.edited-3.ron"), "taken").expect("write");
        let error = write_new(dir.path(), names(), b"more").expect_err("every name is taken");
        assert!(error.to_string().contains("every candidate name is taken"), "{error}");
        assert_eq!(std::fs::read_to_string(dir.path().join("p.edited-3.ron")).expect("read"), "taken");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "no temporary file is left behind");
    }
}
