//! The prepared-scene file of `lightcuts prepare`: everything a render does before its first
//! eye ray that does not need the ray tracer's acceleration structure (the scene as loaded,
//! its meshes, materials, textures and maps included; the point lights from every source, the
//! VPLs, the light trees with their representative sets), written once so that the tiles of
//! a render farm read it instead of each redoing it. A render that reads it
//! parses no OBJ: it hashes the files the scene was made from, to know that they are
//! unchanged, and builds Embree's scene from the stored triangles.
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
//! build's layout probe (a hash of a tiny scene and its trees serialised, so that a build
//! whose scene types or light-tree nodes changed refuses an older file instead of misreading
//! it), the scene's [`Fingerprint`] against the files it names as they are now, and the
//! payload's length and SHA-256 (a truncated or damaged file is refused); once the render's
//! flags are laid over the scene, its seed and representative sets. Every mismatch is an
//! input error (exit 2) saying what to do: prepare again.
//!
//! Postcard (serde) rather than a hand-written format: its wire format is specified and
//! stable since 1.0, compact (variable-length integers, floats as their bits, so that the
//! round trip is exact), and it is actively maintained; bincode, the usual alternative, is
//! no longer maintained (its last release is a compile error).

use std::io::{Read, Write};
use std::path::Path;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::Prepared;
use crate::error::{Error, Result};
use crate::lights::{DirectionalLight, IndirectStats, LightSet, OmniLight, OrientedLight, Origins};
use crate::lighttree::{LightTree, LightTrees, MAX_REPRESENTATIVE_SETS};
use crate::limits::{
    MAX_COORDINATE, MAX_MEDIUM_GATHER_POINTS, exceeds_available_memory, format_bytes,
};
use crate::math::Aabb;
use crate::scene::{
    Camera, Environment, EnvironmentLight, Film, Fingerprint, Geometry, IndirectSettings, LatLong,
    Lens, Lobe, Material, Medium, Placement, Portal, Scene, Settings, Texture, View,
};

/// The first eight bytes of a prepared-scene file.
pub const MAGIC: [u8; 8] = *b"lcprep\n\0";

/// The version of the layout above and of the header; raised whenever either changes (2:
/// the pilot; 3: the scene; 4: no pilot, the tiles being interleaved rows; 5: portals; 6:
/// the geometry's arrays, the tree nodes and the representatives as blocks of bytes,
/// [`crate::flat`]).
pub const FORMAT_VERSION: u32 = 6;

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
}

/// The scene file's own film and seed. `prepare`'s flags may override them in the scene it
/// prepares; a render of the prepared file starts from the file's, as a render of the scene
/// file does, and lays its own flags over them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AsWritten {
    /// `[film]` as the scene file has it.
    pub film: Film,
    /// `[render] seed` as the scene file has it.
    pub seed: u64,
}

/// What a prepared scene holds, borrowed for writing.
#[derive(Serialize)]
struct PayloadRef<'a> {
    scene: &'a Scene,
    written: AsWritten,
    lights: &'a LightSet,
    origins: &'a Origins,
    indirect: &'a IndirectStats,
    trees: &'a LightTrees,
}

