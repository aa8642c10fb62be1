//! OBJ + MTL meshes through tobj, after a line-by-line check of our own so that a malformed or
//! non-finite vertex, a face out of range or a missing MTL file is reported with its line
//! (tobj's errors name no line).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use crate::error::{Error, Result};
use crate::limits::MAX_COORDINATE;

/// Triangles of one OBJ file, with one vertex array shared by all its objects.
#[derive(Debug)]
pub struct ObjMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Texture coordinates, one per position ((0, 0) where the file has none).
    pub uvs: Vec<Vec2>,
    /// Counter-clockwise triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Each triangle's index into `materials`, if it has a material.
    pub triangle_materials: Vec<Option<usize>>,
    /// The MTL materials the file refers to.
    pub materials: Vec<tobj::Material>,
    /// Directory that texture paths of the MTL file are relative to.
    pub mtl_dir: PathBuf,
    /// The MTL files read, in `mtllib` order.
    pub mtl_files: Vec<PathBuf>,
    /// For each material with a `Ke` line: the MTL file and the line, for errors about its
    /// emission found later.
    pub ke_lines: HashMap<String, (PathBuf, usize)>,
    /// What the MTL files ask for that lightcuts does not render, each naming its file and
    /// line, for the user to see.
    pub warnings: Vec<String>,
}

/// Reads `path` as OBJ (quads and polygons are triangulated).
pub fn load_obj(path: &Path) -> Result<ObjMesh> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("cannot read OBJ file: {e}")))?;
    let mtllibs = check_obj_text(path, &text)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut ke_lines = HashMap::new();
    let mut warnings = Vec::new();
    let mut mtl_files = Vec::new();
    for (line, name) in &mtllibs {
        let mtl = dir.join(name);
        mtl_files.push(mtl.clone());
        let mtl_text = std::fs::read_to_string(&mtl).map_err(|e| {
            Error::at_line(
                path,
                *line,
                format!("mtllib {name}: cannot read {}: {e}", mtl.display()),
            )
        })?;
        for (material, line) in check_mtl_text(&mtl, &mtl_text)? {
            ke_lines.insert(material, (mtl.clone(), line));
        }
        warnings.extend(mtl_warnings(&mtl, &mtl_text));
    }
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) = tobj::load_obj(path, &options)
        .map_err(|e| Error::file(path, format!("malformed OBJ: {e}")))?;
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            let (line, name) = mtllibs.first().cloned().unwrap_or((0, String::new()));
            return Err(Error::at_line(
                path,
                line.max(1),
                format!("mtllib {name}: {e}"),
            ));
        }
    };
    let mut mesh = ObjMesh {
        positions: Vec::new(),
        uvs: Vec::new(),
        triangles: Vec::new(),
        triangle_materials: Vec::new(),
        materials,
        mtl_dir: dir,
        mtl_files,
        ke_lines,
        warnings,
    };
    for model in &models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        let n = m.positions.len() / 3;
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if m.texcoords.len() / 2 == n {
            mesh.uvs
                .extend(m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], t[1])));
        } else {
            mesh.uvs.extend(std::iter::repeat_n(Vec2::ZERO, n));
        }
        if let Some(id) = m.material_id
            && id >= mesh.materials.len()
        {
            return Err(Error::file(
                path,
                format!(
                    "object {} uses material {id}, which its MTL file does not define",
                    model.name
                ),
            ));
        }
        for t in m.indices.chunks_exact(3) {
            mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
            mesh.triangle_materials.push(m.material_id);
        }
    }
    Ok(mesh)
}

/// Bytes of OBJ text per parallel task of the check.
const CHECK_CHUNK_BYTES: usize = 1 << 20;

/// Checks every vertex, texture coordinate, normal and face line; returns the `mtllib` lines.
fn check_obj_text(path: &Path, text: &str) -> Result<Vec<(usize, String)>> {
    check_obj_chunks(path, text, CHECK_CHUNK_BYTES)
}

/// What the lines before a point of an OBJ file hold: lines, and vertices, texture
/// coordinates and normals defined.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    lines: usize,
    v: i64,
    vt: i64,
    vn: i64,
}

