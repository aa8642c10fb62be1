//! `light-bvh`: Monte Carlo with the light trees traversed stochastically by importance, after
//! Conty Estevez and Kulla, "Importance sampling of many lights with adaptive tree splitting"
//! (Proc. ACM Comput. Graph. Interact. Tech. 1(2), 2018), and pbrt-v4's `BVHLightSampler`
//! (Pharr, Jakob and Humphreys, Physically Based Rendering, 4th edition, section 12.6).
//!
//! Each of the N samples of a shading point picks one of our per-type light trees in proportion
//! to the importance of its root, then walks from the root to a leaf, entering each child with
//! probability proportional to its importance; the leaf's light gets one shadow ray and the
//! estimate f / (N p), f = M * G * V * I and p the product of the choices' probabilities.
//!
//! The importance of a cluster at a shading point p with unit normal n ([`importance`]) is
//! pbrt-v4's `LightBounds::Importance` for our light types:
//! `lum(I) * cos(theta_p) * cos(theta_i') / d^2`, with
//! - I the cluster's total intensity (W/sr; W/m^2 for directional lights);
//! - theta_b the angular radius of the cluster's bounding sphere (centre of its box, radius
//!   half its diagonal, padded by a relative 1e-4) seen from p, the whole sphere of
//!   directions from inside it;
//! - theta_i' = max(0, theta_i - theta_b), theta_i the angle from n to the direction toward
//!   the box's centre: no light of the cluster is closer to the normal;
//! - for oriented lights theta_p = max(0, theta_w - theta_o - theta_b), theta_w the angle
//!   from the axis of the cluster's cone of normals to the direction from the centre toward p
//!   and theta_o the cone's half-angle, and the importance is 0 when theta_p >= 90 degrees (a
//!   cosine emitter emits into its hemisphere); cos(theta_p) = 1 for omni lights;
//! - d^2 the squared distance to the box's centre, but at least the squared half diagonal
//!   (a receiver inside or near a large cluster does not blow it up) and at least the
//!   cluster's VPL clamp distance squared; directional lights: d = 1, and their box of travel
//!   directions takes the place of positions, seen from the origin.
//!
//! For one light this is exactly lum(I) cos(emitter) cos(receiver) / d^2, its diffuse
//! unoccluded contribution up to the constant albedo / pi. As in pbrt-v4 the BRDF is left
//! out: glossy lobes are not importance-sampled, only the cosine.
//!
//! Unbiasedness: every light of a cluster lies in its bounding sphere, so its direction from p
//! is within theta_b of the centre's, and every emitter normal is within theta_o of the cone's
//! axis: the angles bound the cluster's lights' angles from below, so a cluster holding a
//! light with non-zero M * G * I has positive importance, every such light is reached with
//! p > 0, and the expectation of f / p is the exact sum (the unit tests check the positivity
//! on random clusters, and that the descents draw each light with exactly the probability
//! the traversal gives). `tests/baselines.rs` checks that the probabilities of the leaves and
//! of the dead ends (both children of importance 0: no light there can contribute, and the
//! sample traces no shadow ray) sum to 1 and that every light with non-zero M * G has p > 0.
//!
//! Simplifications, named: no adaptive tree splitting (Conty Estevez and Kulla's splitting of
//! a sample into several down clusters whose estimate is uncertain), and the directional
//! lights are one more tree chosen by importance rather than pbrt-v4's separate
//! infinite-light probability. One random number per sample, rescaled after each
//! choice as pbrt-v4 does, in f64 so that deep trees keep about 53 bits to choose with; the N
//! numbers are stratified ((j + xi_j) / N).

use glam::Vec3;

use super::Counters;
use super::batch::ShadowBatch;
use super::integrator::{Integrator, SampleKey};
use super::power::weigh;
use super::shading::{ShadingPoint, intensity};
use crate::color::luminance;
use crate::embree;
use crate::lights::LightSet;
use crate::lighttree::{LightKind, LightTree, LightTrees, Node};
use crate::sampling::{Rng, Stream};

/// The largest f64 below 1: where a rescaled random number is clamped.
const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

/// Relative growth of a cluster's bounding sphere, so that float rounding in the angles never
/// makes a cluster that can contribute look as if it cannot.
const SPHERE_PAD: f32 = 1e-4;

/// cos(max(0, a - b)) from the sines and cosines of angles a and b in [0, pi] (pbrt-v4's
/// `CosSubClamped`).
fn cos_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a - b)), as [`cos_sub_clamped`].
fn sin_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

