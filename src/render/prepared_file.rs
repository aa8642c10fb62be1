//! The prepared-scene file of `lightcuts prepare`: everything a render does before its first
//! eye ray that does not need the ray tracer's acceleration structure (the point lights from
//! every source, the VPLs, the light trees with their representative sets), written once so
//! that the tiles of a render farm read it instead of each redoing it, and the pilot's
//! estimate of each row's work ([`Pilot`]), so that they cut their bands at equal work. The
//! geometry is not in it: every render still reads the meshes and builds Embree's scene.
//!
//! Layout, all integers little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | [`MAGIC`], `lcprep\n\0` |
//! | 4 | [`FORMAT_VERSION`], u32 |
//! | 8 | length of the header, u64 |
//! | n | the [`PreparedHeader`], postcard |
//! | rest | the payload: the lights, their origins, what instant radiosity made and the trees, postcard |
//!
//! The header is read and checked before the payload is decoded: the format version, the
//! build's layout probe (a hash of a tiny scene's trees serialised, so that a build whose
//! light-tree nodes changed refuses an older file instead of misreading it), the scene's
//! [`Fingerprint`] against the files as they are now, the seed and the representative sets,
//! and the payload's length and SHA-256 (a truncated or damaged file is refused). Every
//! mismatch is an input error (exit 2) saying what to do: prepare again.
//!
//! Postcard (serde) rather than a hand-written format: its wire format is specified and
//! stable since 1.0, compact (variable-length integers, floats as their bits, so that the
//! round trip is exact), and it is actively maintained; bincode, the usual alternative, is
//! no longer maintained (its last release is a compile error).

use std::io::Write;
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Prepared;
use super::pilot::Pilot;
use crate::error::{Error, Result};
use crate::lights::{DirectionalLight, IndirectStats, LightSet, OmniLight, OrientedLight, Origins};
use crate::lighttree::{LightTree, LightTrees, MAX_REPRESENTATIVE_SETS};
use crate::limits::{exceeds_available_memory, format_bytes};
use crate::scene::{Fingerprint, Scene};

/// The first eight bytes of a prepared-scene file.
pub const MAGIC: [u8; 8] = *b"lcprep\n\0";

/// The version of the layout above and of the header; raised whenever either changes (2:
/// the pilot).
pub const FORMAT_VERSION: u32 = 2;

/// What a prepared-scene file says about itself, checked before its payload is read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PreparedHeader {
    /// The version of lightcuts that wrote it.
    pub program: String,
    /// SHA-256 of this build's serialised probe trees ([`layout_probe`]).
    pub layout: [u8; 32],
    /// The files of the scene it was made from, as they were.
    pub fingerprint: Fingerprint,
    /// The seed the lights and the trees were drawn with.
    pub seed: u64,
    /// Representative sets of each tree (the eye rays per pixel, at most
    /// [`MAX_REPRESENTATIVE_SETS`]).
    pub representative_sets: u32,
    /// Point lights by type: omni, oriented, directional.
    pub lights: [u64; 3],
    /// Length of the payload, bytes.
    pub payload_bytes: u64,
    /// SHA-256 of the payload.
    pub payload_sha256: [u8; 32],
    /// Each row's estimated work, where the scene's method renders pixel by pixel: in the
    /// header, so that a tile reads its bands before the payload.
    pub pilot: Option<Pilot>,
}

/// What a prepared scene holds, borrowed for writing.
#[derive(Serialize)]
struct PayloadRef<'a> {
    lights: &'a LightSet,
    origins: &'a Origins,
    indirect: &'a IndirectStats,
    trees: &'a LightTrees,
}

/// What a prepared scene holds, read back: the fields of [`PayloadRef`] in its order.
#[derive(Deserialize)]
struct Payload {
    lights: LightSet,
    origins: Origins,
    indirect: IndirectStats,
    trees: LightTrees,
}