/// [`check_obj_text`] in pieces of about `chunk_bytes` (whole lines) in parallel. A line's
/// check depends on what came before it only through the counts of vertices, texture
/// coordinates and normals its faces may refer to (and its number): a first pass counts
/// them per piece, a second checks each piece from the counts before it, and the first
/// piece with an error gives it, so that the error is the one a check line by line from the
/// top would stop at.
fn check_obj_chunks(path: &Path, text: &str, chunk_bytes: usize) -> Result<Vec<(usize, String)>> {
    use rayon::prelude::*;
    let mut pieces = Vec::new();
    let mut rest = text;
    while !rest.is_empty() {
        let cut = match rest
            .get(chunk_bytes.min(rest.len())..)
            .and_then(|t| t.find('\n'))
        {
            Some(i) => chunk_bytes + i + 1,
            None if rest.len() <= chunk_bytes => rest.len(),
            // A cut inside a UTF-8 character: to the next newline from the start instead.
            None => rest.find('\n').map_or(rest.len(), |i| i + 1),
        };
        let (piece, tail) = rest.split_at(cut.min(rest.len()));
        pieces.push(piece);
        rest = tail;
    }
    let counts: Vec<Counts> = pieces.par_iter().map(|p| count_lines(p)).collect();
    let starts = counts.iter().scan(Counts::default(), |at, c| {
        let start = *at;
        *at = Counts {
            lines: at.lines + c.lines,
            v: at.v + c.v,
            vt: at.vt + c.vt,
            vn: at.vn + c.vn,
        };
        Some(start)
    });
    let starts: Vec<Counts> = starts.collect();
    let checked: Vec<Result<Vec<(usize, String)>>> = pieces
        .par_iter()
        .zip(starts)
        .map(|(piece, start)| check_lines(path, piece, start))
        .collect();
    let mut mtllibs = Vec::new();
    for piece in checked {
        mtllibs.extend(piece?);
    }
    Ok(mtllibs)
}

/// The statement of an OBJ line: its first word, comments removed, and the rest.
fn statement(raw: &str) -> (Option<&str>, std::str::SplitWhitespace<'_>, &str) {
    let content = raw.find('#').map_or(raw, |hash| &raw[..hash]);
    let mut words = content.split_whitespace();
    (words.next(), words, content)
}

/// The lines of `text` and the vertices, texture coordinates and normals they define.
fn count_lines(text: &str) -> Counts {
    let mut counts = Counts::default();
    for raw in text.lines() {
        counts.lines += 1;
        match statement(raw).0 {
            Some("v") => counts.v += 1,
            Some("vt") => counts.vt += 1,
            Some("vn") => counts.vn += 1,
            _ => {}
        }
    }
    counts
}

