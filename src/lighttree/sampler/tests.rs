//! The light-tree sampler's tests.
use super::importance::SPHERE_PAD;
use super::*;
use crate::color::luminance;
use crate::lights::{DirectionalLight, LightSet, OmniLight, OrientedLight};
use crate::lighttree::tree::Node;
use crate::math::{Aabb, Cone};
use crate::sampling::{Rng, Stream};

/// Lights of all three types around the origin, some behind the receiver's surface.
fn lights() -> LightSet {
    let mut rng = Rng::new(9, Stream::Camera, &[0x1b]);
    let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
    let mut set = LightSet::default();
    for _ in 0..60 {
        set.omni.push(OmniLight {
            position: v() * 10.0,
            intensity: (v() + 0.6) * 10.0,
        });
        set.oriented.push(OrientedLight {
            position: v() * 10.0,
            normal: v().normalize(),
            intensity: (v() + 0.6) * 10.0,
            clamp_distance_squared: 0.0,
        });
    }
    for _ in 0..6 {
        set.directional.push(DirectionalLight {
            direction: v().normalize(),
            intensity: v() + 0.6,
        });
    }
    set
}

#[test]
fn a_cluster_that_can_light_the_point_has_positive_importance() {
    let mut rng = Rng::new(4, Stream::Camera, &[0x1c]);
    let mut f = || rng.next_f32();
    let unit = |f: &mut dyn FnMut() -> f32| {
        let z = 2.0 * f() - 1.0;
        let phi = std::f32::consts::TAU * f();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    let mut lit = 0;
    for case in 0..100_000 {
        let kind = [LightKind::Omni, LightKind::Oriented, LightKind::Directional][case % 3];
        // Clusters of one to six lights, tight or spread, near or far; a receiver whose
        // normal faces a random way, sometimes inside the cluster's box.
        let spread = 10f32.powf(3.0 * f() - 2.0);
        let centre = (Vec3::new(f(), f(), f()) - 0.5) * 4.0;
        let count = 1 + (f() * 6.0) as usize;
        let mut node = Node {
            intensity: Vec3::ZERO,
            bbox: Aabb::EMPTY,
            cone: Cone::of(unit(&mut f)),
            children: Some([0, 0]),
            clamp_distance_squared: if f() < 0.5 { 0.0 } else { f() * f() },
        };
        let axis = unit(&mut f);
        // Each light as (position or travel direction, emitter normal, intensity).
        let mut members = Vec::new();
        for i in 0..count {
            let position = centre + (Vec3::new(f(), f(), f()) - 0.5) * spread;
            let intensity = Vec3::new(f(), f(), f());
            let normal = (axis + unit(&mut f) * f() * 2.0).normalize_or(axis);
            let direction = (axis + unit(&mut f) * spread).normalize_or(axis);
            let at = match kind {
                LightKind::Directional => direction,
                LightKind::Omni | LightKind::Oriented => position,
            };
            if kind == LightKind::Oriented {
                if i == 0 {
                    node.cone = Cone::of(normal);
                }
                node.cone = node.cone.union(Cone::of(normal));
            }
            members.push((at, normal, intensity));
            node.intensity += intensity;
            node.bbox = node.bbox.union(Aabb::point(at));
        }
        let p = if f() < 0.2 {
            centre
        } else {
            (Vec3::new(f(), f(), f()) - 0.5) * 8.0
        };
        let n = unit(&mut f);
        // A light can light a diffuse receiver when it is in front of it (and the
        // receiver in front of an oriented light) with some intensity.
        let contributes = members.iter().any(|&(at, normal, intensity)| {
            let wi = match kind {
                LightKind::Directional => -at,
                LightKind::Omni | LightKind::Oriented => (at - p).normalize_or_zero(),
            };
            let faces = kind != LightKind::Oriented || normal.dot(-wi) > 0.0;
            n.dot(wi) > 0.0 && faces && intensity.max_element() > 0.0
        });
        let imp = importance(kind, p, n, &SamplingNode::new(kind, &node, 0));
        assert!(
            imp.is_finite() && imp >= 0.0,
            "case {case}: importance {imp}"
        );
        if contributes {
            lit += 1;
            assert!(
                imp > 0.0,
                "case {case}: {kind:?} cluster {node:?} lights ({p}, {n}) but has importance 0"
            );
        }
    }
    assert!(lit > 30_000, "{lit} cases lit");
}

#[test]
fn descents_draw_each_light_with_the_probability_the_traversal_gives() {
    let lights = lights();
    let sampler = BvhLightSampler::new(&LightTrees::build(&lights, 1, 1));
    let at = sampler.at(
        Vec3::new(0.5, -0.2, 0.1),
        Vec3::new(0.2, 1.0, 0.1).normalize(),
    );
    let (reached, dead) = at.light_probabilities();
    assert!(
        reached.len() > 40 && dead < 0.5,
        "{} lights, dead ends {dead}",
        reached.len()
    );
    let offset = |kind| match kind {
        LightKind::Omni => 0,
        LightKind::Oriented => lights.omni.len(),
        LightKind::Directional => lights.omni.len() + lights.oriented.len(),
    };
    let mut p = vec![0.0; lights.len()];
    for l in &reached {
        p[offset(l.kind) + l.index as usize] = l.p;
    }
    // Random numbers on a uniform grid: each light's interval of [0, 1) (of length p)
    // holds p * m of them, give or take one.
    let m = 200_000;
    let mut count = vec![0u32; lights.len()];
    let mut dead_count = 0;
    for j in 0..m {
        match at.sample((j as f64 + 0.5) / m as f64) {
            Some(l) => {
                let flat = offset(l.kind) + l.index as usize;
                assert_eq!(l.p, p[flat], "the descent's probability is the traversal's");
                count[flat] += 1;
            }
            None => dead_count += 1,
        }
    }
    for (flat, (&c, &q)) in count.iter().zip(&p).enumerate() {
        assert!(
            (c as f64 - q * m as f64).abs() <= 2.0,
            "light {flat}: {c} of {m} draws for probability {q}"
        );
    }
    assert!((dead_count as f64 - dead * m as f64).abs() <= 2.0 * reached.len() as f64);
    assert!((p.iter().sum::<f64>() + dead - 1.0).abs() < 1e-12);
}

#[test]
fn a_lights_probability_is_the_one_its_descents_give() {
    let lights = lights();
    let sampler = BvhLightSampler::new(&LightTrees::build(&lights, 1, 1));
    for (p, n) in [
        (Vec3::new(0.5, -0.2, 0.1), Vec3::new(0.2, 1.0, 0.1)),
        (Vec3::new(-3.0, 2.0, 4.0), Vec3::new(-1.0, 0.0, 0.3)),
        (Vec3::new(8.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0)),
    ] {
        let at = sampler.at(p, n.normalize());
        let (reached, _) = at.light_probabilities();
        let mut left = [
            vec![true; lights.omni.len()],
            vec![true; lights.oriented.len()],
            vec![true; lights.directional.len()],
        ];
        for l in &reached {
            let q = at.probability(l.kind, l.index);
            assert!(
                (q - l.p).abs() <= 1e-12 * l.p,
                "{:?} {}: {q} against the traversal's {}",
                l.kind,
                l.index,
                l.p
            );
            left[l.kind as usize][l.index as usize] = false;
        }
        // A light no descent reaches (behind the receiver, or below a dead end) has none.
        let mut unreached = 0;
        let kinds = [LightKind::Omni, LightKind::Oriented, LightKind::Directional];
        for (kind, left) in kinds.into_iter().zip(&left) {
            for (index, _) in left.iter().enumerate().filter(|l| *l.1) {
                assert_eq!(at.probability(kind, index as u32), 0.0);
                unreached += 1;
            }
        }
        assert!(
            unreached > 0 && reached.len() > 10,
            "{} reached, {unreached} not",
            reached.len()
        );
    }
}

/// The importance as it was computed before the descent's importances were taken to SIMD
/// lanes and fractions (commit 9f4e4b0): unit directions by division, five square roots,
/// from the tree's node itself. The reference the present form must agree with.
fn reference_importance(kind: LightKind, p: Vec3, n: Vec3, node: &Node) -> f64 {
    let sin_of = |c: f32| (1.0 - c * c).max(0.0).sqrt();
    let cos_sub =
        |sa: f32, ca: f32, sb: f32, cb: f32| if ca > cb { 1.0 } else { ca * cb + sa * sb };
    let sin_sub =
        |sa: f32, ca: f32, sb: f32, cb: f32| if ca > cb { 0.0 } else { sa * cb - ca * sb };
    let intensity = luminance(node.intensity).max(0.0) as f64;
    if intensity == 0.0 {
        return 0.0;
    }
    let centre = node.bbox.centre();
    let r2 = 0.25 * node.bbox.diagonal_squared();
    let toward = match kind {
        LightKind::Directional => -centre,
        LightKind::Omni | LightKind::Oriented => centre - p,
    };
    let length2 = toward.length_squared();
    let r2p = r2 * (1.0 + SPHERE_PAD);
    let (sin_b, cos_b) = if r2p == 0.0 {
        (0.0, 1.0)
    } else if length2 > r2p {
        ((r2p / length2).sqrt(), (1.0 - r2p / length2).sqrt())
    } else {
        (0.0, -1.0)
    };
    let wi = if length2 > 0.0 {
        toward / length2.sqrt()
    } else {
        Vec3::ZERO
    };
    let cos_i = n.dot(wi);
    let cos_i = cos_sub(sin_of(cos_i), cos_i, sin_b, cos_b);
    if cos_i <= 0.0 {
        return 0.0;
    }
    let emitter = if kind == LightKind::Oriented {
        let (sin_o, cos_o) = node.cone.half_angle.sin_cos();
        let cos_w = node.cone.axis.dot(-wi);
        let sin_w = sin_of(cos_w);
        let cos_x = cos_sub(sin_w, cos_w, sin_o, cos_o);
        let sin_x = sin_sub(sin_w, cos_w, sin_o, cos_o);
        let cos_p = cos_sub(sin_x, cos_x, sin_b, cos_b);
        if cos_p <= 0.0 {
            return 0.0;
        }
        cos_p as f64
    } else {
        1.0
    };
    let d2 = match kind {
        LightKind::Directional => 1.0,
        _ => (length2.max(r2.max(node.clamp_distance_squared)) as f64).max(f64::MIN_POSITIVE),
    };
    intensity * emitter * cos_i as f64 / d2
}

#[test]
fn the_importance_is_zero_only_where_the_reference_is_and_agrees_with_it() {
    let mut rng = Rng::new(5, Stream::Camera, &[0x1d]);
    let mut f = || rng.next_f32();
    let v = |f: &mut dyn FnMut() -> f32| Vec3::new(f(), f(), f()) - 0.5;
    let (mut positive, mut far_off) = (0, 0);
    let cases = 200_000;
    for case in 0..cases {
        let kind = [LightKind::Omni, LightKind::Oriented, LightKind::Directional][case % 3];
        // Boxes from points to wide, cones from a direction to the sphere, receivers near,
        // far and inside; sometimes no clamp distance, sometimes a point cluster.
        let scale = 10f32.powf(4.0 * f() - 2.0);
        let a = v(&mut f) * 4.0;
        let b = if f() < 0.1 { a } else { a + v(&mut f) * scale };
        let axis = v(&mut f).normalize_or(Vec3::Z);
        let node = Node {
            intensity: Vec3::new(f(), f(), f()) * 10f32.powf(6.0 * f() - 3.0),
            bbox: Aabb::point(a).union(Aabb::point(b)),
            cone: Cone {
                axis,
                half_angle: std::f32::consts::PI * f() * f(),
            },
            children: None,
            clamp_distance_squared: if f() < 0.5 { 0.0 } else { f() * f() },
        };
        let p = if f() < 0.1 {
            (a + b) * 0.5
        } else {
            v(&mut f) * 8.0
        };
        let n = v(&mut f).normalize_or(Vec3::Y);
        let reference = reference_importance(kind, p, n, &node);
        let imp = importance(kind, p, n, &SamplingNode::new(kind, &node, LEAF));
        assert!(imp.is_finite() && imp >= 0.0, "case {case}: {imp}");
        // Unbiasedness: no cluster the reference gives a chance loses it.
        assert!(
            reference == 0.0 || imp > 0.0,
            "case {case}: {kind:?} {node:?} at ({p}, {n}): reference {reference}, importance 0"
        );
        if reference > 0.0 {
            positive += 1;
            if (imp / reference - 1.0).abs() > 1e-3 {
                far_off += 1;
            }
        }
    }
    // The same formula rounded otherwise: apart from the grazing cases where a lowered
    // cosine cancels to nearly 0, the same values.
    assert!(
        positive > cases / 4,
        "{positive} cases of positive importance"
    );
    assert!(
        far_off * 1000 < positive,
        "{far_off} of {positive} differ by more than 0.1%"
    );
}

#[test]
fn a_receiver_without_a_normal_reaches_every_light_that_shines_toward_it() {
    // A scattering point in a medium (n = 0) has no cosine: every omni and directional light
    // lights it, and every oriented light whose front faces it.
    let lights = lights();
    let sampler = BvhLightSampler::new(&LightTrees::build(&lights, 1, 1));
    let p = Vec3::new(0.5, -0.2, 0.1);
    let at = sampler.at(p, Vec3::ZERO);
    let (reached, dead) = at.light_probabilities();
    let count = |kind| reached.iter().filter(|l| l.kind == kind).count();
    assert_eq!(count(LightKind::Omni), lights.omni.len());
    assert_eq!(count(LightKind::Directional), lights.directional.len());
    let facing = lights
        .oriented
        .iter()
        .filter(|l| l.normal.dot(p - l.position) > 0.0)
        .count();
    assert_eq!(count(LightKind::Oriented), facing);
    assert!((reached.iter().map(|l| l.p).sum::<f64>() + dead - 1.0).abs() < 1e-12);
}