/// What a prepared scene holds, read back: the fields of [`PayloadRef`] in its order.
#[derive(Deserialize)]
struct Payload {
    scene: Scene,
    written: AsWritten,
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
/// fingerprint of its scene's files and the scene file's own film and seed (`written`). The
/// file is written beside `path` and renamed into place, so that a reader never sees half of
/// one.
pub fn write_prepared(
    path: &Path,
    prepared: &Prepared,
    fingerprint: &Fingerprint,
    written: AsWritten,
) -> Result<()> {
    let payload = postcard::to_allocvec(&PayloadRef {
        scene: &prepared.scene,
        written,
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

/// A prepared-scene file, read and checked against the files of its scene as they are now:
/// what it made of the scene, for [`PreparedFile::into_prepared`] to join with the scene
/// [`PreparedFile::open`] gave (the render's flags laid over it).
pub struct PreparedFile {
    header: PreparedHeader,
    lights: LightSet,
    origins: Origins,
    indirect: IndirectStats,
    trees: LightTrees,
}

impl PreparedFile {
    /// Reads the prepared scene at `path` for the scene file at `scene_path`, with its scene
    /// as the scene file and the files it names load (the file's own film and seed; its
    /// path and inputs `scene_path`'s), so that a render reads no mesh. Refuses, as input
    /// errors, a file that is not one, of another format or build, made from other files
    /// than `scene_path`'s as they are now, or damaged.
    pub fn open(path: &Path, scene_path: &Path) -> Result<(Scene, PreparedFile)> {
        let bad = |message: String| Error::file(path, message);
        let again = format!("run `lightcuts prepare {}` again", scene_path.display());
        let size = std::fs::metadata(path)
            .map_err(|e| bad(format!("cannot read: {e}")))?
            .len();
        if let Some(why) = exceeds_available_memory(size) {
            return Err(bad(format!(
                "{} prepared scene: {why}",
                format_bytes(size as f64)
            )));
        }
        let cannot_read = |e: std::io::Error| bad(format!("cannot read: {e}"));
        let mut file = std::fs::File::open(path).map_err(cannot_read)?;
        let (header, header_end) = read_header(path, &mut file, size, &again)?;
        let inputs = header.fingerprint.paths(scene_path);
        // A tile pays this load again for every tile of a frame, so what does not depend
        // on what runs beside it: the scene's files (Grand Central's 42 MB OBJ, about 0.035
        // s) are hashed while the payload is read (55 MB, about 0.06 s), and the payload's
        // own hash (about 0.035 s) taken while it is decoded (about 0.08 s). Their verdicts
        // are read in the order the checks had when they ran one after another, so that a
        // stale file is called stale even where it also fails to decode.
        let mut payload = Vec::with_capacity(size.saturating_sub(header_end) as usize);
        let (now, read) = std::thread::scope(|s| {
            let hashing = s.spawn(|| Fingerprint::of_files(scene_path, &inputs));
            let read = file.read_to_end(&mut payload).map_err(cannot_read);
            (rejoin(hashing), read)
        });
        read?;
        let (checksum, decoded) = std::thread::scope(|s| {
            let summing = s.spawn(|| <[u8; 32]>::from(Sha256::digest(&payload)));
            let decoded = postcard::from_bytes::<Payload>(&payload);
            (rejoin(summing), decoded)
        });
        if let Some(what) = header.fingerprint.difference(&now?) {
            return Err(bad(format!(
                "stale or foreign: made from other files than {} ({what}): {again}",
                scene_path.display()
            )));
        }
        if payload.len() as u64 != header.payload_bytes {
            return Err(bad(format!(
                "truncated or damaged: {} bytes of payload, the header says {}",
                payload.len(),
                header.payload_bytes
            )));
        }
        if checksum != header.payload_sha256 {
            return Err(bad("damaged: the payload's checksum does not match".into()));
        }
        let Payload {
            mut scene,
            written,
            lights,
            origins,
            indirect,
            trees,
        } = decoded.map_err(|e| bad(format!("cannot decode the prepared scene: {e}")))?;
        let counts = lights.counts();
        if counts.as_array().map(|&n| n as u64) != header.lights {
            return Err(bad("the light counts differ from its header's".into()));
        }
        check_lights("the lights", &lights).map_err(bad)?;
        check_trees(&lights, &trees, header.representative_sets as usize).map_err(bad)?;
        check_scene(&scene).map_err(bad)?;
        check_film(&written.film).map_err(bad)?;
        scene.path = scene_path.to_path_buf();
        scene.inputs = inputs;
        scene.film = written.film;
        scene.seed = written.seed;
        let file = PreparedFile {
            header,
            lights,
            origins,
            indirect,
            trees,
        };
        Ok((scene, file))
    }

    /// The header: the files the scene was made from (as they are now: `open` checked).
    pub fn header(&self) -> &PreparedHeader {
        &self.header
    }

    /// The prepared scene of `scene` (the scene [`open`](Self::open) gave, the render's flags
    /// over it), with the ray-tracing scene built with at most `threads` Embree threads (0:
    /// all cores). Refuses, as input errors naming `path` (the file's), another seed or
    /// number of representative sets than it was prepared with.
    pub fn into_prepared(self, path: &Path, scene: Scene, threads: usize) -> Result<Prepared> {
        let bad = |message: String| Error::file(path, message);
        let again = format!("run `lightcuts prepare {}` again", scene.path.display());
        let header = &self.header;
        if header.seed != scene.seed {
            return Err(bad(format!(
                "prepared with seed {}, the render asks for seed {}: {again} with --seed {}",
                header.seed, scene.seed, scene.seed
            )));
        }
        let sets = representative_sets(&scene);
        if header.representative_sets != sets {
            return Err(bad(format!(
                "prepared with {} representative sets (one per eye ray of a pixel, at most {MAX_REPRESENTATIVE_SETS}), the render needs {sets}: {again} with --spp {}",
                header.representative_sets, scene.film.spp
            )));
        }
        Prepared::from_parts(
            scene,
            threads,
            self.lights,
            self.origins,
            self.indirect,
            self.trees,
        )
    }
}

/// What a scoped thread returned; its panic, if it panicked, goes on in this thread.
fn rejoin<T>(thread: std::thread::ScopedJoinHandle<'_, T>) -> T {
    thread
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// Reads and checks the header at the start of `file` (a prepared scene's, `size` bytes, read
/// from `path`): the magic, the format version and the build's layout (`again`: what to do
/// about a mismatch); with the offset of the payload that follows it.
fn read_header(
    path: &Path,
    file: &mut impl Read,
    size: u64,
    again: &str,
) -> Result<(PreparedHeader, u64)> {
    let bad = |message: String| Error::file(path, message);
    let mut prefix = [0; 20];
    if size < 20 || file.read_exact(&mut prefix).is_err() || prefix[..8] != MAGIC {
        return Err(bad(
            "not a prepared scene (lightcuts prepare writes them)".into()
        ));
    }
    let version = u32::from_le_bytes(prefix[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(bad(format!(
            "prepared-scene format {version}; this lightcuts reads format {FORMAT_VERSION}: {again}"
        )));
    }
    let header_len = u64::from_le_bytes(prefix[12..20].try_into().expect("8 bytes"));
    let mut header_bytes = Vec::new();
    let read = file
        .take(header_len)
        .read_to_end(&mut header_bytes)
        .map_err(|e| bad(format!("cannot read: {e}")))?;
    if header_len > size - 20 || (read as u64) < header_len {
        return Err(bad("truncated: the header is cut short".into()));
    }
    let header: PreparedHeader = postcard::from_bytes(&header_bytes)
        .map_err(|e| bad(format!("cannot decode the header: {e}")))?;
    if header.layout != layout_probe() {
        return Err(bad(format!(
            "written by another build of lightcuts ({}) whose scenes or light trees are laid out differently: {again}",
            header.program
        )));
    }
    if header.fingerprint.files.is_empty() {
        return Err(bad("names no scene file".into()));
    }
    Ok((header, 20 + header_len))
}

/// Checks what the renderers index by in a decoded scene (textures and maps check their
/// own sizes as they are decoded): vertices, uvs and motions of one count, triangles'
/// vertices and materials among them, materials' textures among the textures; and what
/// loading limits that would otherwise pass unseen: finite vertices within
/// [`MAX_COORDINATE`], the medium's gather points per eye ray; and the values loading checks
/// that a render then trusts: a view a camera can be made of, materials, texels and maps
/// finite and non-negative, the `[[light]]`s, the sun and the medium. (A file that decodes
/// with a sound checksum passes them all; they keep one made to fit from panicking a render
/// or giving it NaN, which the prepared-file fuzz target checks.)
fn check_scene(scene: &Scene) -> Result<(), String> {
    check_view(&scene.view)?;
    check_lights("the scene's [[light]]s", &scene.lights)?;
    if let Some(sun) = &scene.sun
        && !(unit(sun.direction) && radiant(sun.intensity))
    {
        return Err("the sun is not a unit direction with a finite, non-negative intensity".into());
    }
    for m in &scene.materials {
        let lobe = match m.lobe {
            Lobe::None => true,
            Lobe::Phong { ks, exponent } => radiant(ks) && exponent.is_finite() && exponent >= 0.0,
            Lobe::Ward { ks, alpha } => radiant(ks) && alpha.is_finite() && alpha > 0.0,
        };
        if !(radiant(m.kd) && radiant(m.emission) && lobe) {
            return Err(format!(
                "material '{}' has a value out of its range",
                m.name
            ));
        }
    }
    if scene
        .textures
        .iter()
        .any(|t| !t.texels().iter().all(|&c| radiant(c)))
    {
        return Err("a texture has a texel that is not finite and non-negative".into());
    }
    for map in [&scene.environment, &scene.sky].into_iter().flatten() {
        let e = &map.map;
        let sound = e.scale().is_finite()
            && e.scale() >= 0.0
            && e.rotation().is_finite()
            && e.map().texels.iter().all(|&c| radiant(c));
        if !sound {
            return Err("a map around the scene has a value that is not finite".into());
        }
    }
    if let Some(m) = &scene.medium
        && !(radiant(m.sigma_a)
            && radiant(m.sigma_s)
            && placed(&m.bounds.min)
            && placed(&m.bounds.max))
    {
        return Err("the medium has a value out of its range".into());
    }
    let g = &scene.geometry;
    let n = g.positions.len();
    if g.uvs.len() != n || !(g.motion.is_empty() || g.motion.len() == n) {
        return Err(format!(
            "{n} vertices with {} uvs and {} motions",
            g.uvs.len(),
            g.motion.len()
        ));
    }
    if g.triangle_materials.len() != g.triangles.len() {
        return Err(format!(
            "{} triangles with {} materials",
            g.triangles.len(),
            g.triangle_materials.len()
        ));
    }
    // Loading refuses these; Embree and the bounds would take them in silently.
    if let Some(v) = g.positions.iter().chain(&g.motion).position(|v| !placed(v)) {
        return Err(format!(
            "vertex {} is not finite or beyond {MAX_COORDINATE:e}",
            v % n.max(1)
        ));
    }
    // A portal of NaNs would admit no ray: every distant light black, silently.
    if let Some(i) = scene
        .portals
        .list()
        .iter()
        .position(|p| ![p.corner, p.u, p.v].iter().all(placed) || !p.spans_area())
    {
        return Err(format!(
            "portal {i} is not finite, beyond {MAX_COORDINATE:e} or without area"
        ));
    }
    if let Some(m) = scene.medium
        && !(1..=MAX_MEDIUM_GATHER_POINTS).contains(&m.gather_points)
    {
        return Err(format!(
            "{} gather points per eye ray in the medium",
            m.gather_points
        ));
    }
    if let Some(t) = g
        .triangles
        .iter()
        .position(|t| t.iter().any(|&v| v as usize >= n))
    {
        return Err(format!("triangle {t} has a vertex out of range"));
    }
    let materials = scene.materials.len();
    if let Some(t) = g
        .triangle_materials
        .iter()
        .position(|&m| m as usize >= materials)
    {
        return Err(format!("triangle {t} has a material out of range"));
    }
    let textures = scene.textures.len();
    if let Some(m) = scene.materials.iter().find(|m| {
        [m.kd_texture, m.emission_texture]
            .iter()
            .flatten()
            .any(|&t| t >= textures)
    }) {
        return Err(format!("material '{}' has a texture out of range", m.name));
    }
    Ok(())
}

/// A finite point within [`MAX_COORDINATE`], as loading accepts.
fn placed(v: &Vec3) -> bool {
    v.is_finite() && v.abs().max_element() <= MAX_COORDINATE
}

/// A colour (intensity, reflectance, radiance) with finite, non-negative channels.
fn radiant(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0
}

/// A unit vector, to the rounding of a normalised one.
fn unit(v: Vec3) -> bool {
    v.is_finite() && (v.length_squared() - 1.0).abs() < 1e-4
}

/// The view loading accepts: a camera can be made of it, its lens opened and its shutter
/// ordered (a render makes its camera expecting that).
fn check_view(view: &View) -> Result<(), String> {
    let camera = Camera::new(view.position, view.look_at, view.up, view.fov_y_deg, 1, 1)
        .filter(|_| [view.position, view.look_at, view.up].iter().all(placed))
        .and_then(|c| c.with_lens(view.lens));
    let [open, close] = view.shutter;
    if camera.is_none() || !(open.is_finite() && close.is_finite() && open <= close) {
        return Err("the camera's view, lens or shutter is not one a scene file may give".into());
    }
    Ok(())
}

/// The film loading accepts: at least one pixel and one eye ray, within the limits.
fn check_film(film: &Film) -> Result<(), String> {
    if film.width == 0 || film.height == 0 || film.spp == 0 {
        return Err("a film without pixels or eye rays".into());
    }
    film.problem().map_or(Ok(()), Err)
}

/// Point lights (`what`) as the renderers take them: finite positions within
/// [`MAX_COORDINATE`] and motions, unit normals and directions, finite non-negative
/// intensities and clamp distances.
fn check_lights(what: &str, lights: &LightSet) -> Result<(), String> {
    let omni = lights
        .omni
        .iter()
        .all(|l| placed(&l.position) && radiant(l.intensity));
    let oriented = lights.oriented.iter().all(|l| {
        placed(&l.position)
            && unit(l.normal)
            && radiant(l.intensity)
            && l.clamp_distance_squared.is_finite()
            && l.clamp_distance_squared >= 0.0
    });
    let directional = lights
        .directional
        .iter()
        .all(|l| unit(l.direction) && radiant(l.intensity));
    let motion = lights.motion.iter().all(placed)
        && (lights.motion.is_empty() || lights.motion.len() == lights.oriented.len());
    if !(omni && oriented && directional && motion) {
        return Err(format!("{what} have a value out of its range"));
    }
    Ok(())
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
        if n == 0
            || tree.nodes.len() != 2 * n - 1
            || tree.sets() != sets.max(1)
            || !tree.representatives_fit(n)
        {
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
    // The structure is sound: now the values, which every bound and estimate trusts.
    trees.check(lights)
}

/// SHA-256 of a fixed payload, serialised: a scene with one of everything a scene can hold
/// and the trees of three fixed lights (one of each type, two representative sets). It
/// changes when the layout of the scene's types, of the light-tree nodes or the trees'
/// construction does, so that a file written by a build that differs there is refused rather
/// than misread (postcard's encoding does not describe itself).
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
    let scene = probe_scene(&lights);
    let bytes = postcard::to_allocvec(&PayloadRef {
        scene: &scene,
        written: AsWritten {
            film: scene.film,
            seed: 5,
        },
        lights: &lights,
        origins: &Origins::default(),
        indirect: &IndirectStats::default(),
        trees: &trees,
    })
    .expect("serialising fixed values into memory cannot fail");
    Sha256::digest(&bytes).into()
}

/// A scene with one of every part ([`layout_probe`]'s): one moving triangle with a textured
/// Ward material, `lights`, an environment, a sky and sun, indirect light and a medium.
fn probe_scene(lights: &LightSet) -> Scene {
    let map = |v: f32| EnvironmentLight {
        map: Environment::new(LatLong::new(2, 1, vec![Vec3::splat(v); 2]), 0.5, 30.0),
        lights: 3,
    };
    Scene {
        path: "probe.toml".into(),
        film: Film {
            width: 4,
            height: 3,
            spp: 2,
        },
        view: View {
            position: Vec3::Z,
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 40.0,
            lens: Lens {
                aperture_radius: 0.1,
                focus_distance: 2.0,
            },
            shutter: [0.0, 1.0],
        },
        geometry: Geometry {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
            triangles: vec![[0, 1, 2]],
            triangle_materials: vec![0],
            motion: vec![Vec3::X; 3],
        },
        materials: vec![Material {
            name: "probe".into(),
            kd: Vec3::splat(0.5),
            kd_texture: Some(0),
            lobe: Lobe::Ward {
                ks: Vec3::splat(0.2),
                alpha: 0.1,
            },
            emission: Vec3::ONE,
            emission_texture: Some(0),
        }],
        textures: vec![Texture::new(1, 2, vec![Vec3::ONE, Vec3::ZERO])],
        lights: lights.clone(),
        area_light_samples: 9,
        seed: 5,
        settings: Settings::default(),
        environment: Some(map(1.0)),
        sky: Some(map(2.0)),
        sun: Some(lights.directional[0]),
        indirect: IndirectSettings {
            vpls: 10,
            max_bounces: 2,
            clamp: 0.01,
        },
        medium: Some(Medium {
            sigma_a: Vec3::splat(0.1),
            sigma_s: Vec3::splat(0.2),
            bounds: Aabb::point(Vec3::ZERO).union(Aabb::point(Vec3::ONE)),
            gather_points: 4,
            placement: Placement::Transmittance,
        }),
        portals: vec![Portal {
            corner: Vec3::ZERO,
            u: Vec3::X,
            v: Vec3::Y,
        }]
        .into(),
        warnings: vec!["probe".into()],
        inputs: vec!["probe.toml".into()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_probe_is_the_same_every_time() {
        assert_eq!(layout_probe(), layout_probe());
    }

    #[test]
    fn a_scene_comes_back_bit_for_bit_and_one_that_does_not_hold_together_is_refused() {
        let lights = LightSet {
            directional: vec![DirectionalLight {
                direction: Vec3::Y,
                intensity: Vec3::ONE,
            }],
            ..LightSet::default()
        };
        let scene = probe_scene(&lights);
        let bytes = postcard::to_allocvec(&scene).unwrap();
        let back: Scene = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(postcard::to_allocvec(&back).unwrap(), bytes);
        assert_eq!(check_scene(&back), Ok(()));

        let broken = |f: &dyn Fn(&mut Scene)| {
            let mut s = probe_scene(&lights);
            f(&mut s);
            check_scene(&s).unwrap_err()
        };
        let vertex = broken(&|s| s.geometry.triangles[0][2] = 3);
        assert_eq!(vertex, "triangle 0 has a vertex out of range");
        let material = broken(&|s| s.geometry.triangle_materials[0] = 1);
        assert_eq!(material, "triangle 0 has a material out of range");
        let texture = broken(&|s| s.materials[0].emission_texture = Some(1));
        assert_eq!(texture, "material 'probe' has a texture out of range");
        assert!(broken(&|s| s.geometry.uvs.truncate(2)).contains("uvs"));
        let far = broken(&|s| s.geometry.motion[1] = Vec3::new(0.0, f32::NAN, 0.0));
        assert_eq!(far, "vertex 1 is not finite or beyond 1e15");
        let far = broken(&|s| s.geometry.positions[2].x = 2e15);
        assert_eq!(far, "vertex 2 is not finite or beyond 1e15");
        let points = broken(&|s| s.medium.as_mut().unwrap().gather_points = 0);
        assert_eq!(points, "0 gather points per eye ray in the medium");
        assert!(broken(&|s| s.geometry.motion.truncate(2)).contains("motions"));
        assert!(broken(&|s| s.geometry.triangle_materials.clear()).contains("materials"));
        // Values a scene file could not give, each of which a render would trust: a view
        // no camera can be made of (the fuzz target's first finding: a panic), a lens, a
        // shutter, a material, a texel, a map's texel, a [[light]], the sun, the medium.
        let view = "the camera's view, lens or shutter is not one a scene file may give";
        assert_eq!(broken(&|s| s.view.look_at = s.view.position), view);
        assert_eq!(broken(&|s| s.view.fov_y_deg = f32::NAN), view);
        assert_eq!(broken(&|s| s.view.lens.focus_distance = 0.0), view);
        assert_eq!(broken(&|s| s.view.shutter = [1.0, 0.0]), view);
        let kd = broken(&|s| s.materials[0].kd.y = -0.5);
        assert_eq!(kd, "material 'probe' has a value out of its range");
        assert!(broken(&|s| s.textures[0] = Texture::new(1, 1, vec![Vec3::NAN])).contains("texel"));
        assert!(
            broken(&|s| {
                let e = s.environment.as_mut().unwrap();
                e.map = Environment::new(LatLong::new(2, 1, vec![Vec3::ONE, Vec3::NAN]), 1.0, 0.0)
            })
            .contains("map")
        );
        assert!(broken(&|s| s.lights.directional[0].direction = Vec3::ONE).contains("[[light]]"));
        assert!(broken(&|s| s.sun.as_mut().unwrap().intensity.x = f32::NAN).contains("sun"));
        assert!(broken(&|s| s.medium.as_mut().unwrap().sigma_s.z = -1.0).contains("medium"));
        assert!(
            check_film(&Film {
                width: 0,
                height: 2,
                spp: 1
            })
            .is_err()
        );
        assert!(
            check_film(&Film {
                width: 2,
                height: 2,
                spp: 0
            })
            .is_err()
        );
        assert_eq!(
            check_film(&Film {
                width: 2,
                height: 2,
                spp: 1
            }),
            Ok(())
        );

        // Textures and maps whose texels do not fill them are refused as they are decoded.
        let short = postcard::to_allocvec(&(2usize, 2usize, vec![Vec3::ONE; 3])).unwrap();
        assert!(postcard::from_bytes::<Texture>(&short).is_err());
        assert!(postcard::from_bytes::<LatLong>(&short).is_err());
        let full = postcard::to_allocvec(&(2usize, 2usize, vec![Vec3::ONE; 4])).unwrap();
        assert_eq!(
            postcard::from_bytes::<Texture>(&full).unwrap().size(),
            (2, 2)
        );
        assert_eq!(postcard::from_bytes::<LatLong>(&full).unwrap().width(), 2);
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
        // Values: a leaf that is not its light's, a cluster's NaN, a cone wider than the
        // sphere, a box turned inside out; and lights that no scene gives.
        let node = |f: &dyn Fn(&mut crate::lighttree::Node)| {
            let mut t = trees.clone();
            f(&mut t.omni.as_mut().unwrap().nodes[6]);
            check_trees(&lights, &t, 2).unwrap_err()
        };
        assert!(node(&|n| n.intensity.x = f32::NAN).contains("node 6"));
        assert!(node(&|n| n.cone.half_angle = 4.0).contains("out of its range"));
        assert!(node(&|n| std::mem::swap(&mut n.bbox.min, &mut n.bbox.max)).contains("node 6"));
        let mut leaf = trees.clone();
        leaf.omni.as_mut().unwrap().nodes[2].intensity *= 2.0;
        assert!(
            check_trees(&lights, &leaf, 2)
                .unwrap_err()
                .contains("light's leaf")
        );
        let mut dark = lights.clone();
        dark.omni[1].intensity.y = -1.0;
        assert!(check_lights("the lights", &dark).is_err());
        let mut bent = LightSet::default();
        bent.oriented.push(OrientedLight {
            position: Vec3::ZERO,
            normal: Vec3::new(0.0, 2.0, 0.0),
            intensity: Vec3::ONE,
            clamp_distance_squared: 0.0,
        });
        assert!(check_lights("the lights", &bent).is_err());
        assert_eq!(check_lights("the lights", &lights), Ok(()));
    }
}
