//! One run per output folder: every command that writes into `--out` holds
//! `DIR/.ridelab.lock` while it runs, so that two runs started into one folder cannot
//! leave a mix of their files; the second is refused with the folder and the first's
//! process id and command line.
//!
//! The lock is the operating system's advisory lock on the open file
//! ([`std::fs::File::try_lock`]), not the file's existence: the kernel releases it when
//! the process ends in any way (exit, panic, SIGKILL), so a lock file left by a killed
//! run is stale by construction and the next run takes it over — its process id, still
//! in the file, is then named as gone. A run that ends normally removes the file (while
//! it still holds the lock; a run that opened the old file meanwhile sees that the path
//! no longer names it and opens the new one).

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use ridelab_study::scenario::InputError;

/// The lock file's name inside the output folder.
pub const FILE: &str = ".ridelab.lock";

/// The held lock of an output folder; released (and its file removed) when dropped.
pub struct FolderLock {
    path: PathBuf,
    file: File,
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // removed while locked, then unlocked by closing
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// What the lock file says of the run that holds (or held) it: `pid` and the command line.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.rewind().and_then(|_| file.read_to_string(&mut text));
    let text = text.trim();
    if text.is_empty() {
        "a process that has not yet written its id".into()
    } else {
        text.replacen('\t', ": ", 1)
    }
}

/// Whether `file` (open) is still the file at `path` (not removed or replaced since).
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// Lock the output folder `dir` (created if missing) for this process, or refuse: an
/// error naming the folder and the process that holds it.
pub fn lock(dir: &Path) -> Result<FolderLock, InputError> {
    std::fs::create_dir_all(dir).map_err(|e| {
        InputError(format!(
            "{}: cannot create the output folder: {e}",
            dir.display()
        ))
    })?;
    let path = dir.join(FILE);
    let cannot = |e: std::io::Error| InputError(format!("{}: cannot lock: {e}", path.display()));
    // a few tries: each lost race (the holder removed the file just after we opened it)
    // is followed by a fresh open
    for _ in 0..100 {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(cannot)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(InputError(format!(
                    "{}: another ridelab run is writing into this folder (process {}); wait for it \
                     to end, or choose another --out",
                    dir.display(),
                    holder(&mut file)
                )));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(cannot(e)),
        }
        if !still_at(&file, &path) {
            continue; // removed by the run that held it: lock the new file
        }
        let command: Vec<String> = std::env::args().collect();
        file.set_len(0)
            .and_then(|_| file.rewind())
            .and_then(|_| writeln!(file, "{}\t{}", std::process::id(), command.join(" ")))
            .map_err(cannot)?;
        return Ok(FolderLock { path, file });
    }
    Err(InputError(format!(
        "{}: cannot lock: the lock file keeps being replaced",
        path.display()
    )))
}
