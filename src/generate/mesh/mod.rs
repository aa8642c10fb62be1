//! A small mesh builder for the generated scenes: quads and subdivided planes, boxes, walls
//! with openings, surfaces of revolution, spheres, tori, tubes along paths and extruded
//! profiles (arches, vaults). Every face has a material; the mesh is written as OBJ text with
//! one `usemtl` group per material and an MTL file, so that any OBJ renderer can read it.
//!
//! Faces are counter-clockwise seen from their front (the renderer's convention: emission
//! leaves the front only). Each primitive says which side its front is.

use std::f32::consts::PI;
use std::io::{self, Write};

use glam::{Affine3A, Vec2, Vec3};

/// A material of a generated scene, as written to the MTL file.
#[derive(Clone, Debug, PartialEq)]
pub struct Mtl {
    /// The name faces use (`usemtl`).
    pub name: &'static str,
    /// Diffuse reflectance (MTL `Kd`).
    pub kd: [f32; 3],
    /// Phong specular reflectance (MTL `Ks`); zero for none.
    pub ks: [f32; 3],
    /// Phong exponent (MTL `Ns`).
    pub ns: f32,
    /// Emitted radiance (MTL `Ke`); non-zero makes the faces an area light.
    pub ke: [f32; 3],
    /// Isotropic Ward roughness (alpha). MTL has no Ward model, so the MTL file gets a Phong
    /// lobe of similar width for other renderers, and scene.toml overrides the material with
    /// a `type = "ward"` section for ours.
    pub ward: Option<f32>,
}

impl Mtl {
    /// A Lambertian material.
    pub fn diffuse(name: &'static str, kd: [f32; 3]) -> Mtl {
        Mtl {
            name,
            kd,
            ks: [0.0; 3],
            ns: 0.0,
            ke: [0.0; 3],
            ward: None,
        }
    }

    /// Diffuse plus a Phong lobe of reflectance `ks` and exponent `ns`.
    pub fn phong(name: &'static str, kd: [f32; 3], ks: [f32; 3], ns: f32) -> Mtl {
        Mtl {
            ks,
            ns,
            ..Mtl::diffuse(name, kd)
        }
    }

    /// Diffuse plus an isotropic Ward lobe of reflectance `ks` and roughness `alpha`.
    pub fn ward(name: &'static str, kd: [f32; 3], ks: [f32; 3], alpha: f32) -> Mtl {
        Mtl {
            ward: Some(alpha),
            // The Phong exponent whose lobe has about the Ward lobe's width: near the peak,
            // exp(-tan^2 / alpha^2) and cos^n fall alike when n = 2 / alpha^2.
            ..Mtl::phong(name, kd, ks, 2.0 / (alpha * alpha))
        }
    }

    /// A diffuse emitter of radiance `ke` (W / (sr m^2) in the scene's relative units).
    pub fn emitter(name: &'static str, kd: [f32; 3], ke: [f32; 3]) -> Mtl {
        Mtl {
            ke,
            ..Mtl::diffuse(name, kd)
        }
    }
}

/// A material registered with a [`Mesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mat(usize);

/// The marker of a triangle in a face slot that could hold a quad.
const NO_VERTEX: u32 = u32::MAX;

/// Triangles and quads with their materials, in world space.
#[derive(Debug)]
pub struct Mesh {
    positions: Vec<Vec3>,
    materials: Vec<Mtl>,
    /// Faces per material: four vertex indices, the last `NO_VERTEX` for a triangle.
    faces: Vec<Vec<[u32; 4]>>,
    /// Applied to every vertex a primitive makes (see [`Mesh::at`]).
    transform: Affine3A,
    triangles: usize,
}

impl Default for Mesh {
    fn default() -> Self {
        Mesh {
            positions: Vec::new(),
            materials: Vec::new(),
            faces: Vec::new(),
            transform: Affine3A::IDENTITY,
            triangles: 0,
        }
    }
}

impl Mesh {
    /// Registers a material; faces made with the returned handle use it.
    pub fn material(&mut self, m: Mtl) -> Mat {
        self.materials.push(m);
        self.faces.push(Vec::new());
        Mat(self.materials.len() - 1)
    }