/// The check of the lines of `text`, which follow what `start` counts. Allocation-free on
/// lines that pass: with a vector of each line's words, Grand Central's 42 MB OBJ took a
/// median 1.32 s to load instead of 1.16 s (docs/benchmarks.md, issue 14, "The OBJ's check").
fn check_lines(path: &Path, text: &str, start: Counts) -> Result<Vec<(usize, String)>> {
    let mut mtllibs = Vec::new();
    let (mut nv, mut nvt, mut nvn) = (start.v, start.vt, start.vn);
    for (i, raw) in text.lines().enumerate() {
        let line = start.lines + i + 1;
        let (key, words, content) = statement(raw);
        let Some(key) = key else { continue };
        // The count first, then each number: a line of too few or too many is reported as
        // such, whatever its words.
        let numbers = |what: &str, min: usize, max: usize, limit: f32| -> Result<()> {
            let count = words.clone().count();
            if count < min || count > max {
                return Err(Error::at_line(
                    path,
                    line,
                    format!("{what} needs {min} to {max} numbers, found {count}"),
                ));
            }
            for v in words.clone() {
                let x: f32 = v.parse().map_err(|_| {
                    Error::at_line(path, line, format!("{what}: '{v}' is not a number"))
                })?;
                if !x.is_finite() {
                    return Err(Error::at_line(
                        path,
                        line,
                        format!("{what}: '{v}' is not finite (NaN or infinite)"),
                    ));
                }
                if x.abs() > limit {
                    return Err(Error::at_line(
                        path,
                        line,
                        format!(
                            "{what}: '{v}' is beyond +-{limit:e}, the largest coordinate \
                             lightcuts takes (the ray tracer's range, with a margin)"
                        ),
                    ));
                }
            }
            Ok(())
        };
        match key {
            "v" => {
                numbers("vertex", 3, 7, MAX_COORDINATE)?;
                nv += 1;
            }
            "vt" => {
                numbers("texture coordinate", 1, 3, f32::MAX)?;
                nvt += 1;
            }
            "vn" => {
                numbers("normal", 3, 3, f32::MAX)?;
                nvn += 1;
            }
            "f" => {
                let count = words.clone().count();
                if count < 3 {
                    return Err(Error::at_line(
                        path,
                        line,
                        format!("face needs at least 3 vertices, found {count}"),
                    ));
                }
                for corner in words {
                    for (slot, (part, (count, what))) in corner
                        .split('/')
                        .zip([(nv, "vertex"), (nvt, "texture coordinate"), (nvn, "normal")])
                        .enumerate()
                    {
                        if part.is_empty() && slot > 0 {
                            continue;
                        }
                        let k: i64 = part.parse().map_err(|_| {
                            Error::at_line(
                                path,
                                line,
                                format!("face: '{corner}' is not a vertex reference"),
                            )
                        })?;
                        let resolved = if k < 0 { count + 1 + k } else { k };
                        if resolved < 1 || resolved > count {
                            return Err(Error::at_line(
                                path,
                                line,
                                format!(
                                    "face refers to {what} {k}, but only {count} are defined before this line"
                                ),
                            ));
                        }
                    }
                }
            }
            "mtllib" => {
                let name = content.trim_start()[6..].trim().to_string();
                mtllibs.push((line, name));
            }
            _ => {}
        }
    }
    Ok(mtllibs)
}

/// Checks the numeric statements of an MTL file (colours and scalars) line by line, before
/// tobj reads it: tobj panics on a colour of fewer than three numbers and silently ignores
/// numbers past the third. Returns each material's `Ke` line.
fn check_mtl_text(path: &Path, text: &str) -> Result<Vec<(String, usize)>> {
    let mut ke_lines = Vec::new();
    let mut material = String::new();
    for (i, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let key = words.next().unwrap_or("");
        match key {
            // tobj's reading of the name: the rest of the line, trimmed.
            "newmtl" => material = raw.trim().get(6..).unwrap_or("").trim().to_string(),
            "Ke" => ke_lines.push((material.clone(), i + 1)),
            _ => {}
        }
        let (min, max) = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => (3, 3),
            "Tf" => (1, 3),
            "Ns" | "Ni" | "d" | "Tr" => (1, 1),
            _ => continue,
        };
        let values: Vec<&str> = words.collect();
        let bad = |why: String| Error::at_line(path, i + 1, format!("{key}: {why}"));
        if values.len() < min || values.len() > max {
            return Err(bad(if min == max {
                format!("needs {min} numbers (r g b), found {}", values.len())
            } else {
                format!("needs {min} to {max} numbers, found {}", values.len())
            }));
        }
        for v in values {
            let x: f32 = v
                .parse()
                .map_err(|_| bad(format!("'{v}' is not a number")))?;
            if !x.is_finite() {
                return Err(bad(format!("'{v}' is not finite")));
            }
        }
    }
    Ok(ke_lines)
}

/// The keys of an MTL file that lightcuts reads or that have no effect without what it leaves
/// out (`Ka`: no ambient term; `Ni`: no refraction); any other key is reported as unused.
const MTL_KEYS_READ: [&str; 8] = ["newmtl", "Kd", "Ks", "Ns", "Ke", "map_Kd", "map_Ke", "Ka"];

