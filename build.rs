//! Generates the Embree FFI bindings with bindgen from the system header.
//!
//! Embree 4 is preferred (`embree4/rtcore.h`, library `embree4`), then Embree 3
//! (`embree3/rtcore.h`, library `embree3`); `LIGHTCUTS_EMBREE=3` or `=4` chooses when both
//! are installed. `EMBREE_DIR` names an install prefix to search instead of the system ones
//! (`scripts/embree4.sh` makes one); the binaries then find its library through an rpath, so
//! that no `LD_LIBRARY_PATH` is needed. The cfg `embree4` is set when Embree 4 was found, so
//! that the handful of calls whose signatures differ are chosen at compile time (all in
//! `src/embree/`). Bindgen's layout tests check the structs' sizes, alignments and field offsets
//! against the header's (compile-time assertions: a mismatch fails the build).

use std::env;
use std::path::{Path, PathBuf};

/// The Embree major versions we support, best first: (version, header, library).
const CANDIDATES: [(u32, &str, &str); 2] = [
    (4, "embree4/rtcore.h", "embree4"),
    (3, "embree3/rtcore.h", "embree3"),
];

fn main() {
    println!("cargo:rerun-if-env-changed=EMBREE_DIR");
    println!("cargo:rerun-if-env-changed=LIGHTCUTS_EMBREE");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo::rustc-check-cfg=cfg(embree4)");

    let prefixes: Vec<PathBuf> = match env::var_os("EMBREE_DIR") {
        Some(dir) => vec![PathBuf::from(dir)],
        None => vec![PathBuf::from("/usr"), PathBuf::from("/usr/local")],
    };

    // A header appearing (Embree 4 installed beside 3) changes the include directory.
    for p in &prefixes {
        let include = p.join("include");
        if include.is_dir() {
            println!("cargo:rerun-if-changed={}", include.display());
        }
    }
    let wanted = match env::var("LIGHTCUTS_EMBREE").as_deref() {
        Err(_) | Ok("") => None,
        Ok("3") => Some(3),
        Ok("4") => Some(4),
        Ok(other) => {
            eprintln!("error: LIGHTCUTS_EMBREE must be 3 or 4, found '{other}'");
            std::process::exit(1);
        }
    };

    let Some((version, prefix, header, lib)) = find_embree(&prefixes, wanted) else {
        let looked = match wanted {
            Some(v) => format!("embree{v}/rtcore.h, as LIGHTCUTS_EMBREE={v} asks,"),
            None => "embree4/rtcore.h and embree3/rtcore.h".to_string(),
        };
        eprintln!(
            "error: Intel Embree was not found (looked for {looked} under {}). Install it \
             with `apt-get install libembree-dev` (or run scripts/setup-debian.sh; \
             scripts/embree4.sh for Embree 4 on Debian 12), or set EMBREE_DIR to its \
             install prefix.",
            prefixes
                .iter()
                .map(|p| p.join("include").display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        std::process::exit(1);
    };

    if version == 4 {
        println!("cargo:rustc-cfg=embree4");
    }
    for libdir in [
        "lib",
        "lib64",
        "lib/x86_64-linux-gnu",
        "lib/aarch64-linux-gnu",
    ] {
        let dir = prefix.join(libdir);
        if dir.is_dir() {
            println!("cargo:rustc-link-search=native={}", dir.display());
            // A prefix of our choosing is not on the loader's path: record it in every
            // binary (tests and benches included).
            if env::var_os("EMBREE_DIR").is_some() {
                println!("cargo:rustc-link-arg=-Wl,-rpath,{}", dir.display());
            }
        }
    }
    println!("cargo:rustc-link-lib={lib}");
    let header_path = prefix.join("include").join(header);
    println!("cargo:rerun-if-changed={}", header_path.display());

    let bindings = bindgen::Builder::default()
        .header(header_path.to_string_lossy())
        .clang_arg(format!("-I{}", prefix.join("include").display()))
        .allowlist_function("rtc.*")
        .allowlist_type("RTC.*")
        .allowlist_var("RTC.*")
        .derive_default(true)
        .prepend_enum_name(false)
        .layout_tests(true)
        .generate();
    let bindings = match bindings {
        Ok(b) => b,
        Err(e) => {
            eprintln!(
                "error: bindgen could not read {} ({e}); is libclang installed \
                 (`apt-get install libclang-dev`)?",
                header_path.display()
            );
            std::process::exit(1);
        }
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("embree_sys.rs");
    if let Err(e) = bindings.write_to_file(&out) {
        eprintln!("error: cannot write {}: {e}", out.display());
        std::process::exit(1);
    }
}

/// The first supported Embree install found under `prefixes` (of major version `wanted`, if
/// given).
fn find_embree(
    prefixes: &[PathBuf],
    wanted: Option<u32>,
) -> Option<(u32, PathBuf, &'static str, &'static str)> {
    CANDIDATES
        .iter()
        .filter(|&&(version, ..)| wanted.is_none_or(|w| w == version))
        .find_map(|&(version, header, lib)| {
            prefixes
                .iter()
                .find(|p| Path::new(p).join("include").join(header).is_file())
                .map(|p| (version, p.clone(), header, lib))
        })
}
