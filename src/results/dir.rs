//! A result folder written as a whole. The files of a solve go into a fresh
//! staging folder beside the target (`.NAME.tmp-PID`); the finished folder is
//! then swapped into place (`renameat2(RENAME_EXCHANGE)` on Linux, two renames
//! elsewhere) and the old one removed. A reader therefore sees the old whole
//! result or the new whole one, and files of an earlier model (an old
//! `climb.svg`) do not survive into the new result.
//!
//! Entries that another command wrote into the folder (a PTMS graph, a
//! sweep's subfolder, a simulation) are carried into the new folder by hard
//! links; the files of the previous solve, listed in its manifest
//! `.mdl-result`, are not. A folder that holds anything mdl does not write
//! (a model file, a source tree) is refused rather than replaced.
//!
//! A lock file beside the target (`.NAME.lock`, held with `flock` from
//! [`prepare`](ResultDir::prepare) to the swap) keeps two runs from writing
//! the same folder; the second is refused with the first one's process id.
//! Leftovers of a killed run (staging folders, an old folder not yet
//! removed) are cleaned up by the next run while it holds the lock.

use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The manifest of a result folder: the names of the files its solve wrote.
pub const MANIFEST: &str = ".mdl-result";

/// Why a result folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum DirError {
    #[error("another mdl run{} is writing {}; wait for it to finish or choose another --out", holder.as_deref().map(|h| format!(" ({h})")).unwrap_or_default(), dir.display())]
    Locked {
        dir: PathBuf,
        holder: Option<String>,
    },
    #[error("{} holds `{entry}`, which is not a result of mdl; a result folder is replaced as a whole, so give a new or empty folder", dir.display())]
    Foreign { dir: PathBuf, entry: String },
    #[error("cannot write results to {}: {source}", dir.display())]
    Io {
        dir: PathBuf,
        source: std::io::Error,
    },
}

/// A result folder being written: the staging folder is [`path`](Self::path);
/// [`commit`](Self::commit) swaps it into place. Dropped without a commit,
/// the staging folder is removed and the target is left as it was.
pub struct ResultDir {
    target: PathBuf,
    staging: PathBuf,
    parent: PathBuf,
    name: String,
    _lock: File,
    committed: bool,
}

impl ResultDir {
    /// Locks `target`, checks that it is absent, empty or a result folder,
    /// cleans up what a killed run left and creates the staging folder. Run
    /// before a solve, so that an unwritable folder is reported at once.
    pub fn prepare(target: &Path) -> Result<ResultDir, DirError> {
        let io = |source| DirError::Io {
            dir: target.to_path_buf(),
            source,
        };
        let name = target
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                io(std::io::Error::other(
                    "the folder needs a name of its own (not `.` or `..`)",
                ))
            })?
            .to_string();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(io)?;
        let lock = take_lock(&parent.join(format!(".{name}.lock")), target)?;
        restore_or_clean(&parent, &name, target).map_err(io)?;
        if target.exists() {
            if !target.is_dir() {
                return Err(io(std::io::Error::other("it exists and is not a folder")));
            }
            check_replaceable(target, 0)?;
        }
        let staging = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::create_dir(&staging).map_err(io)?;
        Ok(ResultDir {
            target: target.to_path_buf(),
            staging,
            parent,
            name,
            _lock: lock,
            committed: false,
        })
    }

    /// The staging folder the files are written into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the result will be at.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Hard-links into the staging folder every entry of the current target
    /// that its last solve did not write (see the module doc) and that the
    /// staging folder does not hold yet.
    pub fn carry_over(&self) -> std::io::Result<()> {
        if !self.target.is_dir() {
            return Ok(());
        }
        let owned = owned_files(&self.target);
        for e in std::fs::read_dir(&self.target)? {
            let e = e?;
            let name = e.file_name().to_string_lossy().into_owned();
            if owned.contains(&name) || is_leftover(&name) || name == MANIFEST {
                continue;
            }
            let dst = self.staging.join(&name);
            if dst.exists() {
                continue;
            }
            link_tree(&e.path(), &dst)?;
        }
        Ok(())
    }

    /// Writes the manifest (the names of `files`, which must be in the
    /// staging folder), swaps the staging folder into place and removes the
    /// old folder. Returns the final paths of `files`.
    pub fn commit(mut self, files: &[PathBuf]) -> std::io::Result<Vec<PathBuf>> {
        let names: Vec<String> = files
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .collect();
        let mut manifest = names.join("\n");
        manifest.push('\n');
        write_synced(&self.staging.join(MANIFEST), manifest.as_bytes())?;
        sync_dir(&self.staging);
        if let Ok(meta) = std::fs::metadata(&self.target) {
            let _ = std::fs::set_permissions(&self.staging, meta.permissions());
        }
        swap_into_place(&self.staging, &self.target, &self.old_path())?;
        self.committed = true;
        sync_dir(&self.parent);
        Ok(names.iter().map(|n| self.target.join(n)).collect())
    }

    /// Where the old folder goes when it cannot be exchanged atomically.
    fn old_path(&self) -> PathBuf {
        self.parent
            .join(format!(".{}.old-{}", self.name, std::process::id()))
    }
}

