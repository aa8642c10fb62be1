//! The light-tree sampler's tests.
use super::*;
use crate::lights::{DirectionalLight, LightSet, OmniLight, OrientedLight};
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
