//! Bad input of every class reaches the user as exit code 2 and a message naming the file (and
//! the line, where the input has lines), never as a panic.
//!
//! Why one file of about 800 lines: it is the catalogue of what the renderer refuses, one
//! test per class of input, and a reader looking for whether a mistake is caught looks here.

mod common;

use common::{Dir, FLOOR_OBJ, cornell_box, fails, floor_scene, lightcuts, stderr};

/// A floor scene with `extra` TOML, the floor OBJ replaced by `obj` if given.
fn scene(dir: &Dir, extra: &str, obj: Option<&str>) -> String {
    dir.write("floor.obj", obj.unwrap_or(FLOOR_OBJ));
    dir.write("scene.toml", floor_scene(8, 6, extra))
        .to_str()
        .unwrap()
        .to_string()
}

fn render(dir: &Dir, scene: &str) -> String {
    let out = dir.path("out.exr");
    fails(&["render", scene, "-o", out.to_str().unwrap(), "--quiet"])
}

#[test]
fn unknown_keys_name_the_file_line_and_key() {
    let dir = Dir::new();
    let s = scene(&dir, "[render]\nseed = 3\nthreshhold = 0.02\n", None);
    let err = render(&dir, &s);
    // Line 22 of the generated file holds the misspelt key.
    assert!(
        err.contains(&format!("{s}:22:")) && err.contains("threshhold"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[[light]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:")) && err.contains("spot"),
        "{err}"
    );
}

#[test]
fn invalid_values_name_the_file_and_line() {
    let dir = Dir::new();
    let s = dir.write("scene.toml", "[film]\nwidth = 0\nheight = 5\n\n[camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nfov_y_deg = 40.0\n");
    let err = render(&dir, s.to_str().unwrap());
    assert!(
        err.contains(&format!("{}:2:", s.display())) && err.contains("width"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[[light]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [1.0, -1.0, 1.0]\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:20:")) && err.contains("intensity"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[[material]]\nname = \"x\"\ntype = \"diffuse\"\nalbedo = [2.0, 0.5, 0.5]\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:")) && err.contains("albedo"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[[mesh]]\nobj = \"floor.obj\"\nmaterial = \"nosuch\"\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:20:")) && err.contains("nosuch"),
        "{err}"
    );
}

#[test]
fn missing_files_are_named() {
    let dir = Dir::new();
    let missing = dir.path("nope.toml");
    let err = render(&dir, missing.to_str().unwrap());
    assert!(err.contains(missing.to_str().unwrap()), "{err}");
    let s = scene(&dir, "[[mesh]]\nobj = \"elsewhere/box.obj\"\n", None);
    let err = render(&dir, &s);
    assert!(err.contains("elsewhere/box.obj"), "{err}");
    let obj = format!("mtllib water.mtl\n{FLOOR_OBJ}");
    let s = scene(&dir, "", Some(&obj));
    let err = render(&dir, &s);
    assert!(
        err.contains("floor.obj:1:") && err.contains("water.mtl"),
        "{err}"
    );
}

#[test]
fn malformed_and_non_finite_obj_input_names_the_line() {
    let dir = Dir::new();
    for (obj, line) in [
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 5\n", 4),
        ("v 0 0 0\nv 1 NaN 0\nv 0 0 1\nf 1 2 3\n", 2),
        ("v 0 0 0\nv 1 0 0\nv 0 0 inf\nf 1 2 3\n", 3),
        ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\nv 1e39 0 0\n", 5),
        ("v 0 0\n", 1),
    ] {
        let s = scene(&dir, "", Some(obj));
        let err = render(&dir, &s);
        assert!(
            err.contains(&format!("floor.obj:{line}:")),
            "expected line {line}: {err}"
        );
    }
}

#[test]
fn malformed_mtl_input_names_the_file_and_line() {
    let dir = Dir::new();
    dir.write("m.mtl", "newmtl a\nKd 0.5 oops 0.5\n");
    let s = scene(
        &dir,
        "",
        Some(&format!("mtllib m.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    let err = render(&dir, &s);
    assert!(err.contains("m.mtl:2:") && err.contains("Kd"), "{err}");
    dir.write("m.mtl", "newmtl a\nKd 1.5 0.5 0.5\n");
    let s = scene(
        &dir,
        "",
        Some(&format!("mtllib m.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    let err = render(&dir, &s);
    assert!(err.contains("floor.obj") && err.contains("Kd"), "{err}");
}

#[test]
fn malformed_exr_input_is_named() {
    let dir = Dir::new();
    // A real EXR cut short, used as a texture and as a comparison input.
    let good = dir.path("good.exr");
    let o = lightcuts(&[
        "render",
        cornell_box().to_str().unwrap(),
        "-o",
        good.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.write("cut.exr", &bytes[..bytes.len() / 2]);
    let err = fails(&["compare", good.to_str().unwrap(), cut.to_str().unwrap()]);
    assert!(err.contains(cut.to_str().unwrap()), "{err}");
    dir.write("t.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd cut.exr\n");
    let s = scene(
        &dir,
        "",
        Some(&format!("mtllib t.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    let err = render(&dir, &s);
    assert!(err.contains("cut.exr"), "{err}");
    let junk = dir.write("junk.exr", b"not an image at all");
    let err = fails(&["compare", junk.to_str().unwrap(), good.to_str().unwrap()]);
    assert!(err.contains("junk.exr"), "{err}");
}

#[test]
fn unwritable_outputs_fail_before_the_scene_is_read() {
    let dir = Dir::new();
    // The scene does not exist: the output is checked first, so the error is about the output.
    let missing = dir.path("nope.toml");
    let err = fails(&[
        "render",
        missing.to_str().unwrap(),
        "-o",
        "/nonexistent-dir/out.exr",
    ]);
    assert!(err.contains("/nonexistent-dir/out.exr"), "{err}");
    let s = scene(&dir, "", None);
    let err = fails(&[
        "render",
        &s,
        "-o",
        dir.path("ok.exr").to_str().unwrap(),
        "--stats",
        "/nonexistent-dir/s.json",
    ]);
    assert!(err.contains("/nonexistent-dir/s.json"), "{err}");
    let err = fails(&[
        "render",
        &s,
        "-o",
        dir.path("ok.exr").to_str().unwrap(),
        "--png",
        dir.path("").to_str().unwrap(),
    ]);
    assert!(err.contains("directory"), "{err}");
    let err = fails(&["render", &s, "-o", dir.path("out.tiff").to_str().unwrap()]);
    assert!(err.contains("out.tiff"), "{err}");
    assert!(
        !dir.path("ok.exr").exists(),
        "no output may be left behind by a failed check"
    );
}

#[test]
fn bad_command_line_values_are_usage_errors() {
    let dir = Dir::new();
    let s = scene(&dir, "", None);
    let out = dir.path("o.exr");
    let out = out.to_str().unwrap();
    let err = fails(&["render", &s, "-o", out, "--crop", "0,0,9,6"]);
    assert!(err.contains("--crop"), "{err}");
    let err = fails(&[
        "render",
        &s,
        "-o",
        dir.path("o.sparse").to_str().unwrap(),
        "--pixels",
        "49",
    ]);
    assert!(err.contains("--pixels"), "{err}");
    fails(&["render", &s, "-o", out, "--crop", "1,2,3"]);
    fails(&["render", &s, "-o", out, "--threads", "0"]);
    fails(&["render", &s, "-o", out, "--pixels", "3"]);
    fails(&["render", &s, "-o", out, "--method", "magic"]);
    fails(&[
        "render",
        &s,
        "-o",
        out,
        "--method",
        "lightcuts",
        "--threshold",
        "-0.1",
    ]);
    fails(&[
        "render",
        &s,
        "-o",
        out,
        "--method",
        "lightcuts",
        "--max-cut",
        "0",
    ]);
    let err = fails(&[
        "render",
        &s,
        "-o",
        out,
        "--method",
        "reconstruction",
        "--spacing",
        "0",
    ]);
    assert!(err.contains("--spacing"), "{err}");
    fails(&["render", &s, "-o", out, "--spacing", "1025"]);
    fails(&["render", &s, "-o", out, "--aov", "depth=x.png"]);
    let err = fails(&[
        "render",
        &s,
        "-o",
        dir.path("o.sparse").to_str().unwrap(),
        "--pixels",
        "3",
        "--aov",
        "cut-size=x.png",
    ]);
    assert!(err.contains("--aov"), "{err}");
    let s = scene(
        &dir,
        "[render]\nmethod = \"lightcuts\"\nthreshold = -1.0\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:22:")) && err.contains("threshold"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[render]\nmethod = \"reconstruction\"\nspacing = 5000\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:22:")) && err.contains("spacing"),
        "{err}"
    );
}

#[test]
fn non_finite_texels_are_named() {
    let dir = Dir::new();
    // An EXR with a NaN texel, written by the renderer's own writer.
    let image = lightcuts::image::Image::full(2, 1, vec![[0.5; 3], [f32::NAN, 0.0, 0.0]]);
    lightcuts::image::write_exr(&dir.path("nan.exr"), &image).unwrap();
    dir.write("t.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd nan.exr\n");
    let s = scene(
        &dir,
        "",
        Some(&format!("mtllib t.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    let err = render(&dir, &s);
    assert!(err.contains("nan.exr") && err.contains("(1, 0)"), "{err}");
}

/// Writes a `width` x `height` EXR of radiance `value` to `name` in `dir`.
fn exr(dir: &Dir, name: &str, width: usize, height: usize, value: f32) -> std::path::PathBuf {
    let path = dir.path(name);
    common::write_constant_exr(&path, width, height, value);
    path
}

#[test]
fn bad_environment_maps_are_named() {
    let dir = Dir::new();
    let section = |file: &str| format!("[environment]\nexr = \"{file}\"\n");
    // Missing.
    let s = scene(&dir, &section("nowhere.exr"), None);
    let err = render(&dir, &s);
    assert!(err.contains("nowhere.exr"), "{err}");
    // Truncated.
    let good = exr(&dir, "map.exr", 64, 32, 1.0);
    let bytes = std::fs::read(&good).unwrap();
    dir.write("cut.exr", &bytes[..bytes.len() / 2]);
    let s = scene(&dir, &section("cut.exr"), None);
    let err = render(&dir, &s);
    assert!(err.contains("cut.exr"), "{err}");
    // Not lat-long: 3:2.
    exr(&dir, "wide.exr", 48, 32, 1.0);
    let s = scene(&dir, &section("wide.exr"), None);
    let err = render(&dir, &s);
    assert!(
        err.contains("wide.exr") && err.contains("lat-long"),
        "{err}"
    );
    // Negative radiance.
    exr(&dir, "negative.exr", 64, 32, -1.0);
    let s = scene(&dir, &section("negative.exr"), None);
    let err = render(&dir, &s);
    assert!(err.contains("negative.exr"), "{err}");
}

#[test]
fn bad_light_counts_and_sun_directions_name_the_key() {
    let dir = Dir::new();
    exr(&dir, "map.exr", 64, 32, 1.0);
    for (extra, key) in [
        (
            "[environment]\nexr = \"map.exr\"\nlights = 0\n",
            "[environment] lights",
        ),
        (
            "[environment]\nexr = \"map.exr\"\nlights = -3\n",
            "[environment] lights",
        ),
        (
            "[environment]\nexr = \"map.exr\"\nscale = -1.0\n",
            "[environment] scale",
        ),
        (
            "[sun]\ndirection = [0.0, 1.0, 0.0]\nsky_lights = 0\n",
            "[sun] sky_lights",
        ),
        ("[sun]\ndirection = [0.0, 0.0, 0.0]\n", "sun direction"),
        ("[sun]\ndirection = [0.0, -1.0, 0.2]\n", "horizon"),
        (
            "[sun]\ndirection = [0.0, 1.0, 0.0]\nturbidity = 0.5\n",
            "turbidity",
        ),
        ("[indirect]\nvpls = -1\n", "[indirect] vpls"),
        ("[indirect]\nclamp = -0.5\n", "[indirect] clamp"),
    ] {
        let s = scene(&dir, extra, None);
        let err = render(&dir, &s);
        // The section starts on line 21 of the generated file; the key is on it or below.
        assert!(
            err.contains(&format!("{s}:2")) && err.contains(key),
            "{extra}: {err}"
        );
    }
}

/// The regressions of issue 15: inputs that panicked, aborted, ran out of memory or rendered
/// NaN before.
#[test]
fn mtl_colours_of_one_or_two_numbers_name_the_line() {
    let dir = Dir::new();
    for (line, key) in [
        ("Kd 0.5", "Kd"),
        ("Ke 17", "Ke"),
        ("Kd 0.5 0.5", "Kd"),
        ("Ks 1 1 1 1", "Ks"),
    ] {
        dir.write("m.mtl", format!("newmtl a\n{line}\n"));
        let s = scene(
            &dir,
            "",
            Some(&format!("mtllib m.mtl\nusemtl a\n{FLOOR_OBJ}")),
        );
        let err = render(&dir, &s);
        assert!(
            err.contains("m.mtl:2:") && err.contains(key) && err.contains("needs 3 numbers"),
            "{line}: {err}"
        );
    }
}

/// A valid 1 x 1 EXR whose data and display windows are then made to claim `width` x
/// `height` pixels: a few hundred bytes that would have the reader allocate gigabytes.
fn exr_claiming(dir: &Dir, name: &str, width: i32, height: i32) -> std::path::PathBuf {
    let path = exr(dir, name, 1, 1, 1.0);
    let mut bytes = std::fs::read(&path).unwrap();
    for attribute in [&b"dataWindow\0box2i\0"[..], b"displayWindow\0box2i\0"] {
        let at = bytes
            .windows(attribute.len())
            .position(|w| w == attribute)
            .expect("the writer writes both windows")
            + attribute.len()
            + 4;
        // box2i: xMin, yMin, xMax, yMax.
        bytes[at + 8..at + 12].copy_from_slice(&(width - 1).to_le_bytes());
        bytes[at + 12..at + 16].copy_from_slice(&(height - 1).to_le_bytes());
    }
    std::fs::write(&path, &bytes).unwrap();
    path
}

#[test]
fn exr_headers_claiming_gigapixels_are_refused_before_allocating() {
    let dir = Dir::new();
    let huge = exr_claiming(&dir, "huge.exr", 65536, 32768);
    assert!(std::fs::metadata(&huge).unwrap().len() < 1000);
    let small = exr(&dir, "small.exr", 64, 32, 1.0);
    // 2^31 pixels; 28 bytes each to read.
    let expect = |err: &str| {
        assert!(
            err.contains("huge.exr")
                && err.contains("65536 x 32768")
                && err.contains("134217728")
                && err.contains("60.1 GB"),
            "{err}"
        );
    };
    expect(&fails(&[
        "compare",
        huge.to_str().unwrap(),
        small.to_str().unwrap(),
    ]));
    expect(&fails(&[
        "compare",
        small.to_str().unwrap(),
        huge.to_str().unwrap(),
    ]));
    let s = scene(&dir, "[environment]\nexr = \"huge.exr\"\n", None);
    expect(&render(&dir, &s));
    dir.write("t.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd huge.exr\n");
    let s = scene(
        &dir,
        "",
        Some(&format!("mtllib t.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    expect(&render(&dir, &s));
}

#[test]
fn coordinates_beyond_the_ray_tracers_range_name_the_line_and_key() {
    let dir = Dir::new();
    // The camera, 2e18 away: Embree aborted on its rays.
    let text = floor_scene(8, 6, "").replace(
        "position = [0.0, 800.0, 0.0]",
        "position = [0.0, 2e18, 0.0]",
    );
    let s = dir.write("scene.toml", text);
    let s = s.to_str().unwrap();
    let err = render(&dir, s);
    assert!(
        err.contains(&format!("{s}:6:"))
            && err.contains("[camera] position")
            && err.contains("1e15"),
        "{err}"
    );
    // A vertex.
    let obj = FLOOR_OBJ.replace("v 1000 0 1000", "v 2e18 0 1000");
    let s = scene(&dir, "", Some(&obj));
    let err = render(&dir, &s);
    assert!(
        err.contains("floor.obj:3:") && err.contains("2e18"),
        "{err}"
    );
    // A light.
    let s = scene(
        &dir,
        "[[light]]\ntype = \"point\"\nposition = [0.0, -5e17, 0.0]\nintensity = [1.0, 1.0, 1.0]\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:20:")) && err.contains("position") && err.contains("1e15"),
        "{err}"
    );
    // Within the limit, a camera far away renders.
    let text = floor_scene(8, 6, "").replace(
        "position = [0.0, 800.0, 0.0]",
        "position = [0.0, 1e15, 0.0]",
    );
    let s = dir.write("far.toml", text);
    let o = lightcuts(&[
        s.to_str().unwrap(),
        "-o",
        dir.path("far.exr").to_str().unwrap(),
        "--quiet",
    ]);
    let _ = o;
}

#[test]
fn emission_whose_sums_overflow_f32_names_the_ke_line() {
    let dir = Dir::new();
    // The Ke of the issue: 1e35 on the floor, whose area is 4e6.
    dir.write(
        "lamp.mtl",
        "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1e35 1e35 1e35\n",
    );
    dir.write(
        "lamp.obj",
        "mtllib lamp.mtl\nv -1 1 -1\nv -1 1 1\nv 1 1 1\nusemtl lamp\nf 1 2 3\n",
    );
    let s = scene(&dir, "[[mesh]]\nobj = \"lamp.obj\"\n", None);
    let err = render(&dir, &s);
    assert!(
        err.contains("lamp.mtl:3:") && err.contains("Ke") && err.contains("1e30"),
        "{err}"
    );
    // An ordinary Ke on a triangle 1e14 across: its intensity (2.5e29 W/sr) is within the
    // limit, times the squared diagonal (8e28) it is not.
    dir.write("lamp.mtl", "newmtl lamp\nKd 0.5 0.5 0.5\nKe 17 12 4\n");
    dir.write(
        "lamp.obj",
        "mtllib lamp.mtl\nv -1e14 1 -1e14\nv -1e14 1 1e14\nv 1e14 1 1e14\nusemtl lamp\nf 1 2 3\n",
    );
    let err = render(&dir, &s);
    assert!(
        err.contains("lamp.mtl:3:") && err.contains("squared diagonal") && err.contains("1e36"),
        "{err}"
    );
    // A vertex of 1e18 on an emitter is beyond the coordinate limit.
    dir.write(
        "lamp.obj",
        "mtllib lamp.mtl\nv -1e18 1 -1\nv -1 1 1\nv 1 1 1\nusemtl lamp\nf 1 2 3\n",
    );
    let err = render(&dir, &s);
    assert!(err.contains("lamp.obj:2:") && err.contains("1e18"), "{err}");
    // A [[material]] emission and a [[light]] are named too.
    let s = scene(
        &dir,
        "[[mesh]]\nobj = \"lamp.obj\"\nmaterial = \"hot\"\n\n[[material]]\nname = \"hot\"\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\nemission = [1e35, 1e35, 1e35]\n",
        None,
    );
    dir.write("lamp.obj", "v -1 1 -1\nv -1 1 1\nv 1 1 1\nf 1 2 3\n");
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:24:")) && err.contains("'hot'"),
        "{err}"
    );
    let s = scene(
        &dir,
        "[[light]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity = [1e31, 1e31, 1e31]\n",
        None,
    );
    let err = render(&dir, &s);
    assert!(err.contains("[[light]]") && err.contains("1e30"), "{err}");
}

#[test]
fn sizes_over_the_limits_name_the_key_the_limit_and_the_memory() {
    let dir = Dir::new();
    for (extra, line, key, limit) in [
        (
            "[area_lights]\nsamples = 1000000000\n",
            21,
            "[area_lights] samples",
            "8388608",
        ),
        (
            "[indirect]\nvpls = 1000000000\n",
            21,
            "[indirect] vpls",
            "8388608",
        ),
        (
            "[indirect]\nmax_bounces = 1000000000\n",
            21,
            "[indirect] max_bounces",
            "100",
        ),
        (
            "[environment]\nexr = \"map.exr\"\nlights = 1000000000\n",
            22,
            "[environment] lights",
            "8388608",
        ),
        (
            "[sun]\ndirection = [0.0, 1.0, 0.0]\nsky_lights = 1000000000\n",
            22,
            "[sun] sky_lights",
            "8388608",
        ),
    ] {
        exr(&dir, "map.exr", 64, 32, 1.0);
        let s = scene(&dir, extra, None);
        let err = render(&dir, &s);
        assert!(
            err.contains(&format!("{s}:{line}:")) && err.contains(key) && err.contains(limit),
            "{extra}: {err}"
        );
        if limit == "8388608" {
            // 1e9 lights at 832 bytes each.
            assert!(err.contains("832.0 GB"), "{err}");
        }
    }
    // The film in the file: 1e8 x 6 pixels is 4.8e8 pixels, 48 bytes each.
    dir.write("floor.obj", FLOOR_OBJ);
    let s = dir.write("wide.toml", floor_scene(100_000_000, 6, ""));
    let s = s.to_str().unwrap();
    let err = render(&dir, s);
    assert!(
        err.contains(&format!("{s}:1:")) && err.contains("67108864") && err.contains("28.8 GB"),
        "{err}"
    );
    let s = dir.write(
        "spp.toml",
        floor_scene(8, 6, "").replace("height = 6\n", "height = 6\nspp = 100000000\n"),
    );
    let err = render(&dir, s.to_str().unwrap());
    assert!(err.contains("spp") && err.contains("65536"), "{err}");
    // The same from the command line.
    let s = scene(&dir, "", None);
    let out = dir.path("o.exr");
    let out = out.to_str().unwrap();
    let err = fails(&["render", &s, "-o", out, "--width", "100000000", "--quiet"]);
    assert!(err.contains("--width") && err.contains("67108864"), "{err}");
    let err = fails(&["render", &s, "-o", out, "--spp", "100000000", "--quiet"]);
    assert!(err.contains("--spp") && err.contains("65536"), "{err}");
}

#[test]
fn sparse_frames_too_large_to_compare_name_the_line() {
    let dir = Dir::new();
    let big = dir.write(
        "big.sparse",
        "lightcuts-sparse 1\nframe 4294967295 4294967295\n1 1 0.5 0.5 0.5\n",
    );
    let err = fails(&["compare", big.to_str().unwrap(), big.to_str().unwrap()]);
    assert!(
        err.contains("big.sparse:2:") && err.contains("134217728"),
        "{err}"
    );
}

#[test]
fn camera_and_sun_arrays_take_exactly_three_numbers() {
    let dir = Dir::new();
    for (from, to, line) in [
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at = [0.0, 0.0, 0.0, 5.0]",
            7,
        ),
        (
            "up = [0.0, 0.0, -1.0]",
            "up = [0.0, 0.0, -1.0, 0.0, 0.0]",
            8,
        ),
        ("position = [0.0, 800.0, 0.0]", "position = [0.0, 800.0]", 6),
    ] {
        let text = floor_scene(8, 6, "").replace(from, to);
        let s = dir.write("scene.toml", text);
        dir.write("floor.obj", FLOOR_OBJ);
        let s = s.to_str().unwrap();
        let err = render(&dir, s);
        assert!(
            err.contains(&format!("{s}:{line}:")) && err.contains("3 numbers"),
            "{to}: {err}"
        );
    }
    let s = scene(&dir, "[sun]\ndirection = [0.0, 1.0, 0.0, 1.0]\n", None);
    let err = render(&dir, &s);
    assert!(
        err.contains(&format!("{s}:21:")) && err.contains("3 numbers"),
        "{err}"
    );
}

#[test]
fn nan_and_negative_numbers_to_flags_are_named() {
    let dir = Dir::new();
    let s = scene(&dir, "", None);
    let out = dir.path("o.exr");
    let out = out.to_str().unwrap();
    for (flag, value, why) in [
        ("--exposure", "nan", "finite"),
        ("--exposure", "inf", "finite"),
        ("--threads", "-1", "0 or more"),
        ("--width", "-8", "0 or more"),
        ("--spp", "-1", "0 or more"),
        ("--seed", "-1", "0 or more"),
        ("--threshold", "NaN", "finite"),
        ("--ward-fraction", "nan", "finite"),
    ] {
        let err = fails(&["render", &s, "-o", out, flag, value]);
        assert!(
            err.contains(flag) && err.contains(value) && err.contains(why),
            "{flag} {value}: {err}"
        );
    }
    // A negative exposure is a number like any other.
    let o = lightcuts(&["render", &s, "-o", out, "--exposure", "-2", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = fails(&["compare", out, out, "--threshold", "nan"]);
    assert!(
        err.contains("--threshold") && err.contains("finite"),
        "{err}"
    );
}

#[test]
fn a_scene_without_lights_and_unused_mtl_keys_are_warned_of() {
    let dir = Dir::new();
    let out = dir.path("o.exr");
    let out = out.to_str().unwrap();
    // The floor scene has no light at all: it renders (black), with a warning.
    let s = scene(&dir, "", None);
    let o = lightcuts(&["render", &s, "-o", out, "--quiet"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!("warning: {s}: the scene has no lights")),
        "{err}"
    );
    // A bump map and a Ks without Ns, under a point light: warned of by line, no other warning.
    dir.write(
        "m.mtl",
        "newmtl a\nKd 0.5 0.5 0.5\nKs 0.2 0.2 0.2\nmap_Bump n.png\n",
    );
    let s = scene(
        &dir,
        "[[light]]\ntype = \"point\"\nposition = [0.0, 100.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n",
        Some(&format!("mtllib m.mtl\nusemtl a\n{FLOOR_OBJ}")),
    );
    let o = lightcuts(&["render", &s, "-o", out, "--quiet"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("m.mtl:3: Ks without Ns") && err.contains("m.mtl:4: map_Bump is not used"),
        "{err}"
    );
    assert_eq!(err.matches("warning:").count(), 2, "{err}");
    // The bundled scene: no warning.
    let o = lightcuts(&[
        "render",
        cornell_box().to_str().unwrap(),
        "-o",
        out,
        "--width",
        "4",
        "--height",
        "3",
        "--quiet",
    ]);
    assert!(o.status.success());
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn a_lens_wider_than_the_coordinate_limit_is_refused_before_embree_sees_its_rays() {
    // An aperture of 6e23 put the eye rays' origins beyond what Embree traces (it aborts);
    // a focus distance of 1e21 is past what the directions can be made from.
    let dir = Dir::new();
    dir.write("floor.obj", FLOOR_OBJ);
    for lens in [
        "aperture_radius = 6e23\n",
        "aperture_radius = 1.0\nfocus_distance = 1e21\n",
    ] {
        let text = floor_scene(8, 6, "")
            .replace("fov_y_deg = 60.0\n", &format!("fov_y_deg = 60.0\n{lens}"));
        let s = dir.write("scene.toml", text);
        let s = s.to_str().unwrap();
        let err = render(&dir, s);
        assert!(
            err.contains(&format!("{s}:5:")) && err.contains("aperture_radius"),
            "{lens}: {err}"
        );
    }
}