impl Drop for ResultDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Writes `bytes` to `path` and flushes them to disk.
pub fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Opens and locks `path`; on success writes this process's id into it.
fn take_lock(path: &Path, target: &Path) -> Result<File, DirError> {
    let io = |source| DirError::Io {
        dir: target.to_path_buf(),
        source,
    };
    let mut f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io)?;
    match f.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            // The holder writes its pid right after it took the lock: a
            // moment later it is there.
            let mut holder = String::new();
            for _ in 0..10 {
                holder = std::fs::read_to_string(path).unwrap_or_default();
                if !holder.trim().is_empty() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            let holder = holder.trim();
            return Err(DirError::Locked {
                dir: target.to_path_buf(),
                holder: (!holder.is_empty()).then(|| holder.to_string()),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
    }
    f.set_len(0).map_err(io)?;
    writeln!(f, "pid {}", std::process::id()).map_err(io)?;
    Ok(f)
}

/// Puts back an old folder that a killed run moved aside before its new one
/// was in place, and removes the other leftovers of killed runs.
fn restore_or_clean(parent: &Path, name: &str, target: &Path) -> std::io::Result<()> {
    let (tmp, old) = (format!(".{name}.tmp-"), format!(".{name}.old-"));
    for e in std::fs::read_dir(parent)? {
        let e = e?;
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with(&old) && !target.exists() {
            std::fs::rename(e.path(), target)?;
        } else if n.starts_with(&tmp) || n.starts_with(&old) {
            std::fs::remove_dir_all(e.path())?;
        }
    }
    Ok(())
}

/// Whether `name` is a temporary file or folder of an interrupted write.
fn is_leftover(name: &str) -> bool {
    name.starts_with('.') && (name.contains(".tmp") || name.contains(".old-"))
}

/// The files the last solve wrote into `dir`: its manifest, or for a folder
/// written without one, the files `mdl solve` writes (`<phase>.svg` for the
/// phases of its `solution.json`).
fn owned_files(dir: &Path) -> BTreeSet<String> {
    if let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) {
        return text.lines().map(str::to_string).collect();
    }
    let mut owned: BTreeSet<String> = ["solution.json", "timeseries.csv", "report.md"]
        .into_iter()
        .map(String::from)
        .collect();
    if let Ok(file) = super::read_solution(&dir.join("solution.json")) {
        owned.extend(file.phases.iter().map(|p| format!("{}.svg", p.name)));
    }
    owned
}

/// Refuses a folder that holds anything mdl does not write: only result
/// files (`.json`, `.csv`, `.md`, `.svg`, `.dot`), mdl's hidden files and
/// subfolders of the same kind may be replaced.
fn check_replaceable(dir: &Path, depth: usize) -> Result<(), DirError> {
    let io = |source| DirError::Io {
        dir: dir.to_path_buf(),
        source,
    };
    for e in std::fs::read_dir(dir).map_err(io)? {
        let e = e.map_err(io)?;
        let name = e.file_name().to_string_lossy().into_owned();
        let kind = e.file_type().map_err(io)?;
        let ours = if kind.is_dir() {
            depth < 4 && check_replaceable(&e.path(), depth + 1).is_ok()
        } else {
            name == MANIFEST
                || is_leftover(&name)
                || name.ends_with(".lock")
                || [".json", ".csv", ".md", ".svg", ".dot"]
                    .iter()
                    .any(|x| name.ends_with(x))
        };
        if !ours {
            return Err(DirError::Foreign {
                dir: dir.to_path_buf(),
                entry: name,
            });
        }
    }
    Ok(())
}

