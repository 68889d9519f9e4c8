//! Writing results without losing them: every file is written to a temporary
//! name in the same folder and renamed into place.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temp file + fsync + rename). If the
/// write fails (a full disk, a file-size limit), the temporary file is
/// removed and `path` keeps its previous contents.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, bytes, None)
}

/// [`write_atomic`], and the previous contents of `path`, if any, are kept
/// as `previous` (renamed, after the new file is safely written and before
/// it takes `path`'s place).
pub fn write_rotating(path: &Path, previous: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, bytes, Some(previous))
}

fn write_with(path: &Path, bytes: &[u8], previous: Option<&Path>) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        if let Some(previous) = previous
            && path.exists()
        {
            std::fs::rename(path, previous)?;
        }
        std::fs::rename(&tmp, path)?;
        // The renames are durable once the folder is synced.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

pub use modlearn_learn::mean_std;