/// sin of the angle whose cosine is `cos`.
fn sin_of(cos: f32) -> f32 {
    (1.0 - cos * cos).max(0.0).sqrt()
}

/// The sine and cosine of the half-angle of the cone from a point at squared distance `d2`
/// that holds a sphere of squared radius `r2` (padded): the whole sphere of directions,
/// (0, -1), from inside it.
fn subtended(d2: f32, r2: f32) -> (f32, f32) {
    let r2 = r2 * (1.0 + SPHERE_PAD);
    if r2 == 0.0 {
        (0.0, 1.0)
    } else if d2 > r2 {
        let sin2 = r2 / d2;
        (sin2.sqrt(), (1.0 - sin2).sqrt())
    } else {
        (0.0, -1.0)
    }
}

/// The importance of cluster `node` of a tree of `kind` lights at the shading point at `p`
/// with unit normal `n` (turned to the viewer): the module documentation gives the formula.
/// Luminous intensity times cosines over a squared distance (scene units); 0 only when no
/// light of the cluster can light the point.
pub fn importance(kind: LightKind, p: Vec3, n: Vec3, node: &Node) -> f64 {
    let intensity = luminance(node.intensity).max(0.0) as f64;
    if intensity == 0.0 {
        return 0.0;
    }
    let r2 = 0.25 * node.bbox.diagonal_squared();
    // From the point toward the cluster's centre.
    let toward = match kind {
        // The box holds travel directions: the lights are seen along their negation.
        LightKind::Directional => -node.bbox.centre(),
        LightKind::Omni | LightKind::Oriented => node.bbox.centre() - p,
    };
    let length2 = toward.length_squared();
    let (sin_b, cos_b) = subtended(length2, r2);
    // The receiver's cosine, lowered by the cluster's angular radius theta_b.
    let wi = if length2 > 0.0 {
        toward / length2.sqrt()
    } else {
        Vec3::ZERO
    };
    let cos_i = n.dot(wi);
    let cos_i = cos_sub_clamped(sin_of(cos_i), cos_i, sin_b, cos_b);
    if cos_i <= 0.0 {
        return 0.0;
    }
    let emitter = match kind {
        LightKind::Oriented => {
            // The emitters' cosine toward the point: the angle from the cone's axis to the
            // direction toward the point, lowered by the cone's half-angle theta_o, then by
            // theta_b; a cosine emitter emits up to 90 degrees.
            let cos_w = node.cone.axis.dot(-wi);
            let (sin_o, cos_o) = node.cone.half_angle.sin_cos();
            let (sin_w, cos_w) = (sin_of(cos_w), cos_w);
            let cos_x = cos_sub_clamped(sin_w, cos_w, sin_o, cos_o);
            let sin_x = sin_sub_clamped(sin_w, cos_w, sin_o, cos_o);
            let cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
            if cos_p <= 0.0 {
                return 0.0;
            }
            cos_p as f64
        }
        _ => 1.0,
    };
    let d2 = match kind {
        LightKind::Directional => 1.0,
        _ => (length2.max(r2).max(node.clamp_distance_squared) as f64).max(f64::MIN_POSITIVE),
    };
    intensity * emitter * cos_i as f64 / d2
}

/// Monte Carlo by stochastic descents of the light trees.
pub struct LightBvh<'a> {
    /// The lights the trees index.
    pub lights: &'a LightSet,
    /// One tree per light type present.
    pub trees: &'a LightTrees,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
    /// Descents (lights sampled) per shading point, N >= 1.
    pub samples: u32,
    /// The seed of the descents.
    pub seed: u64,
}

/// The probabilities of entering each child of `node`, or `None` when neither child can
/// contribute (a dead end: the parent's looser bound was positive, the children's are 0).
fn split(tree: &LightTree, node: &Node, sp: &ShadingPoint) -> Option<([u32; 2], [f64; 2])> {
    let children = node.children?;
    let [a, b] = children.map(|c| importance(tree.kind, sp.p, sp.n, &tree.nodes[c as usize]));
    let sum = a + b;
    (sum > 0.0).then_some((children, [a / sum, b / sum]))
}