/// Recreates `src` at `dst` with hard links to its files (copies where a
/// link is refused), so that `src` stays whole until it is removed.
fn link_tree(src: &Path, dst: &Path) -> std::io::Result<()> {
    let kind = std::fs::symlink_metadata(src)?.file_type();
    if kind.is_dir() {
        std::fs::create_dir(dst)?;
        for e in std::fs::read_dir(src)? {
            let e = e?;
            link_tree(&e.path(), &dst.join(e.file_name()))?;
        }
        Ok(())
    } else if kind.is_symlink() {
        copy_symlink(src, dst)
    } else if std::fs::hard_link(src, dst).is_ok() {
        Ok(())
    } else {
        std::fs::copy(src, dst).map(|_| ())
    }
}

#[cfg(unix)]
fn copy_symlink(src: &Path, dst: &Path) -> std::io::Result<()> {
    std::os::unix::fs::symlink(std::fs::read_link(src)?, dst)
}

#[cfg(not(unix))]
fn copy_symlink(src: &Path, dst: &Path) -> std::io::Result<()> {
    std::fs::copy(src, dst).map(|_| ())
}

/// Puts `staging` at `target`: a rename when there is no target; otherwise
/// an atomic exchange where the system has one (the old folder is then at
/// `staging`), else the old folder is renamed to `old` first. The old folder
/// is removed.
fn swap_into_place(staging: &Path, target: &Path, old: &Path) -> std::io::Result<()> {
    if !target.exists() {
        return std::fs::rename(staging, target);
    }
    if exchange(staging, target)? {
        return std::fs::remove_dir_all(staging);
    }
    std::fs::rename(target, old)?;
    std::fs::rename(staging, target)?;
    std::fs::remove_dir_all(old)
}

/// Exchanges two paths atomically; `Ok(false)` where the system or the file
/// system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let ca = CString::new(a.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    let cb = CString::new(b.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    // SAFETY: both paths are valid NUL-terminated strings that outlive the
    // call; renameat2 reads them and touches no memory of ours.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EINVAL) | Some(libc::ENOSYS) | Some(libc::ENOTSUP) => Ok(false),
        _ => Err(e),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<bool> {
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mdl-resdir-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    /// A second writer of the same folder is refused with the first one's
    /// pid; files of the previous result go, others' files stay; a folder
    /// with a model file in it is refused. (The folder contents after each
    /// step are the reference.)
    #[test]
    fn swaps_keeps_foreign_files_and_refuses_a_second_writer() {
        let base = temp("swap");
        let out = base.join("out");
        let a = ResultDir::prepare(&out).expect("prepare");
        let e = ResultDir::prepare(&out).err().expect("locked");
        assert!(
            e.to_string()
                .contains(&format!("(pid {})", std::process::id())),
            "{e}"
        );
        let f = a.path().join("climb.svg");
        std::fs::write(&f, "old").expect("write");
        a.commit(&[f]).expect("commit");
        std::fs::write(out.join("graph.svg"), "graph").expect("write");
        let b = ResultDir::prepare(&out).expect("prepare");
        b.carry_over().expect("carry");
        let f = b.path().join("cruise.svg");
        std::fs::write(&f, "new").expect("write");
        b.commit(&[f]).expect("commit");
        let mut names: Vec<_> = std::fs::read_dir(&out)
            .expect("read")
            .map(|e| e.expect("entry").file_name().into_string().expect("utf8"))
            .collect();
        names.sort();
        assert_eq!(names, [MANIFEST, "cruise.svg", "graph.svg"]);
        std::fs::write(out.join("model.mdl"), "x").expect("write");
        let e = ResultDir::prepare(&out).err().expect("foreign");
        assert!(e.to_string().contains("`model.mdl`"), "{e}");
        let _ = std::fs::remove_dir_all(&base);
    }
}
