//! The bounds' property tests: every bound at least the exact value it bounds, over 10^5
//! random cases each.
//! Property tests: every bound is at least the exact value it bounds, for random clusters
//! and receivers (degenerate boxes, coincident lights, receivers touching or inside the
//! box, grazing and exactly perpendicular directions, intensities from 1e-20 to 1e20), and
//! never NaN. The exact values are computed in f32 like the renderer's, so a bound may be
//! exceeded by float rounding only: `SLACK` relative.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

use super::*;
use crate::cuts::gather_receiver::GatherReceiver;
use crate::cuts::packed::PackedNode;
use crate::cuts::point::PointReceiver;
use crate::sampling::{Rng, Stream};
use crate::scene::Portals;

const CASES: u32 = 100_000;
const SLACK: f32 = 1e-4;

fn config(seed: u64) -> Config {
    Config {
        cases: CASES,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Random geometry from one proptest-drawn seed.
struct Gen(Rng);

impl Gen {
    fn new(seed: u64) -> Gen {
        Gen(Rng::new(seed, Stream::Camera, &[0xb0]))
    }
    fn f(&mut self) -> f32 {
        self.0.next_f32()
    }
    fn chance(&mut self, p: f32) -> bool {
        self.f() < p
    }
    fn unit(&mut self) -> Vec3 {
        // Axis-aligned directions now and then: exactly perpendicular cases.
        if self.chance(0.2) {
            let i = self.0.below(3) as usize;
            return Vec3::AXES[i] * if self.chance(0.5) { 1.0 } else { -1.0 };
        }
        let z = 2.0 * self.f() - 1.0;
        let phi = 2.0 * PI * self.f();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }
    fn point(&mut self) -> Vec3 {
        // Small integer coordinates often, so that points coincide and lie in planes.
        if self.chance(0.3) {
            Vec3::new(
                self.0.below(3) as f32,
                self.0.below(3) as f32,
                self.0.below(3) as f32,
            )
        } else {
            (Vec3::new(self.f(), self.f(), self.f()) - 0.5) * 4.0
        }
    }
    fn boxed(&mut self) -> Aabb {
        let a = self.point();
        if self.chance(0.3) {
            return Aabb::point(a);
        }
        let b = self.point();
        Aabb::point(a).union(Aabb::point(b))
    }
    fn inside(&mut self, b: Aabb) -> Vec3 {
        let t = Vec3::new(self.f(), self.f(), self.f());
        // Corners and faces as well as the interior.
        let t = if self.chance(0.3) { t.round() } else { t };
        b.min + (b.max - b.min) * t
    }
    fn cone(&mut self) -> Cone {
        let half = if self.chance(0.4) {
            0.0
        } else {
            self.f() * self.f() * PI
        };
        Cone {
            axis: self.unit(),
            half_angle: half,
        }
    }
    /// A unit vector in the cone: the axis, a boundary direction, or one between.
    fn in_cone(&mut self, c: Cone) -> Vec3 {
        if c.half_angle == 0.0 || self.chance(0.2) {
            return c.axis;
        }
        let t = c.axis.any_orthonormal_vector();
        let phi = 2.0 * PI * self.f();
        let side = t * phi.cos() + c.axis.cross(t) * phi.sin();
        let angle = c.half_angle * if self.chance(0.3) { 0.999 } else { self.f() };
        (c.axis * angle.cos() + side * angle.sin()).normalize()
    }
    fn intensity(&mut self) -> Vec3 {
        let e = |g: &mut Gen| {
            if g.chance(0.1) {
                0.0
            } else {
                10f32.powf(g.f() * 40.0 - 20.0)
            }
        };
        Vec3::new(e(self), e(self), e(self))
    }
    fn material(&mut self) -> Material {
        let kd = Vec3::new(self.f(), self.f(), self.f());
        let ks = Vec3::new(self.f(), self.f(), self.f());
        let lobe = match self.0.below(3) {
            0 => Lobe::None,
            1 => Lobe::Phong {
                ks,
                exponent: if self.chance(0.2) {
                    0.0
                } else {
                    10f32.powf(self.f() * 3.0)
                },
            },
            _ => Lobe::Ward {
                ks,
                alpha: 0.02 + self.f() * 0.6,
            },
        };
        Material {
            lobe,
            ..Material::diffuse("m", kd)
        }
    }
}

/// A test light: position or travel direction, normal, intensity, and the squared clamp
/// distance of a VPL.
type Light = (Vec3, Vec3, Vec3, f32);

/// A random light of `kind`; half the oriented ones clamped, at distances from 0.03 to 3.
fn light(g: &mut Gen, kind: LightKind) -> Light {
    let p = if kind == LightKind::Directional {
        g.unit()
    } else {
        g.point()
    };
    let clamp = if kind == LightKind::Oriented && g.chance(0.5) {
        10f32.powf(g.f() * 4.0 - 3.0)
    } else {
        0.0
    };
    (p, g.unit(), g.intensity(), clamp)
}

fn node_of(lights: &[Light]) -> Node {
    let mut n = Node {
        intensity: Vec3::ZERO,
        bbox: Aabb::EMPTY,
        cone: Cone::of(lights[0].1),
        children: Some([0, 0]),
        clamp_distance_squared: f32::INFINITY,
    };
    for l in lights {
        n.clamp_distance_squared = n.clamp_distance_squared.min(l.3);
        n.intensity += l.2;
        n.bbox = n.bbox.union(Aabb::point(l.0));
        n.cone = n.cone.union(Cone::of(l.1));
    }
    n
}

/// Exact G of one light at x.
fn exact_g(kind: LightKind, x: Vec3, l: &Light) -> (Vec3, f32) {
    match kind {
        LightKind::Directional => (-l.0, 1.0),
        LightKind::Omni => {
            let d = l.0 - x;
            (d, 1.0 / d.length_squared())
        }
        LightKind::Oriented => {
            let d = l.0 - x;
            let cos = l.1.dot(-d.normalize_or_zero()).max(0.0);
            (
                d,
                if cos == 0.0 {
                    0.0
                } else {
                    cos / d.length_squared().max(l.3)
                },
            )
        }
    }
}

/// A random case for the box-receiver tests: the generator (to draw the receiver with),
/// a light type, a material and one to four lights.
fn box_case(seed: u64) -> (Gen, LightKind, Material, Vec<Light>) {
    let mut g = Gen::new(seed);
    let kind = kind_of(g.0.next_u64());
    let material = g.material();
    let count = 1 + g.0.below(4) as usize;
    let lights = (0..count).map(|_| light(&mut g, kind)).collect();
    (g, kind, material, lights)
}

/// The exact sum of M * G * I (luminance) over `lights` at the shading point (x, n, wo).
fn exact_sum(
    kind: LightKind,
    material: &Material,
    (x, n, wo): (Vec3, Vec3, Vec3),
    lights: &[Light],
) -> f64 {
    let mut exact = 0.0f64;
    for l in lights {
        let (d, geo) = exact_g(kind, x, l);
        if d == Vec3::ZERO {
            continue;
        }
        let wi = d.normalize();
        let m = material.brdf(material.kd, n, wi, wo) * n.dot(wi).max(0.0);
        exact += (luminance(m * l.2) * geo) as f64;
    }
    exact
}

fn kind_of(i: u64) -> LightKind {
    [LightKind::Omni, LightKind::Oriented, LightKind::Directional][i as usize % 3]
}

proptest! {
    #![proptest_config(config(1))]
    #[test]
    fn cos_bound_is_conservative(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let (axes, v) = (g.cone(), g.boxed());
        let bound = cos_bound(axes, v);
        prop_assert!(!bound.is_nan() && (0.0..=1.0).contains(&bound));
        for _ in 0..8 {
            let (a, w) = (g.in_cone(axes), g.inside(v));
            if w == Vec3::ZERO { continue; }
            let exact = a.dot(w.normalize()).max(0.0);
            prop_assert!(exact <= bound * (1.0 + SLACK) + 1e-6, "axes {axes:?} box {v:?}: cos {exact} > bound {bound} (a {a}, w {w})");
        }
    }

    #[test]
    fn unit_box_holds_every_direction(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let v = g.boxed();
        let u = unit_box(v);
        // The SIMD lanes give the bits of `max_signed_cos` axis by axis.
        if !covers_every_direction(v) {
            for i in 0..3 {
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                let lateral = |z_lo: f32, z_hi: f32| max_signed_cos(
                    Vec3A::new(v.min[j], v.min[k], z_lo),
                    Vec3A::new(v.max[j], v.max[k], z_hi),
                );
                prop_assert_eq!(u.max[i].to_bits(), lateral(v.min[i], v.max[i]).to_bits(), "box {:?}", v);
                prop_assert_eq!(u.min[i].to_bits(), (-lateral(-v.max[i], -v.min[i])).to_bits(), "box {:?}", v);
            }
        }
        prop_assert!(!u.min.is_nan() && !u.max.is_nan());
        for _ in 0..8 {
            let w = g.inside(v);
            if w == Vec3::ZERO { continue; }
            let d = w.normalize();
            prop_assert!(d.cmpge(u.min - 1e-6).all() && d.cmple(u.max + 1e-6).all(), "box {v:?}: {d} outside {u:?}");
        }
    }

    #[test]
    fn geometric_bound_is_conservative(seed in any::<u64>()) {
        let (mut g, kind, material, lights) = box_case(seed);
        let (rbox, ncone, vcone) = (g.boxed(), g.cone(), g.cone());
        let receiver = Receiver { bbox: rbox, normal: ncone, view: vcone, material: &material, kd: material.kd };
        let node = node_of(&lights);
        let bound = geometric_bound(kind, &receiver, &node);
        prop_assert!(!bound.is_nan() && bound >= 0.0);
        for _ in 0..4 {
            let x = g.inside(rbox);
            for l in &lights {
                let (_, exact) = exact_g(kind, x, l);
                if exact.is_finite() {
                    prop_assert!(exact <= bound * (1.0 + SLACK), "{kind:?}: G {exact} > bound {bound} at {x}, light {l:?}, node {node:?}");
                }
            }
        }
    }

    #[test]
    fn material_bound_is_conservative(seed in any::<u64>()) {
        let (mut g, kind, material, lights) = box_case(seed);
        let (rbox, ncone, vcone) = (g.boxed(), g.cone(), g.cone());
        let receiver = Receiver { bbox: rbox, normal: ncone, view: vcone, material: &material, kd: material.kd };
        let node = node_of(&lights);
        let bound = material_bound(&receiver, toward_lights(kind, &receiver, &node));
        prop_assert!(!bound.is_nan());
        for _ in 0..4 {
            let (x, n, wo) = (g.inside(rbox), g.in_cone(ncone), g.in_cone(vcone));
            for l in &lights {
                let (d, _) = exact_g(kind, x, l);
                if d == Vec3::ZERO { continue; }
                let exact = material.brdf(material.kd, n, d.normalize(), wo) * n.dot(d.normalize()).max(0.0);
                prop_assert!(exact.cmple(bound * (1.0 + SLACK) + 1e-6).all(), "{:?}: M {exact} > bound {bound}; n {n} wo {wo} wi {} receiver {receiver:?}", material.lobe, d.normalize());
            }
        }
    }

    #[test]
    fn cluster_bound_is_conservative_for_the_sum(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let kind = kind_of(g.0.next_u64());
        let material = g.material();
        // A shading point, as the renderer uses the bound: normal facing the viewer.
        let (x, mut n, wo) = (g.point(), g.unit(), g.unit());
        if n.dot(wo) < 0.0 { n = -n; }
        let receiver = Receiver::point(x, n, wo, &material, material.kd);
        let count = 1 + g.0.below(6) as usize;
        let lights: Vec<_> = (0..count).map(|_| light(&mut g, kind)).collect();
        let node = node_of(&lights);
        let bound = cluster_bound(kind, &receiver, &node);
        prop_assert!(!bound.is_nan() && bound >= 0.0);
        let exact = exact_sum(kind, &material, (x, n, wo), &lights);
        if exact.is_finite() {
            prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
        }
    }

    /// The bound at a shading point over packed nodes (what the cut uses) is at least the
    /// exact sum too, and equals the general bound to rounding.
    #[test]
    fn point_bound_is_conservative_and_equals_the_general_bound(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let kind = kind_of(g.0.next_u64());
        let material = g.material();
        let (x, mut n, wo) = (g.point(), g.unit(), g.unit());
        if n.dot(wo) < 0.0 { n = -n; }
        let general = Receiver::point(x, n, wo, &material, material.kd);
        let receiver = PointReceiver::new(x, n, wo, &material, material.kd, false, &Portals::default());
        let count = 1 + g.0.below(6) as usize;
        let lights: Vec<_> = (0..count).map(|_| light(&mut g, kind)).collect();
        let node = node_of(&lights);
        let packed = PackedNode::new(&node);
        let bound = receiver.bound(kind, &packed);
        prop_assert!(!bound.is_nan() && bound >= 0.0);
        // Two nodes bounded together in SIMD lanes: the same bits as one at a time.
        let other = PackedNode::new(&node_of(&[light(&mut g, kind)]));
        let pair = receiver.bound_pair(kind, &[packed, other]);
        prop_assert_eq!(pair.map(f32::to_bits), [bound.to_bits(), receiver.bound(kind, &other).to_bits()]);
        let reference = cluster_bound(kind, &general, &node);
        prop_assert!(
            (bound - reference).abs() <= 1e-4 * reference || bound == reference,
            "{kind:?} {:?}: point bound {bound} against general {reference}", material.lobe
        );
        let exact = exact_sum(kind, &material, (x, n, wo), &lights);
        if exact.is_finite() {
            prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
        }
    }

    /// Multidimensional lightcuts' pair bound: the gather cluster's strength times the
    /// light cluster's bound over the cluster's box, cones and largest reflectance is at
    /// least the sum over every (gather point, light) pair of S_j * M * G * I.
    #[test]
    fn pair_bound_is_conservative_for_the_sum_over_pairs(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let kind = kind_of(g.0.next_u64());
        let material = g.material();
        let (ncone, vcone) = (g.cone(), g.cone());
        let gathers: Vec<(Vec3, Vec3, Vec3, f32, Vec3)> = (0..1 + g.0.below(5))
            .map(|_| {
                let (x, n, wo) = (g.point(), g.in_cone(ncone), g.in_cone(vcone));
                let kd = material.kd * Vec3::new(g.f(), g.f(), g.f());
                (x, n, wo, 10f32.powf(g.f() * 4.0 - 3.0), kd)
            })
            .collect();
        let receiver = Receiver {
            bbox: gathers.iter().fold(Aabb::EMPTY, |b, p| b.union(Aabb::point(p.0))),
            normal: ncone,
            view: vcone,
            material: &material,
            kd: gathers.iter().fold(Vec3::ZERO, |k, p| k.max(p.4)),
        };
        let strength: f32 = gathers.iter().map(|p| p.3).sum();
        let lights: Vec<_> = (0..1 + g.0.below(5)).map(|_| light(&mut g, kind)).collect();
        let node = node_of(&lights);
        let general = cluster_bound(kind, &receiver, &node);
        let bound = strength * general;
        prop_assert!(!bound.is_nan() && bound >= 0.0);
        // The product cut's bound over the packed node: the general bound's bits.
        let packed = GatherReceiver::new(&receiver).bound(kind, &PackedNode::new(&node));
        prop_assert_eq!(packed.to_bits(), general.to_bits(), "{:?} {:?}: packed {} against general {}", kind, material.lobe, packed, general);
        let mut exact = 0.0f64;
        for &(x, n, wo, s, kd) in &gathers {
            for l in &lights {
                let (d, geo) = exact_g(kind, x, l);
                if d == Vec3::ZERO { continue; }
                let wi = d.normalize();
                let m = material.brdf(kd, n, wi, wo) * n.dot(wi).max(0.0);
                exact += (s * luminance(m * l.2) * geo) as f64;
            }
        }
        if exact.is_finite() {
            prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
        }
    }

    /// A medium's scattering points (`ShadingPoint::in_medium`: the volume material, kd
    /// = pi sigma_s / (4 pi), no cosine) as one point and as a gather cluster with the
    /// whole sphere for normals: both bounds are at least the exact single-scattering sum
    /// S_j * sigma_s / (4 pi) * G * I * T over every pair, T in (0, 1] the medium's
    /// transmittance, and the point bound equals the general one.
    #[test]
    fn volume_bounds_are_conservative_for_single_scattering(seed in any::<u64>()) {
        let mut g = Gen::new(seed);
        let kind = kind_of(g.0.next_u64());
        let material = &crate::scene::VOLUME_MATERIAL;
        let sphere = Cone { axis: g.unit(), half_angle: std::f32::consts::PI };
        let points: Vec<(Vec3, Vec3, f32, Vec3)> = (0..1 + g.0.below(5))
            .map(|_| {
                let sigma_s = Vec3::new(g.f(), g.f(), g.f()) * 10f32.powf(g.f() * 4.0 - 3.0);
                (g.point(), g.unit(), 10f32.powf(g.f() * 4.0 - 3.0), sigma_s)
            })
            .collect();
        let kd = |sigma_s: Vec3| sigma_s * (std::f32::consts::PI * crate::scene::ISOTROPIC_PHASE);
        let receiver = Receiver {
            bbox: points.iter().fold(Aabb::EMPTY, |b, p| b.union(Aabb::point(p.0))),
            normal: sphere,
            view: points.iter().skip(1).fold(Cone::of(points[0].1), |c, p| c.union(Cone::of(p.1))),
            material,
            kd: points.iter().fold(Vec3::ZERO, |k, p| k.max(kd(p.3))),
        };
        let strength: f32 = points.iter().map(|p| p.2).sum();
        let lights: Vec<_> = (0..1 + g.0.below(5)).map(|_| light(&mut g, kind)).collect();
        let node = node_of(&lights);
        let general = cluster_bound(kind, &receiver, &node);
        let bound = strength * general;
        prop_assert!(!bound.is_nan() && bound >= 0.0);
        let packed = GatherReceiver::new(&receiver).bound(kind, &PackedNode::new(&node));
        prop_assert_eq!(packed.to_bits(), general.to_bits(), "{:?}: packed {} against general {}", kind, packed, general);
        let single = |&(x, _, s, sigma_s): &(Vec3, Vec3, f32, Vec3), g: &mut Gen| {
            let mut sum = 0.0f64;
            for l in &lights {
                let (d, geo) = exact_g(kind, x, l);
                if d == Vec3::ZERO { continue; }
                let transmittance = 1.0 - g.f() * 0.999;
                let m = sigma_s * crate::scene::ISOTROPIC_PHASE * transmittance;
                sum += (s * luminance(m * l.2) * geo) as f64;
            }
            sum
        };
        let exact: f64 = points.iter().map(|p| single(p, &mut g)).sum();
        if exact.is_finite() {
            prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?}: cluster sum {exact} > bound {bound}");
        }
        // One scattering point, as the per-point cut bounds it.
        let p = points[0];
        let point = PointReceiver::new(p.0, Vec3::ZERO, p.1, material, kd(p.3), true, &Portals::default());
        let packed = PackedNode::new(&node);
        let at_point = point.bound(kind, &packed);
        let general = Receiver { bbox: Aabb::point(p.0), normal: sphere, view: Cone::of(p.1), material, kd: kd(p.3) };
        let reference = cluster_bound(kind, &general, &node);
        prop_assert!(
            (at_point - reference).abs() <= 1e-4 * reference || at_point == reference,
            "{kind:?}: point bound {at_point} against general {reference}"
        );
        let exact = single(&(p.0, p.1, 1.0, p.3), &mut g);
        if exact.is_finite() {
            prop_assert!(exact <= at_point as f64 * (1.0 + SLACK as f64), "{kind:?}: point sum {exact} > bound {at_point}");
        }
    }
}