    /// The registered materials.
    pub fn materials(&self) -> &[Mtl] {
        &self.materials
    }

    /// Triangles so far, a quad counting two (the renderer splits it so).
    pub fn triangles(&self) -> usize {
        self.triangles
    }

    /// Runs `build` with `t` applied (after the current transform) to everything it makes:
    /// primitives are built in a local frame and placed by rigid motions.
    pub fn at<R>(&mut self, t: Affine3A, build: impl FnOnce(&mut Mesh) -> R) -> R {
        let outer = self.transform;
        self.transform = outer * t;
        let r = build(self);
        self.transform = outer;
        r
    }

    fn vertex(&mut self, p: Vec3) -> u32 {
        self.positions.push(self.transform.transform_point3(p));
        (self.positions.len() - 1) as u32
    }

    fn tri(&mut self, m: Mat, a: u32, b: u32, c: u32) {
        self.faces[m.0].push([a, b, c, NO_VERTEX]);
        self.triangles += 1;
    }

    fn quad(&mut self, m: Mat, a: u32, b: u32, c: u32, d: u32) {
        self.faces[m.0].push([a, b, c, d]);
        self.triangles += 2;
    }

    /// A parametric patch `f(u, v)`, u and v in [0, 1], cut into `nu` x `nv` quads; with
    /// `wrap_u` the u = 1 edge is the u = 0 edge (a closed band). Front: df/du x df/dv.
    pub fn patch(
        &mut self,
        m: Mat,
        nu: usize,
        nv: usize,
        wrap_u: bool,
        f: impl Fn(f32, f32) -> Vec3,
    ) {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let columns = if wrap_u { nu } else { nu + 1 };
        let first = self.positions.len() as u32;
        for j in 0..=nv {
            for i in 0..columns {
                self.vertex(f(i as f32 / nu as f32, j as f32 / nv as f32));
            }
        }
        let at = |i: usize, j: usize| first + (j * columns + i % columns) as u32;
        for j in 0..nv {
            for i in 0..nu {
                self.quad(m, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            }
        }
    }

    /// The bottom and top faces of the box from `lo` to `hi`, facing out, one quad each (the
    /// floor and roof of a scene's exterior shell).
    pub fn box_ends(&mut self, m: Mat, lo: Vec3, hi: Vec3) {
        let size = hi - lo;
        self.plane(m, lo, Vec3::X * size.x, Vec3::Z * size.z, 1, 1);
        self.plane(
            m,
            Vec3::new(lo.x, hi.y, lo.z),
            Vec3::Z * size.z,
            Vec3::X * size.x,
            1,
            1,
        );
    }

    /// The parallelogram `corner + s u + t v`, s and t in [0, 1], cut into `nu` x `nv` quads.
    /// Front: u x v.
    pub fn plane(&mut self, m: Mat, corner: Vec3, u: Vec3, v: Vec3, nu: usize, nv: usize) {
        self.patch(m, nu, nv, false, |s, t| corner + s * u + t * v);
    }

    /// The parallelogram `corner + s u + t v` cut into about |u| |v| / cell^2 quads (at
    /// least one): square ones where both sides exceed `cell`, else strips across the
    /// narrow side. So the quad count follows the area, and goes as 1 / cell^2 for thin
    /// faces (rails, slats) as for wide ones. Front: u x v.
    pub fn tiles(&mut self, m: Mat, corner: Vec3, u: Vec3, v: Vec3, cell: f32) {
        let (a, b) = (u.length(), v.length());
        let quads = a * b / (cell * cell);
        let (nu, nv) = if a >= b {
            let nv = (b / cell).round().max(1.0);
            ((quads / nv).round().max(1.0), nv)
        } else {
            let nu = (a / cell).round().max(1.0);
            (nu, (quads / nu).round().max(1.0))
        };
        self.plane(m, corner, u, v, nu as usize, nv as usize);
    }

    /// An axis-aligned box from `min` to `max`, faces outward, each face cut into
    /// [`Mesh::tiles`] of side about `cell`.
    pub fn cuboid(&mut self, m: Mat, min: Vec3, max: Vec3, cell: f32) {
        let d = max - min;
        let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
        self.tiles(m, min, z, y, cell); // -x
        self.tiles(m, min + x, y, z, cell); // +x
        self.tiles(m, min, x, z, cell); // -y
        self.tiles(m, min + y, z, x, cell); // +y
        self.tiles(m, min, y, x, cell); // -z
        self.tiles(m, min + z, x, y, cell); // +z
    }

    /// A wall in the plane `origin + s u + t v` (`u`, `v` unit and perpendicular), `size` =
    /// (width along u, height along v), with rectangular openings `holes` = [s0, t0, s1, t1]
    /// in the same coordinates, which are left out: real holes that light passes through.
    /// The solid parts are cut into [`Mesh::tiles`] of side about `cell`. Front: u x v.
    pub fn wall(
        &mut self,
        m: Mat,
        origin: Vec3,
        (u, v): (Vec3, Vec3),
        size: Vec2,
        holes: &[[f32; 4]],
        cell: f32,
    ) {
        let cuts = |lo: usize, hi: usize, end: f32| {
            let mut c: Vec<f32> = holes
                .iter()
                .flat_map(|h| [h[lo], h[hi]])
                .chain([0.0, end])
                .filter(|x| (0.0..=end).contains(x))
                .collect();
            c.sort_by(f32::total_cmp);
            c.dedup();
            c
        };
        let (ss, ts) = (cuts(0, 2, size.x), cuts(1, 3, size.y));
        for t in ts.windows(2) {
            for s in ss.windows(2) {
                let centre = Vec2::new(0.5 * (s[0] + s[1]), 0.5 * (t[0] + t[1]));
                let open = holes
                    .iter()
                    .any(|h| (h[0]..h[2]).contains(&centre.x) && (h[1]..h[3]).contains(&centre.y));
                if !open {
                    let (ds, dt) = (s[1] - s[0], t[1] - t[0]);
                    self.tiles(m, origin + s[0] * u + t[0] * v, ds * u, dt * v, cell);
                }
            }
        }
    }

    /// The four sides of the opening `hole` (as in [`Mesh::wall`]) of a wall `depth` thick:
    /// sill, head and jambs from the wall's plane to `depth` behind it (`depth` pointing away
    /// from the wall's front), each facing into the opening.
    pub fn reveal(
        &mut self,
        m: Mat,
        origin: Vec3,
        (u, v): (Vec3, Vec3),
        hole: [f32; 4],
        depth: Vec3,
    ) {
        let [s0, t0, s1, t1] = hole;
        let p = |s: f32, t: f32| origin + s * u + t * v;
        let (across, up) = ((s1 - s0) * u, (t1 - t0) * v);
        self.plane(m, p(s0, t0), across, depth, 1, 1);
        self.plane(m, p(s0, t1), depth, across, 1, 1);
        self.plane(m, p(s0, t0), depth, up, 1, 1);
        self.plane(m, p(s1, t0), up, depth, 1, 1);
    }

    /// A flat sector of a disc in the local xy plane about the origin: radius `r`, angles
    /// `a0` to `a1` (radians) in `nu` steps, `nv` rings out from a shared centre vertex.
    /// Front: +z when a0 < a1.
    pub fn sector(&mut self, m: Mat, r: f32, (a0, a1): (f32, f32), nu: usize, nv: usize) {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let centre = self.vertex(Vec3::ZERO);
        let first = self.positions.len() as u32;
        for j in 1..=nv {
            let rho = r * j as f32 / nv as f32;
            for i in 0..=nu {
                let a = a0 + (a1 - a0) * i as f32 / nu as f32;
                self.vertex(Vec3::new(rho * a.cos(), rho * a.sin(), 0.0));
            }
        }
        let at = |i: usize, j: usize| first + ((j - 1) * (nu + 1) + i) as u32;
        for i in 0..nu {
            self.tri(m, centre, at(i, 1), at(i + 1, 1));
        }
        for j in 1..nv {
            for i in 0..nu {
                self.quad(m, at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            }
        }
    }

    /// A surface of revolution about the local y axis: each profile point (radius, height)
    /// swept round in `segments` steps; a point of radius 0 is a pole (triangle fans there).
    /// With `closed` the last point joins the first (a torus). Front: the right of the
    /// profile's direction, so a profile climbing the outside of a body faces outward.
    pub fn revolve(&mut self, m: Mat, profile: &[Vec2], segments: usize, closed: bool) {
        let segments = segments.max(3);
        // Each ring: its first vertex and whether it is a single pole vertex.
        let rings: Vec<(u32, bool)> = profile
            .iter()
            .map(|p| {
                let first = self.positions.len() as u32;
                if p.x <= 1e-7 {
                    self.vertex(Vec3::new(0.0, p.y, 0.0));
                    (first, true)
                } else {
                    for i in 0..segments {
                        let phi = 2.0 * PI * i as f32 / segments as f32;
                        self.vertex(Vec3::new(p.x * phi.sin(), p.y, p.x * phi.cos()));
                    }
                    (first, false)
                }
            })
            .collect();
        let pairs = if closed { rings.len() } else { rings.len() - 1 };
        for k in 0..pairs {
            let (a, a_pole) = rings[k];
            let (b, b_pole) = rings[(k + 1) % rings.len()];
            for i in 0..segments {
                let i1 = ((i + 1) % segments) as u32;
                let i = i as u32;
                match (a_pole, b_pole) {
                    (false, false) => self.quad(m, a + i, a + i1, b + i1, b + i),
                    (true, false) => self.tri(m, a, b + i1, b + i),
                    (false, true) => self.tri(m, a + i, a + i1, b),
                    (true, true) => {}
                }
            }
        }
    }

    /// A sphere of radius `r` about `centre`, `segments` around and `segments / 2` from pole
    /// to pole. Front: outward.
    pub fn sphere(&mut self, m: Mat, centre: Vec3, r: f32, segments: usize) {
        let rings = (segments / 2).max(2);
        let profile: Vec<Vec2> = (0..=rings)
            .map(|j| {
                let theta = PI * j as f32 / rings as f32;
                Vec2::new(r * theta.sin(), -r * theta.cos())
            })
            .collect();
        self.at(Affine3A::from_translation(centre), |mesh| {
            mesh.revolve(m, &profile, segments, false)
        });
    }

    /// A closed cylinder standing on `base` (its bottom centre), radius `r`, height `h`,
    /// `segments` around and `rings` bands up the side. Front: outward.
    pub fn cylinder(&mut self, m: Mat, base: Vec3, r: f32, h: f32, segments: usize, rings: usize) {
        let rings = rings.max(1);
        let mut profile = vec![Vec2::new(0.0, 0.0)];
        profile.extend((0..=rings).map(|j| Vec2::new(r, h * j as f32 / rings as f32)));
        profile.push(Vec2::new(0.0, h));
        self.at(Affine3A::from_translation(base), |mesh| {
            mesh.revolve(m, &profile, segments, false)
        });
    }

    /// A torus about the local y axis through `centre`: ring radius `major`, tube radius
    /// `minor`, `nu` steps around the ring and `nv` around the tube. Front: outward.
    pub fn torus(&mut self, m: Mat, centre: Vec3, major: f32, minor: f32, nu: usize, nv: usize) {
        let nv = nv.max(3);
        let profile: Vec<Vec2> = (0..nv)
            .map(|j| {
                let a = 2.0 * PI * j as f32 / nv as f32;
                Vec2::new(major + minor * a.cos(), minor * a.sin())
            })
            .collect();
        self.at(Affine3A::from_translation(centre), |mesh| {
            mesh.revolve(m, &profile, nu, true)
        });
    }

    /// A tube along the polyline `path`, radius `radius(s)` at arc-length fraction s in
    /// [0, 1], `segments` around, capped at both ends. Frames are parallel-transported along
    /// the path so the tube does not twist. Front: outward.
    pub fn tube(&mut self, m: Mat, path: &[Vec3], segments: usize, radius: impl Fn(f32) -> f32) {
        let segments = segments.max(3);
        let n = path.len();
        assert!(n >= 2, "a tube needs at least two path points");
        let mut length = vec![0.0f32; n];
        for k in 1..n {
            length[k] = length[k - 1] + (path[k] - path[k - 1]).length();
        }
        let total = length[n - 1].max(f32::MIN_POSITIVE);
        let tangent = |k: usize| (path[(k + 1).min(n - 1)] - path[k.saturating_sub(1)]).normalize();
        let mut normal = tangent(0).any_orthonormal_vector();
        let mut rings = Vec::with_capacity(n);
        for k in 0..n {
            let t = tangent(k);
            // Parallel transport (to first order): the previous normal, made perpendicular
            // to the new tangent, so that the rings do not twist about the path.
            normal = (normal - t * normal.dot(t)).normalize_or(t.any_orthonormal_vector());
            let binormal = t.cross(normal);
            let r = radius(length[k] / total);
            let first = self.positions.len() as u32;
            for i in 0..segments {
                let a = 2.0 * PI * i as f32 / segments as f32;
                self.vertex(path[k] + r * (a.cos() * normal + a.sin() * binormal));
            }
            rings.push(first);
        }
        for k in 0..n - 1 {
            let (a, b) = (rings[k], rings[k + 1]);
            for i in 0..segments as u32 {
                let i1 = (i + 1) % segments as u32;
                self.quad(m, a + i, a + i1, b + i1, b + i);
            }
        }
        let start = self.vertex(path[0]);
        let end = self.vertex(path[n - 1]);
        let last = rings[n - 1];
        for i in 0..segments as u32 {
            let i1 = (i + 1) % segments as u32;
            self.tri(m, start, rings[0] + i1, rings[0] + i);
            self.tri(m, end, last + i, last + i1);
        }
    }

    /// The open polyline `profile` in the local xy plane swept along local +z from 0 to
    /// `depth` in `steps` bands. Front: the right of the profile's direction seen from +z,
    /// so a profile running counter-clockwise round the origin faces outward.
    pub fn extrude(&mut self, m: Mat, profile: &[Vec2], depth: f32, steps: usize) {
        let last = (profile.len() - 1) as f32;
        self.patch(m, profile.len() - 1, steps, false, |s, t| {
            let x = s * last;
            let k = (x.floor() as usize).min(profile.len() - 2);
            let p = profile[k].lerp(profile[k + 1], x - k as f32);
            Vec3::new(p.x, p.y, depth * t)
        });
    }

    /// A semicircular arch in the local xy plane (springing on y = 0, centre at the origin),
    /// from radius `inner` to `outer`, extruded along +z from 0 to `depth`: intrados,
    /// extrados, both faces and the two springer ends. `segments` steps round the half
    /// circle.
    pub fn arch(&mut self, m: Mat, inner: f32, outer: f32, depth: f32, segments: usize) {
        let segments = segments.max(2);
        let arc = |r: f32, reverse: bool| -> Vec<Vec2> {
            (0..=segments)
                .map(|i| {
                    let k = if reverse { segments - i } else { i };
                    let a = PI * k as f32 / segments as f32;
                    Vec2::new(r * a.cos(), r * a.sin())
                })
                .collect()
        };
        // Extrados counter-clockwise (facing out), intrados clockwise (facing the centre).
        self.extrude(m, &arc(outer, false), depth, 1);
        self.extrude(m, &arc(inner, true), depth, 1);
        let ring = |r: f32, a: f32, z: f32| Vec3::new(r * a.cos(), r * a.sin(), z);
        let thickness_steps = ((outer - inner) / (PI * outer / segments as f32))
            .ceil()
            .max(1.0) as usize;
        // Back face (z = 0, facing -z) and front face (z = depth, facing +z).
        self.patch(m, segments, thickness_steps, false, |s, t| {
            ring(inner + (outer - inner) * t, PI * s, 0.0)
        });
        self.patch(m, segments, thickness_steps, false, |s, t| {
            ring(inner + (outer - inner) * t, PI * (1.0 - s), depth)
        });
        // The springer ends, facing down.
        let (w, z) = (outer - inner, Vec3::Z * depth);
        self.plane(m, Vec3::X * inner, Vec3::X * w, z, 1, 1);
        self.plane(m, -Vec3::X * outer, Vec3::X * w, z, 1, 1);
    }

    /// Writes the OBJ text: `comment` lines, `mtllib mtl_name`, the vertices, then the faces
    /// of each material after its `usemtl`. Coordinates are written to 10^-5 (10 um when the
    /// unit is the metre) by integer arithmetic, which is fast and gives the same bytes on
    /// every machine.
    pub fn write_obj(&self, w: &mut impl Write, comment: &str, mtl_name: &str) -> io::Result<()> {
        let mut buf = Vec::with_capacity(1 << 20);
        for line in comment.lines() {
            buf.extend_from_slice(b"# ");
            buf.extend_from_slice(line.as_bytes());
            buf.push(b'\n');
        }
        buf.extend_from_slice(format!("mtllib {mtl_name}\n").as_bytes());
        for p in &self.positions {
            buf.push(b'v');
            for x in p.to_array() {
                buf.push(b' ');
                push_fixed(&mut buf, x);
            }
            buf.push(b'\n');
            flush_full(&mut buf, w)?;
        }
        for (material, faces) in self.materials.iter().zip(&self.faces) {
            if faces.is_empty() {
                continue;
            }
            buf.extend_from_slice(format!("usemtl {}\n", material.name).as_bytes());
            for face in faces {
                buf.push(b'f');
                for &i in face.iter().take_while(|&&i| i != NO_VERTEX) {
                    buf.push(b' ');
                    push_u64(&mut buf, i as u64 + 1);
                }
                buf.push(b'\n');
                flush_full(&mut buf, w)?;
            }
        }
        w.write_all(&buf)?;
        w.flush()
    }

    /// Writes the MTL text: Kd, Ks and Ns (a Phong lobe) where specular, Ke where emissive.
    pub fn write_mtl(&self, w: &mut impl Write, comment: &str) -> io::Result<()> {
        let rgb = |c: [f32; 3]| format!("{} {} {}", c[0], c[1], c[2]);
        for line in comment.lines() {
            writeln!(w, "# {line}")?;
        }
        for m in &self.materials {
            writeln!(w, "\nnewmtl {}", m.name)?;
            if let Some(alpha) = m.ward {
                writeln!(
                    w,
                    "# Ward, roughness {alpha} (scene.toml); Phong of like width here"
                )?;
            }
            writeln!(w, "Kd {}", rgb(m.kd))?;
            if m.ks != [0.0; 3] {
                writeln!(w, "Ks {}\nNs {}\nillum 2", rgb(m.ks), m.ns)?;
            } else {
                writeln!(w, "illum 1")?;
            }
            if m.ke != [0.0; 3] {
                writeln!(w, "Ke {}", rgb(m.ke))?;
            }
        }
        w.flush()
    }
}

/// Hands `buf` to `w` once it holds a megabyte: large writes, little memory.
fn flush_full(buf: &mut Vec<u8>, w: &mut impl Write) -> io::Result<()> {
    if buf.len() >= 1 << 20 {
        w.write_all(buf)?;
        buf.clear();
    }
    Ok(())
}

/// Appends `n` in decimal.
fn push_u64(buf: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut k = digits.len();
    loop {
        k -= 1;
        digits[k] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    buf.extend_from_slice(&digits[k..]);
}

/// Appends `x` rounded to five decimals, without trailing zeros (and without a sign for a
/// value that rounds to zero).
fn push_fixed(buf: &mut Vec<u8>, x: f32) {
    const SCALE: u64 = 100_000;
    let n = (x as f64 * SCALE as f64).round() as i64;
    if n < 0 {
        buf.push(b'-');
    }
    let n = n.unsigned_abs();
    push_u64(buf, n / SCALE);
    let mut frac = n % SCALE;
    if frac != 0 {
        buf.push(b'.');
        let mut place = SCALE / 10;
        while frac != 0 {
            buf.push(b'0' + (frac / place) as u8);
            frac %= place;
            place /= 10;
        }
    }
}

#[cfg(test)]
mod tests;
