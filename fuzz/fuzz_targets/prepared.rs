//! The prepared-scene file of `lightcuts prepare`, damaged past its checksum: a render farm's
//! tiles read it from a shared file system, and a file whose payload decodes must be
//! checked as thoroughly as a scene file is.
//!
//! At start the target prepares a small scene with every kind of light (beside the Cornell
//! box's OBJ and a small map), with this build's layout. An input is a change to that
//! file's payload: its first four bytes (little-endian) say where, the next two how much to
//! cut off the end (or, above 32,767, how many zero bytes to add), the rest is XORed into the
//! payload from there. The header is then written for the changed payload (its length and
//! SHA-256), so that the damage reaches the decoder and every check after it. Opening the
//! file gives an error or a scene, and a scene renders finite pixels. No seeds: the empty
//! input is the file as prepared, and every input is a change to it, whatever the layout.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use lightcuts::render::{
    AsWritten, FORMAT_VERSION, MAGIC, Prepared, PreparedFile, PreparedHeader, write_prepared,
};
use lightcuts::scene::{Fingerprint, Scene};
use lightcuts_fuzz::{render_finite, scratch};
use sha2::{Digest, Sha256};

const SCENE: &str = "[film]\nwidth = 3\nheight = 2\n\n[camera]\nposition = [278.0, 273.0, -800.0]\n\
look_at = [278.0, 273.0, 0.0]\nfov_y_deg = 39.3\n\n[[mesh]]\nobj = \"cornell-box.obj\"\n\n\
[[light]]\ntype = \"point\"\nposition = [278.0, 500.0, 200.0]\nintensity = [1000.0, 1000.0, 1000.0]\n\n\
[area_lights]\nsamples = 32\n\n[environment]\nexr = \"map.exr\"\nlights = 16\n\n\
[indirect]\nvpls = 16\nmax_bounces = 2\n\n[render]\nmethod = \"lightcuts\"\nseed = 3\n";

/// The scene file's path, the prepared file's header and its payload.
struct Valid {
    scene: std::path::PathBuf,
    header: PreparedHeader,
    payload: Vec<u8>,
}

fn valid() -> &'static Valid {
    static VALID: OnceLock<Valid> = OnceLock::new();
    VALID.get_or_init(|| {
        let scene_path = scratch().join("prepared.toml");
        std::fs::write(&scene_path, SCENE).expect("write");
        let scene = Scene::load(&scene_path).expect("the fuzz scene loads");
        let written = AsWritten {
            film: scene.film,
            seed: scene.seed,
        };
        let fingerprint = Fingerprint::of(&scene).expect("its files hash");
        let prepared = Prepared::new(scene, 1).expect("the fuzz scene prepares");
        let path = scratch().join("valid.prep");
        write_prepared(&path, &prepared, &fingerprint, written).expect("write");
        let bytes = std::fs::read(&path).expect("read");
        let header_len = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        let header = postcard::from_bytes(&bytes[20..20 + header_len]).expect("its header");
        Valid {
            scene: scene_path,
            header,
            payload: bytes[20 + header_len..].to_vec(),
        }
    })
}

fuzz_target!(|data: &[u8]| {
    let valid = valid();
    let mut payload = valid.payload.clone();
    let word = |at: usize, n: usize| {
        data.get(at..at + n)
            .map_or(0, |b| b.iter().rev().fold(0u32, |v, &x| v << 8 | x as u32))
    };
    let resize = word(4, 2) as usize;
    if resize > 32_767 {
        payload.resize(payload.len() + (resize - 32_767), 0);
    } else {
        payload.truncate(payload.len().saturating_sub(resize));
    }
    if !payload.is_empty() {
        let at = word(0, 4) as usize % payload.len();
        for (i, &x) in data.iter().skip(6).enumerate() {
            let k = (at + i) % payload.len();
            payload[k] ^= x;
        }
    }
    let header = PreparedHeader {
        payload_bytes: payload.len() as u64,
        payload_sha256: Sha256::digest(&payload).into(),
        ..valid.header.clone()
    };
    let header = postcard::to_allocvec(&header).expect("a header serialises");
    let mut file = Vec::with_capacity(20 + header.len() + payload.len());
    file.extend_from_slice(&MAGIC);
    file.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    file.extend_from_slice(&(header.len() as u64).to_le_bytes());
    file.extend_from_slice(&header);
    file.extend_from_slice(&payload);
    let path = scratch().join("input.prep");
    std::fs::write(&path, &file).expect("write");
    let opened = PreparedFile::open(&path, &valid.scene)
        .and_then(|(scene, opened)| opened.into_prepared(&path, scene, 1));
    match opened {
        Ok(prepared) => render_finite(&prepared),
        // The file as prepared must open, or the target would test nothing.
        Err(e) if data.is_empty() => panic!("the undamaged prepared file is refused: {e}"),
        Err(_) => {}
    }
});