/// Warnings for what an already checked MTL file asks for that lightcuts does not render:
/// unused keys (`map_Bump`, `map_Ks`, PBR extensions...), transparency, illumination models
/// with reflection or refraction, and `Ks` without `Ns` (exponent 1, a very broad lobe). One
/// per kind, at its first line, with the count of the others.
fn mtl_warnings(path: &Path, text: &str) -> Vec<String> {
    let mut found: Vec<(String, usize, usize)> = Vec::new();
    let mut note = |line: usize, message: String| match found.iter_mut().find(|f| f.0 == message) {
        Some(f) => f.2 += 1,
        None => found.push((message, line, 0)),
    };
    // The current material's non-zero `Ks` line and whether it has `Ns`.
    let mut ks: Option<usize> = None;
    let mut ns = false;
    let ks_without_ns = "Ks without Ns: the Phong exponent is 1 (a very broad lobe)";
    let lines: Vec<&str> = text.lines().collect();
    for (i, raw) in lines.iter().chain(std::iter::once(&"newmtl")).enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let Some(key) = words.next() else { continue };
        let value = |w: Option<&str>| w.and_then(|v| v.parse::<f32>().ok());
        match key {
            "newmtl" => {
                if let (Some(at), false) = (ks, ns) {
                    note(at, ks_without_ns.into());
                }
                (ks, ns) = (None, false);
            }
            "Ks" if words.any(|w| value(Some(w)).is_some_and(|x| x > 0.0)) => ks = Some(line),
            "Ns" => ns = true,
            "Ni" => {}
            "d" if value(words.next()).is_some_and(|d| d < 1.0) => note(
                line,
                "d below 1: transparency is not rendered (surfaces are opaque)".into(),
            ),
            "Tr" if value(words.next()).is_some_and(|t| t > 0.0) => note(
                line,
                "Tr above 0: transparency is not rendered (surfaces are opaque)".into(),
            ),
            "illum" => {
                if value(words.next()).is_some_and(|m| m > 2.0) {
                    note(
                        line,
                        "illum above 2: reflection and refraction are not rendered".into(),
                    )
                }
            }
            "d" | "Tr" => {}
            k if MTL_KEYS_READ.contains(&k) => {}
            k => note(
                line,
                format!("{k} is not used (lightcuts reads Kd, Ks with Ns, Ke, map_Kd and map_Ke)"),
            ),
        }
    }
    found.sort_by_key(|f| f.1);
    found
        .into_iter()
        .map(|(message, line, more)| {
            let also = match more {
                0 => String::new(),
                1 => " (and on 1 more line)".into(),
                n => format!(" (and on {n} more lines)"),
            };
            format!("{}:{line}: {message}{also}", path.display())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<Vec<(usize, String)>> {
        check_obj_text(Path::new("t.obj"), text)
    }

    fn line_of(e: Error) -> Option<usize> {
        match e {
            Error::Input { line, .. } => line,
            _ => None,
        }
    }

    #[test]
    fn reports_the_line_of_bad_vertices_and_faces() {
        assert_eq!(line_of(check("v 0 0 0\nv 1 nan 0\n").unwrap_err()), Some(2));
        assert_eq!(
            line_of(check("v 0 0 0\n\nv 1 inf 0\n").unwrap_err()),
            Some(3)
        );
        assert_eq!(line_of(check("v 0 0 0\nv 1 x 0\n").unwrap_err()), Some(2));
        assert_eq!(
            line_of(check("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err()),
            Some(4)
        );
        assert_eq!(line_of(check("v 0 0 0\nf 1 1\n").unwrap_err()), Some(2));
        assert_eq!(
            line_of(check("v 0 0 0\nv 2e15 0 0\n").unwrap_err()),
            Some(2)
        );
        assert!(check("v 0 0 0\nv -1e15 0 0\n").is_ok());
        assert!(check("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 -1/1\n").is_ok());
        assert_eq!(
            check("mtllib a b.mtl\n").unwrap(),
            vec![(1, "a b.mtl".to_string())]
        );
    }

    #[test]
    fn warns_of_what_mtl_files_ask_for_and_lightcuts_does_not_render() {
        let warnings = mtl_warnings(
            Path::new("t.mtl"),
            "newmtl a\nKa 1 1 1\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nNi 1.45\nd 1.0\nillum 2\n\
             map_Bump n.png\nnewmtl b\nKs 0 0 0\nmap_Bump n.png\nd 0.5\n\
             newmtl c\nKs 0.2 0.2 0.2\nNs 50\nillum 7\nPr 0.5\n",
        );
        assert_eq!(
            warnings,
            [
                "t.mtl:4: Ks without Ns: the Phong exponent is 1 (a very broad lobe)",
                "t.mtl:8: map_Bump is not used (lightcuts reads Kd, Ks with Ns, Ke, map_Kd and \
                 map_Ke) (and on 1 more line)",
                "t.mtl:12: d below 1: transparency is not rendered (surfaces are opaque)",
                "t.mtl:16: illum above 2: reflection and refraction are not rendered",
                "t.mtl:17: Pr is not used (lightcuts reads Kd, Ks with Ns, Ke, map_Kd and map_Ke)",
            ]
        );
        // What Blender writes for a plain material, and the bundled Cornell box: nothing.
        let blender = "newmtl m\nNs 250.000000\nKa 1.000000 1.000000 1.000000\n\
                       Kd 0.800000 0.800000 0.800000\nKs 0.500000 0.500000 0.500000\n\
                       Ke 0.000000 0.000000 0.000000\nNi 1.450000\nd 1.000000\nillum 2\n";
        assert!(mtl_warnings(Path::new("b.mtl"), blender).is_empty());
        let cornell = include_str!("../../scenes/cornell-box/cornell-box.mtl");
        assert!(mtl_warnings(Path::new("c.mtl"), cornell).is_empty());
    }

    #[test]
    fn reports_the_line_of_bad_mtl_values() {
        let mtl = |t: &str| check_mtl_text(Path::new("t.mtl"), t);
        assert!(mtl("newmtl a\nKd 0.5 0.5 0.5\nNs 10\nmap_Kd x y.png\n").is_ok());
        assert_eq!(
            line_of(mtl("newmtl a\nKd 0.5 abc 0.5\n").unwrap_err()),
            Some(2)
        );
        assert_eq!(
            line_of(mtl("newmtl a\n\nKe 1 nan 1\n").unwrap_err()),
            Some(3)
        );
        assert_eq!(line_of(mtl("Ns\n").unwrap_err()), Some(1));
        // tobj would panic on these (it takes exactly three numbers for a colour).
        for one_or_two in ["Kd 0.5", "Ke 17", "Kd 0.5 0.5", "Ks 1 1 1 1"] {
            let e = mtl(&format!("newmtl a\n{one_or_two}\n")).unwrap_err();
            assert_eq!(line_of(e), Some(2), "{one_or_two}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2_000))]

        /// The check in pieces says what the check of the whole says: the same `mtllib` lines,
        /// or the same first error, for OBJ texts of good and bad lines cut anywhere.
        #[test]
        fn the_check_in_pieces_is_the_check_of_the_whole(
            lines in proptest::collection::vec(0usize..15, 0..60),
            crlf in proptest::bool::ANY,
            piece in 1usize..40,
        ) {
            // "g façade" puts a two-byte character where a piece may be cut.
            const LINES: [&str; 15] = [
                "v 1 2 3", "v 0.5 -1 2 # a comment", "vt 0 1", "vn 0 0 1", "f 1 2 3",
                "f -1 -2 -3", "f 1/1 2/1 3/1", "f 1//1 2//1 3//1", "# only a comment", "",
                "mtllib a b.mtl", "v 1 nan 3", "f 1 2 9", "v 1 2", "g façade",
            ];
            let end = if crlf { "\r\n" } else { "\n" };
            let text: String = lines.iter().map(|&l| format!("{}{end}", LINES[l])).collect();
            let path = Path::new("t.obj");
            let show = |r: Result<Vec<(usize, String)>>| r.map_err(|e| e.to_string());
            proptest::prop_assert_eq!(
                show(check_obj_chunks(path, &text, piece)),
                show(check_obj_chunks(path, &text, usize::MAX))
            );
        }
    }
}