/// The representative sets a scene's trees get: one per gather point of a pixel (its eye
/// rays, and with a medium their scattering points), at most [`MAX_REPRESENTATIVE_SETS`]
/// (as [`Prepared::trees`] builds them).
pub fn representative_sets(scene: &Scene) -> u32 {
    let per_eye_ray = 1 + scene.medium.map_or(0, |m| m.gather_points);
    scene
        .film
        .spp
        .saturating_mul(per_eye_ray)
        .clamp(1, MAX_REPRESENTATIVE_SETS as u32)
}

/// Writes `prepared` (its trees are built first if they were not) to `path`, with the
/// fingerprint of its scene's files and `pilot`. The file is written beside `path` and
/// renamed into place, so that a reader never sees half of one.
pub fn write_prepared(
    path: &Path,
    prepared: &Prepared,
    fingerprint: &Fingerprint,
    pilot: Option<Pilot>,
) -> Result<()> {
    let payload = postcard::to_allocvec(&PayloadRef {
        lights: &prepared.lights,
        origins: &prepared.origins,
        indirect: &prepared.indirect,
        trees: prepared.trees(),
    })
    .map_err(|e| Error::Internal(format!("cannot serialise the prepared scene: {e}")))?;
    let counts = prepared.lights.counts();
    let header = PreparedHeader {
        program: env!("CARGO_PKG_VERSION").to_string(),
        layout: layout_probe(),
        fingerprint: fingerprint.clone(),
        seed: prepared.scene.seed,
        representative_sets: representative_sets(&prepared.scene),
        lights: counts.as_array().map(|&n| n as u64),
        payload_bytes: payload.len() as u64,
        payload_sha256: Sha256::digest(&payload).into(),
        pilot,
    };
    let header = postcard::to_allocvec(&header)
        .map_err(|e| Error::Internal(format!("cannot serialise the header: {e}")))?;
    let write = |to: &Path| -> std::io::Result<()> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(to)?);
        file.write_all(&MAGIC)?;
        file.write_all(&FORMAT_VERSION.to_le_bytes())?;
        file.write_all(&(header.len() as u64).to_le_bytes())?;
        file.write_all(&header)?;
        file.write_all(&payload)?;
        file.into_inner().map_err(|e| e.into_error())?.sync_all()
    };
    crate::image::write_atomically(path, write)
}

/// Reads the prepared scene at `path` for `scene` (loaded from its files, with the seed and
/// eye rays per pixel of the render that asks) and builds the ray-tracing scene with at most
/// `threads` Embree threads (0: all cores). Refuses, as input errors, a file that is not one,
/// of another format or build, made from other files than `scene`'s as they are now
/// (`fingerprint`), with another seed or number of representative sets, or damaged.
pub fn read_prepared(
    path: &Path,
    scene: Scene,
    fingerprint: &Fingerprint,
    threads: usize,
) -> Result<Prepared> {
    let (header, payload) = read_checked(path, &scene, fingerprint)?;
    let bad = |message: String| Error::file(path, message);
    let Payload {
        lights,
        origins,
        indirect,
        trees,
    } = postcard::from_bytes(&payload)
        .map_err(|e| bad(format!("cannot decode the prepared scene: {e}")))?;
    let counts = lights.counts();
    if counts.as_array().map(|&n| n as u64) != header.lights {
        return Err(bad("the light counts differ from its header's".into()));
    }
    check_trees(&lights, &trees, header.representative_sets as usize).map_err(bad)?;
    Prepared::from_parts(scene, threads, lights, origins, indirect, trees)
}