impl LightBvh<'_> {
    fn by_index(&self) -> [Option<&LightTree>; 3] {
        [
            self.trees.omni.as_ref(),
            self.trees.oriented.as_ref(),
            self.trees.directional.as_ref(),
        ]
    }

    /// Root importances of the three trees (0 for a missing tree) and their sum.
    fn roots(&self, sp: &ShadingPoint) -> ([f64; 3], f64) {
        let r = self.by_index().map(|t| {
            t.map_or(0.0, |t| {
                importance(t.kind, sp.p, sp.n, &t.nodes[t.root() as usize])
            })
        });
        (r, r.iter().sum())
    }

    /// One descent with random number `u` in [0, 1): the light reached and its probability,
    /// or `None` at a dead end. Counts the nodes whose importance it computed.
    fn descend(
        &self,
        sp: &ShadingPoint,
        roots: ([f64; 3], f64),
        mut u: f64,
        visited: &mut u64,
    ) -> Option<(LightKind, u32, f64)> {
        let (r, total) = roots;
        // The tree: the first whose cumulative importance exceeds u * total (the last with
        // importance, should rounding put u * total past the end).
        let target = u * total;
        let (mut chosen, mut below, mut cumulative) = (0, 0.0, 0.0);
        for (t, &ri) in r.iter().enumerate() {
            if ri <= 0.0 {
                continue;
            }
            (chosen, below) = (t, cumulative);
            cumulative += ri;
            if target < cumulative {
                break;
            }
        }
        let tree = self.by_index()[chosen].expect("a tree of positive importance exists");
        let mut p = r[chosen] / total;
        u = ((target - below) / r[chosen]).clamp(0.0, ONE_MINUS_EPSILON);
        let mut index = tree.root();
        while tree.nodes[index as usize].children.is_some() {
            *visited += 2;
            let ([a, b], [pa, pb]) = split(tree, &tree.nodes[index as usize], sp)?;
            if u < pa {
                (index, p, u) = (a, p * pa, u / pa);
            } else {
                (index, p, u) = (b, p * pb, (u - pa) / pb);
            }
            u = u.clamp(0.0, ONE_MINUS_EPSILON);
        }
        // Leaf i is light i.
        Some((tree.kind, index, p))
    }

    /// Every light the descents at `sp` can reach with its probability, by the same choices
    /// the renderer makes, and the total probability of the dead ends: the two sum to 1
    /// unless no tree has importance (then both are empty or 0). For tests and analysis.
    pub fn light_probabilities(&self, sp: &ShadingPoint) -> (Vec<(LightKind, u32, f64)>, f64) {
        let (r, total) = self.roots(sp);
        let (mut lights, mut dead) = (Vec::new(), 0.0);
        if total <= 0.0 {
            return (lights, dead);
        }
        for (tree, &ri) in self.by_index().into_iter().zip(&r) {
            let Some(tree) = tree.filter(|_| ri > 0.0) else {
                continue;
            };
            let mut stack = vec![(tree.root(), ri / total)];
            while let Some((index, p)) = stack.pop() {
                let node = &tree.nodes[index as usize];
                if node.children.is_none() {
                    lights.push((tree.kind, index, p));
                    continue;
                }
                match split(tree, node, sp) {
                    Some(([a, b], [pa, pb])) => {
                        stack.extend([(a, p * pa), (b, p * pb)].into_iter().filter(|c| c.1 > 0.0))
                    }
                    None => dead += p,
                }
            }
        }
        (lights, dead)
    }
}

