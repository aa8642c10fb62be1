//! The largest inputs lightcuts accepts, and the memory estimates its refusals quote.
//!
//! Each limit keeps a request that would abort the process (an allocation the machine cannot
//! make, a ray Embree rejects) or render a silently wrong image (an overflowing f32 sum) from
//! starting: bad input is an error that names the value, never a crash. They are documented
//! in `docs/scene-format.md` ("Limits"); the memory figures were measured (peak resident
//! memory on the Cornell box, the dev profile).

/// Largest magnitude of any coordinate or direction component: OBJ vertices, the camera,
/// `[[light]]` positions, normals and directions, `[sun] direction`. Embree only traces rays
/// whose origin and direction components are within 1.844e18 (`FLT_LARGE`; it aborts on
/// others); three orders of magnitude below that leave room for a ray's origin plus its
/// distance, and squared distances (at most 1.2e31 across the scene) stay far inside f32.
pub const MAX_COORDINATE: f32 = 1e15;

/// Largest sum of the scene's emitted radiant intensity, W/sr: emissive triangles' radiance
/// times area, `[[light]]` intensities, and for light at infinity its irradiance (W/m^2).
/// Estimates sum such terms over thousands of lights in f32 (which ends at 3.4e38), so eight
/// orders of magnitude are kept for the sums and the geometric and material factors.
pub const MAX_TOTAL_INTENSITY: f64 = 1e30;

/// Largest product of the total intensity (as above, the lights at a finite distance) and the
/// scene's squared diagonal: the light trees' size metric (Walter et al. 2005, section 4.1) is
/// a cluster's intensity times its squared diagonal, in f32; a hundredfold margin below its
/// end at 3.4e38.
pub const MAX_INTENSITY_TIMES_DIAGONAL_SQUARED: f64 = 1e36;

/// Most pixels of a rendered frame (8192 x 8192).
pub const MAX_FILM_PIXELS: u64 = 1 << 26;

/// Most eye rays per pixel.
pub const MAX_SPP: u32 = 1 << 16;

/// Most `[medium] gather_points` per eye ray: each is a shading point, so this times the eye
/// rays is the work of a pixel; 1,024 resolves a fog far beyond any visible detail.
pub const MAX_MEDIUM_GATHER_POINTS: u32 = 1024;

/// Most point lights of a render, of every source together: `[[light]]`, area-light samples,
/// environment, sun and sky lights, virtual point lights.
pub const MAX_LIGHTS: u64 = 1 << 23;

/// Most diffuse bounces of an instant-radiosity path.
pub const MAX_BOUNCES: u32 = 100;

/// Most pixels of an image read from a file (an EXR map, texture or comparison input, a
/// sparse pixel file's frame): 16384 x 8192.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 27;

/// Memory a render takes per pixel of its frame, bytes: measured 44 (3000 x 3000 against
/// 1000 x 1000: the pixel list, the values, the cut sizes and the output image), rounded up.
pub const BYTES_PER_PIXEL: u64 = 48;

/// Memory a render takes per point light, bytes: measured 813 with lightcuts on 1,000,000
/// area-light samples and 64 representative sets (the most), the light trees and the packed
/// copy of them that the cut reads (`cuts::PackedTrees`) included.
pub const BYTES_PER_LIGHT: u64 = 832;

/// Memory reading an image takes per pixel, bytes: the decoder's four f32 channels and our
/// RGB copy.
pub const BYTES_PER_IMAGE_PIXEL: u64 = 28;

/// `bytes` in words: "3.2 GB". A float, so that products of huge requested sizes need not
/// fit in an integer.
pub fn format_bytes(bytes: f64) -> String {
    for (unit, size) in [("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6)] {
        if bytes >= size {
            return format!("{:.1} {unit}", bytes / size);
        }
    }
    format!("{:.0} kB", (bytes / 1e3).ceil())
}

/// The memory the system could still give this process (`MemAvailable` of /proc/meminfo),
/// bytes; `None` where that cannot be read (then only the fixed limits apply).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// `None` if `bytes` fits in the available memory, else why not, in words.
pub fn exceeds_available_memory(bytes: u64) -> Option<String> {
    let available = available_memory()?;
    (bytes > available).then(|| {
        format!(
            "it would need about {}, more than the {} of memory available",
            format_bytes(bytes as f64),
            format_bytes(available as f64)
        )
    })
}

/// Checks an image size read from a file's header before anything is allocated for it;
/// the error message says what is wrong (the caller names the file).
pub fn check_image_size(width: u64, height: u64) -> Result<(), String> {
    let pixels = width.saturating_mul(height);
    if pixels > MAX_IMAGE_PIXELS {
        return Err(format!(
            "{width} x {height} pixels is more than the {MAX_IMAGE_PIXELS} an image may have \
             (reading it would need about {})",
            format_bytes(width as f64 * height as f64 * BYTES_PER_IMAGE_PIXEL as f64)
        ));
    }
    let bytes = pixels * BYTES_PER_IMAGE_PIXEL;
    match exceeds_available_memory(bytes) {
        Some(why) => Err(format!("{width} x {height} pixels: {why}")),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_sizes_over_the_limit_quote_the_memory() {
        assert!(check_image_size(64, 32).is_ok());
        let e = check_image_size(65536, 32768).unwrap_err();
        // 2^31 pixels at 28 bytes.
        assert!(e.contains("65536 x 32768") && e.contains("60.1 GB"), "{e}");
        let e = check_image_size(u32::MAX as u64, u32::MAX as u64).unwrap_err();
        assert!(
            e.contains("4294967295 x 4294967295") && e.contains("516508.8 PB"),
            "{e}"
        );
    }

    #[test]
    fn bytes_read_as_words() {
        assert_eq!(format_bytes(3.2e9), "3.2 GB");
        assert_eq!(format_bytes(48e6), "48.0 MB");
        assert_eq!(format_bytes(3.6e17), "360.0 PB");
        assert_eq!(format_bytes(1.0), "1 kB");
    }
}
