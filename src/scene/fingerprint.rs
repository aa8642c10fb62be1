//! A scene's fingerprint: the SHA-256 of every file it was made from, named relative to the
//! scene file's folder, so that a prepared scene or a tile made from other files (an edited
//! OBJ, another scene file beside it) is told apart, while a copy of the whole folder
//! elsewhere (another node's mount of a shared file system) is still the same scene.

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Scene;
use crate::error::{Error, Result};

/// One file a scene was made from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileHash {
    /// The path relative to the scene file's folder (as given, where it is not inside it).
    pub name: String,
    /// Size, bytes.
    pub bytes: u64,
    /// SHA-256 of the contents.
    pub sha256: [u8; 32],
}

/// The hashes of every file of a scene, the scene file first.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fingerprint {
    /// The files, in [`Scene::inputs`] order.
    pub files: Vec<FileHash>,
}

impl Fingerprint {
    /// Hashes the files `scene` was read from (read again: they are hashed as they are now).
    pub fn of(scene: &Scene) -> Result<Fingerprint> {
        Fingerprint::of_files(&scene.path, &scene.inputs)
    }

    /// Hashes `files` (the scene file at `scene_path` first), each named relative to the
    /// scene file's folder.
    pub fn of_files(scene_path: &Path, files: &[PathBuf]) -> Result<Fingerprint> {
        let dir = scene_path.parent().unwrap_or(Path::new(""));
        let files = files
            .iter()
            .map(|path| {
                let (bytes, sha256) = hash_file(path)?;
                let name = path.strip_prefix(dir).unwrap_or(path);
                Ok(FileHash {
                    name: name.to_string_lossy().replace('\\', "/"),
                    bytes,
                    sha256,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Fingerprint { files })
    }

    /// Where this fingerprint's files are for a scene file at `scene_path`: that file in
    /// place of the one it was made from, then each other file at its name under
    /// `scene_path`'s folder. Hashing them ([`of_files`](Self::of_files)) and comparing
    /// ([`difference`](Self::difference)) tells whether what was made from the files (a
    /// prepared scene) still stands for the scene as it is now: loading is deterministic, so
    /// the same files read give the same scene and read the same files.
    pub fn paths(&self, scene_path: &Path) -> Vec<PathBuf> {
        let dir = scene_path.parent().unwrap_or(Path::new(""));
        std::iter::once(scene_path.to_path_buf())
            .chain(self.files.iter().skip(1).map(|f| dir.join(&f.name)))
            .collect()
    }

    /// One SHA-256 over every file's name, size and hash: the scene's identity, as tiles
    /// record it.
    pub fn digest(&self) -> [u8; 32] {
        let mut h = Sha256::new();
        for f in &self.files {
            h.update((f.name.len() as u64).to_le_bytes());
            h.update(f.name.as_bytes());
            h.update(f.bytes.to_le_bytes());
            h.update(f.sha256);
        }
        h.finalize().into()
    }

    /// [`digest`](Self::digest) in hexadecimal.
    pub fn hex(&self) -> String {
        hex(&self.digest())
    }

    /// What differs between `self` (what a file was made from) and `now` (the scene as it is),
    /// in words, or `None` if they are the same.
    pub fn difference(&self, now: &Fingerprint) -> Option<String> {
        for f in &self.files {
            match now.files.iter().find(|n| n.name == f.name) {
                None => return Some(format!("{} is no longer part of the scene", f.name)),
                Some(n) if n != f => return Some(format!("{} has changed", f.name)),
                Some(_) => {}
            }
        }
        if let Some(n) = now
            .files
            .iter()
            .find(|n| !self.files.iter().any(|f| f.name == n.name))
        {
            return Some(format!("{} was not part of the scene", n.name));
        }
        // Same files, same contents: only the order can differ.
        (self != now).then(|| "the scene's files are read in another order".to_string())
    }
}

/// Bytes in lowercase hexadecimal.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The size and SHA-256 of a file's contents, read in blocks.
fn hash_file(path: &Path) -> Result<(u64, [u8; 32])> {
    let mut file =
        std::fs::File::open(path).map_err(|e| Error::file(path, format!("cannot open: {e}")))?;
    let mut h = Sha256::new();
    let mut buffer = vec![0u8; 1 << 20];
    let mut bytes = 0u64;
    loop {
        let n = file
            .read(&mut buffer)
            .map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
        if n == 0 {
            break;
        }
        h.update(&buffer[..n]);
        bytes += n as u64;
    }
    Ok((bytes, h.finalize().into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, byte: u8) -> FileHash {
        FileHash {
            name: name.into(),
            bytes: 1,
            sha256: [byte; 32],
        }
    }

    #[test]
    fn a_changed_missing_or_extra_file_is_named_and_changes_the_digest() {
        let made = Fingerprint {
            files: vec![file("scene.toml", 1), file("box.obj", 2)],
        };
        assert_eq!(made.difference(&made.clone()), None);
        let edited = Fingerprint {
            files: vec![file("scene.toml", 1), file("box.obj", 3)],
        };
        assert_eq!(made.difference(&edited).unwrap(), "box.obj has changed");
        assert_ne!(made.digest(), edited.digest());
        let fewer = Fingerprint {
            files: vec![file("scene.toml", 1)],
        };
        assert_eq!(
            made.difference(&fewer).unwrap(),
            "box.obj is no longer part of the scene"
        );
        assert_eq!(
            fewer.difference(&made).unwrap(),
            "box.obj was not part of the scene"
        );
        assert_eq!(hex(&[0, 0xab, 0x10]), "00ab10");
        assert_eq!(made.hex().len(), 64);
    }
}