impl Integrator for LightBvh<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let n = self.samples;
        let roots = self.roots(sp);
        let mut visited = self.trees.iter().count() as u64;
        let mut rng = Rng::new(self.seed, Stream::LightBvh, &[key.pixel, key.sample as u64]);
        let radiance = ShadowBatch::with(|batch| {
            if roots.1 > 0.0 {
                for j in 0..n {
                    let u = (j as f64 + rng.next_f64()) / n as f64;
                    let Some((kind, index, p)) = self.descend(sp, roots, u, &mut visited) else {
                        continue;
                    };
                    if let Some(t) = sp.term(self.lights, kind, index) {
                        counters.shadow_rays += 1;
                        let i = intensity(self.lights, kind, index);
                        let (value, clamped) = weigh(t.mg, t.clamped, i, n as f64 * p);
                        batch.push(self.rays, value, clamped, t.ray);
                    }
                }
            }
            let (sum, clamped) = batch.finish(self.rays);
            counters.clamped_luminance += clamped;
            sum
        });
        counters.record_cut(n as u64, visited, false);
        radiance
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::lights::{DirectionalLight, OmniLight, OrientedLight};
    use crate::scene::{Lobe, Material};

    /// Lights of all three types around the origin, some behind the shading point's surface.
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
        let material = Material::diffuse("m", Vec3::splat(0.5));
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
                bbox: crate::math::Aabb::EMPTY,
                cone: crate::math::Cone::of(unit(&mut f)),
                children: Some([0, 0]),
                clamp_distance_squared: if f() < 0.5 { 0.0 } else { f() * f() },
            };
            let mut set = LightSet::default();
            let axis = unit(&mut f);
            for i in 0..count {
                let position = centre + (Vec3::new(f(), f(), f()) - 0.5) * spread;
                let intensity = Vec3::new(f(), f(), f());
                let normal = (axis + unit(&mut f) * f() * 2.0).normalize_or(axis);
                let direction = (axis + unit(&mut f) * spread).normalize_or(axis);
                let at = match kind {
                    LightKind::Omni => {
                        set.omni.push(OmniLight {
                            position,
                            intensity,
                        });
                        position
                    }
                    LightKind::Oriented => {
                        let clamp_distance_squared = node.clamp_distance_squared;
                        set.oriented.push(OrientedLight {
                            position,
                            normal,
                            intensity,
                            clamp_distance_squared,
                        });
                        if i == 0 {
                            node.cone = crate::math::Cone::of(normal);
                        }
                        node.cone = node.cone.union(crate::math::Cone::of(normal));
                        position
                    }
                    LightKind::Directional => {
                        set.directional.push(DirectionalLight {
                            direction,
                            intensity,
                        });
                        direction
                    }
                };
                node.intensity += intensity;
                node.bbox = node.bbox.union(crate::math::Aabb::point(at));
            }
            let p = if f() < 0.2 {
                centre
            } else {
                (Vec3::new(f(), f(), f()) - 0.5) * 8.0
            };
            let sp = ShadingPoint {
                p,
                n: unit(&mut f),
                wo: unit(&mut f),
                kd: Vec3::splat(0.5),
                emission: Vec3::ZERO,
                material: &material,
                front: true,
                time: 0.0,
                tint: Vec3::ONE,
                medium: None,
                volume: false,
            };
            let mut contributes = false;
            sp.for_each_term(&set, |_, t, i| {
                contributes |= (t.mg * i).max_element() > 0.0
            });
            let imp = importance(kind, sp.p, sp.n, &node);
            assert!(
                imp.is_finite() && imp >= 0.0,
                "case {case}: importance {imp}"
            );
            if contributes {
                lit += 1;
                assert!(
                    imp > 0.0,
                    "case {case}: {kind:?} cluster {node:?} lights {sp:?} but has importance 0"
                );
            }
        }
        assert!(lit > 30_000, "{lit} cases lit");
    }

    #[test]
    fn descents_draw_each_light_with_the_probability_the_traversal_gives() {
        let lights = lights();
        let trees = LightTrees::build(&lights, 1, 1);
        let device = Arc::new(embree::Device::new(1).unwrap());
        let rays = embree::Scene::new(device, &[], &[], &[]).unwrap();
        let bvh = LightBvh {
            lights: &lights,
            trees: &trees,
            rays: &rays,
            samples: 1,
            seed: 1,
        };
        let glossy = Material {
            lobe: Lobe::Phong {
                ks: Vec3::splat(0.3),
                exponent: 20.0,
            },
            ..Material::diffuse("m", Vec3::splat(0.5))
        };
        let sp = ShadingPoint {
            p: Vec3::new(0.5, -0.2, 0.1),
            n: Vec3::new(0.2, 1.0, 0.1).normalize(),
            wo: Vec3::new(-0.3, 1.0, 0.4).normalize(),
            kd: Vec3::splat(0.5),
            emission: Vec3::ZERO,
            material: &glossy,
            front: true,
            time: 0.0,
            tint: Vec3::ONE,
            medium: None,
            volume: false,
        };
        let (reached, dead) = bvh.light_probabilities(&sp);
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
        for &(kind, index, q) in &reached {
            p[offset(kind) + index as usize] = q;
        }
        // Random numbers on a uniform grid: each light's interval of [0, 1) (of length p)
        // holds p * m of them, give or take one.
        let m = 200_000;
        let mut visited = 0;
        let roots = bvh.roots(&sp);
        let mut count = vec![0u32; lights.len()];
        let mut dead_count = 0;
        for j in 0..m {
            match bvh.descend(&sp, roots, (j as f64 + 0.5) / m as f64, &mut visited) {
                Some((kind, index, q)) => {
                    let flat = offset(kind) + index as usize;
                    assert_eq!(q, p[flat], "the descent's probability is the traversal's");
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
}