/// Reads the header of the prepared scene at `path` and checks it against `scene` and the
/// build; with the payload, whose checksum was verified.
fn read_checked(
    path: &Path,
    scene: &Scene,
    fingerprint: &Fingerprint,
) -> Result<(PreparedHeader, Vec<u8>)> {
    let bad = |message: String| Error::file(path, message);
    let size = std::fs::metadata(path)
        .map_err(|e| bad(format!("cannot read: {e}")))?
        .len();
    if let Some(why) = exceeds_available_memory(size) {
        return Err(bad(format!(
            "{} prepared scene: {why}",
            format_bytes(size as f64)
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let (header, payload) = decode_header(path, &bytes, scene, fingerprint)?;
    if payload.len() as u64 != header.payload_bytes {
        return Err(bad(format!(
            "truncated or damaged: {} bytes of payload, the header says {}",
            payload.len(),
            header.payload_bytes
        )));
    }
    if <[u8; 32]>::from(Sha256::digest(payload)) != header.payload_sha256 {
        return Err(bad("damaged: the payload's checksum does not match".into()));
    }
    Ok((header, payload.to_vec()))
}

/// Reads and checks the header of the prepared scene at `path` against `scene` and the
/// build ([`read_prepared`]'s checks but the payload's): what a tile needs before it knows
/// its rows. The payload is checked when it is read.
pub fn read_prepared_header(
    path: &Path,
    scene: &Scene,
    fingerprint: &Fingerprint,
) -> Result<PreparedHeader> {
    use std::io::Read;
    let bad = |message: String| Error::file(path, message);
    let mut file = std::fs::File::open(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let mut prefix = vec![0u8; 20];
    // A short file is refused by `decode_header` with the rest.
    let n = file
        .read(&mut prefix)
        .map_err(|e| bad(format!("cannot read: {e}")))?;
    prefix.truncate(n);
    if n == 20 && prefix[..8] == MAGIC {
        let header_len = u64::from_le_bytes(prefix[12..20].try_into().expect("8 bytes"));
        let size = file.metadata().map_or(0, |m| m.len());
        if header_len <= size {
            let mut header = vec![0u8; header_len as usize];
            file.read_exact(&mut header)
                .map_err(|e| bad(format!("cannot read: {e}")))?;
            prefix.extend(header);
        }
    }
    decode_header(path, &prefix, scene, fingerprint).map(|(header, _)| header)
}

/// Decodes and checks the header at the start of `bytes` (a prepared scene's file, or its
/// start) read from `path`; with the bytes after it.
fn decode_header<'b>(
    path: &Path,
    bytes: &'b [u8],
    scene: &Scene,
    fingerprint: &Fingerprint,
) -> Result<(PreparedHeader, &'b [u8])> {
    let bad = |message: String| Error::file(path, message);
    let again = format!("run `lightcuts prepare {}` again", scene.path.display());
    if bytes.len() < 20 || bytes[..8] != MAGIC {
        return Err(bad(
            "not a prepared scene (lightcuts prepare writes them)".into()
        ));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(bad(format!(
            "prepared-scene format {version}; this lightcuts reads format {FORMAT_VERSION}: {again}"
        )));
    }
    let header_len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let rest = &bytes[20..];
    if header_len > rest.len() as u64 {
        return Err(bad("truncated: the header is cut short".into()));
    }
    let (header_bytes, payload) = rest.split_at(header_len as usize);
    let header: PreparedHeader = postcard::from_bytes(header_bytes)
        .map_err(|e| bad(format!("cannot decode the header: {e}")))?;
    if header.layout != layout_probe() {
        return Err(bad(format!(
            "written by another build of lightcuts ({}) whose light trees are laid out differently: {again}",
            header.program
        )));
    }
    if let Some(what) = header.fingerprint.difference(fingerprint) {
        return Err(bad(format!(
            "stale or foreign: made from other files than {} ({what}): {again}",
            scene.path.display()
        )));
    }
    if header.seed != scene.seed {
        return Err(bad(format!(
            "prepared with seed {}, the render asks for seed {}: {again} with --seed {}",
            header.seed, scene.seed, scene.seed
        )));
    }
    let sets = representative_sets(scene);
    if header.representative_sets != sets {
        return Err(bad(format!(
            "prepared with {} representative sets (one per eye ray of a pixel, at most {MAX_REPRESENTATIVE_SETS}), the render needs {sets}: {again} with --spp {}",
            header.representative_sets, scene.film.spp
        )));
    }
    Ok((header, payload))
}

/// Checks what the renderers index by without bounds they could check: each tree has its
/// type's lights as leaves and one cluster per merge, children before their parent, and
/// representatives among the leaves. A decoded file with a sound checksum passes; this
/// keeps a file that was made to fit from panicking a render.
fn check_trees(lights: &LightSet, trees: &LightTrees, sets: usize) -> Result<(), String> {
    if !lights.motion.is_empty() && lights.motion.len() != lights.oriented.len() {
        return Err(format!(
            "{} light motions for {} oriented lights",
            lights.motion.len(),
            lights.oriented.len()
        ));
    }
    let kinds: [(&str, usize, &Option<LightTree>); 3] = [
        ("omni", lights.omni.len(), &trees.omni),
        ("oriented", lights.oriented.len(), &trees.oriented),
        ("directional", lights.directional.len(), &trees.directional),
    ];
    for (name, n, tree) in kinds {
        let Some(tree) = tree else {
            if n > 0 {
                return Err(format!("{n} {name} lights but no tree over them"));
            }
            continue;
        };
        if n == 0 || tree.nodes.len() != 2 * n - 1 || tree.sets() != sets.max(1) {
            return Err(format!("the {name} tree does not fit its {n} lights"));
        }
        for (i, node) in tree.nodes.iter().enumerate() {
            let fits = match node.children {
                None => i < n,
                Some([a, b]) => i >= n && (a as usize) < i && (b as usize) < i && a != b,
            };
            let represented =
                (0..tree.sets()).all(|s| (tree.representative(i as u32, s) as usize) < n);
            if !fits || !represented {
                return Err(format!("node {i} of the {name} tree is malformed"));
            }
        }
    }
    Ok(())
}

/// SHA-256 of the trees of three fixed lights (one of each type, two representative sets),
/// serialised: it changes when the node layout or the trees' construction does, so that a
/// file written by a build that differs there is refused rather than misread.
pub fn layout_probe() -> [u8; 32] {
    let lights = LightSet {
        omni: vec![
            OmniLight {
                position: Vec3::new(1.0, 2.0, 3.0),
                intensity: Vec3::new(1.0, 0.5, 0.25),
            };
            2
        ],
        oriented: vec![
            OrientedLight {
                position: Vec3::new(-1.0, 0.0, 2.0),
                normal: Vec3::Y,
                intensity: Vec3::splat(2.0),
                clamp_distance_squared: 0.5,
            };
            2
        ],
        directional: vec![DirectionalLight {
            direction: -Vec3::Z,
            intensity: Vec3::splat(3.0),
        }],
        motion: vec![Vec3::ZERO, Vec3::X],
    };
    let trees = LightTrees::build(&lights, 7, 2);
    let bytes = postcard::to_allocvec(&PayloadRef {
        lights: &lights,
        origins: &Origins::default(),
        indirect: &IndirectStats::default(),
        trees: &trees,
    })
    .expect("serialising fixed values into memory cannot fail");
    Sha256::digest(&bytes).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_probe_is_the_same_every_time() {
        assert_eq!(layout_probe(), layout_probe());
    }

    #[test]
    fn trees_that_do_not_fit_their_lights_are_refused() {
        let mut lights = LightSet::default();
        for i in 0..5 {
            lights.omni.push(OmniLight {
                position: Vec3::X * i as f32,
                intensity: Vec3::ONE,
            });
        }
        let trees = LightTrees::build(&lights, 1, 2);
        assert_eq!(check_trees(&lights, &trees, 2), Ok(()));
        assert!(check_trees(&lights, &trees, 3).is_err(), "other sets");
        let mut fewer = lights.clone();
        fewer.omni.pop();
        assert!(check_trees(&fewer, &trees, 2).is_err(), "other light count");
        let mut forward = trees.clone();
        let root = forward.omni.as_ref().unwrap().root() as usize;
        forward.omni.as_mut().unwrap().nodes[5].children = Some([0, root as u32]);
        let err = check_trees(&lights, &forward, 2).unwrap_err();
        assert_eq!(err, "node 5 of the omni tree is malformed");
        let mut missing = trees.clone();
        missing.omni = None;
        assert!(check_trees(&lights, &missing, 2).is_err(), "no tree");
    }
}
