//! The light trees as a light sampler: stochastic descents by importance, after Conty Estevez
//! and Kulla, "Importance sampling of many lights with adaptive tree splitting" (Proc. ACM
//! Comput. Graph. Interact. Tech. 1(2), 2018), and pbrt-v4's `BVHLightSampler` (Pharr, Jakob
//! and Humphreys, Physically Based Rendering, 4th edition, section 12.6.3).
//!
//! A draw picks one of the per-type trees in proportion to the importance of its root, then
//! walks from the root to a leaf, entering each child with probability proportional to its
//! importance; p is the product of the choices' probabilities.
//!
//! The importance of a cluster at a receiver p with unit normal n ([`importance`]) is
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
//! light with non-zero M * G * I has positive importance and every such light is reached with
//! p > 0 (the unit tests check the positivity on random clusters, and that the descents draw
//! each light with exactly the probability the traversal gives). A descent can end at a dead
//! end: both children of importance 0 although the parent's looser bound was positive; no
//! light there can contribute, and the draw gives no light.
//!
//! Cost: what a node's importance needs and does not depend on the receiver (its box's centre
//! and squared half diagonal, the sine and cosine of its cone's half-angle, its intensity's
//! luminance) is computed once, into a 48-byte [`SamplingNode`], and the two children of a
//! cluster sit side by side in depth-first order (as pbrt-v4's `LightBVHNode`s and the cut's
//! packed trees), so that a step of a descent reads one record of 96 bytes and evaluates
//! the two importances with no trigonometry; each step is then a few square roots and
//! divisions. The values are the bits the same formula gives on the tree's nodes.
//!
//! Simplifications, named: no adaptive tree splitting (Conty Estevez and Kulla's splitting of
//! a sample into several down clusters whose estimate is uncertain), and the directional
//! lights are one more tree chosen by importance rather than pbrt-v4's separate
//! infinite-light probability. One random number per draw, rescaled after each choice as
//! pbrt-v4 does, in f64 so that deep trees keep about 53 bits to choose with.

use std::cell::Cell;

use glam::Vec3;

use super::tree::{LightTree, LightTrees, Node};
use crate::color::luminance;
use crate::lights::{LightKind, LightSampler, SampledLight};

/// The largest f64 below 1: where a rescaled random number is clamped.
const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

/// Relative growth of a cluster's bounding sphere, so that float rounding in the angles never
/// makes a cluster that can contribute look as if it cannot.
const SPHERE_PAD: f32 = 1e-4;

/// [`SamplingNode::next`] of a leaf: this bit and the light's index.
const LEAF: u32 = 1 << 31;

/// What the importance of one node needs, receiver-independent parts computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SamplingNode {
    /// The centre of the box of positions; for directional lights the negated centre of the
    /// box of travel directions (the direction toward the lights, seen from the origin).
    centre: Vec3,
    /// The squared radius of the bounding sphere: a quarter of the box's squared diagonal.
    r2: f32,
    /// The axis of the cone of normals (oriented lights).
    axis: Vec3,
    /// Sine of the cone's half-angle.
    sin_o: f32,
    /// Cosine of the cone's half-angle.
    cos_o: f32,
    /// Luminance of the total intensity, at least 0.
    intensity: f32,
    /// The smallest squared distance the importance divides by: `r2` and the clamp
    /// distance squared, whichever is larger.
    d2_min: f32,
    /// A cluster: the index of its children's pair; a leaf: [`LEAF`] | its light's index.
    next: u32,
}

impl SamplingNode {
    /// The sampling form of `node` of a tree of `kind` lights, `next` as [`Self::next`].
    fn new(kind: LightKind, node: &Node, next: u32) -> SamplingNode {
        let centre = node.bbox.centre();
        let r2 = 0.25 * node.bbox.diagonal_squared();
        let (sin_o, cos_o) = node.cone.half_angle.sin_cos();
        SamplingNode {
            centre: match kind {
                LightKind::Directional => -centre,
                LightKind::Omni | LightKind::Oriented => centre,
            },
            r2,
            axis: node.cone.axis,
            sin_o,
            cos_o,
            intensity: luminance(node.intensity).max(0.0),
            d2_min: r2.max(node.clamp_distance_squared),
            next,
        }
    }
}

/// cos(max(0, a - b)) from the sines and cosines of angles a and b in [0, pi] (pbrt-v4's
/// `CosSubClamped`).
#[inline(always)]
fn cos_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a - b)), as [`cos_sub_clamped`].
#[inline(always)]
fn sin_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

/// sin of the angle whose cosine is `cos`.
#[inline(always)]
fn sin_of(cos: f32) -> f32 {
    (1.0 - cos * cos).max(0.0).sqrt()
}

/// The sine and cosine of the half-angle of the cone from a point at squared distance `d2`
/// that holds a sphere of squared radius `r2` (padded): the whole sphere of directions,
/// (0, -1), from inside it.
#[inline(always)]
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

/// The importance of `node` of a tree of `kind` lights at the receiver at `p` with unit
/// normal `n` (turned to the viewer): the module documentation gives the formula. Luminous
/// intensity times cosines over a squared distance (scene units); 0 only when no light of the
/// cluster can light the point. Inlined into the descent, where `kind` is a constant.
#[inline(always)]
fn importance(kind: LightKind, p: Vec3, n: Vec3, node: &SamplingNode) -> f64 {
    let intensity = node.intensity as f64;
    if intensity == 0.0 {
        return 0.0;
    }
    // From the point toward the cluster's centre.
    let toward = match kind {
        LightKind::Directional => node.centre,
        LightKind::Omni | LightKind::Oriented => node.centre - p,
    };
    let length2 = toward.length_squared();
    let (sin_b, cos_b) = subtended(length2, node.r2);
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
            let cos_w = node.axis.dot(-wi);
            let (sin_w, cos_w) = (sin_of(cos_w), cos_w);
            let cos_x = cos_sub_clamped(sin_w, cos_w, node.sin_o, node.cos_o);
            let sin_x = sin_sub_clamped(sin_w, cos_w, node.sin_o, node.cos_o);
            let cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
            if cos_p <= 0.0 {
                return 0.0;
            }
            cos_p as f64
        }
        LightKind::Omni | LightKind::Directional => 1.0,
    };
    let d2 = match kind {
        LightKind::Directional => 1.0,
        _ => (length2.max(node.d2_min) as f64).max(f64::MIN_POSITIVE),
    };
    intensity * emitter * cos_i as f64 / d2
}

/// One tree in sampling form: the root, and the two children of every cluster side by side
/// in depth-first order.
#[derive(Clone, Debug)]
struct SamplingTree {
    kind: LightKind,
    root: SamplingNode,
    pairs: Vec<[SamplingNode; 2]>,
}

impl SamplingTree {
    fn new(tree: &LightTree) -> SamplingTree {
        let nodes = &tree.nodes;
        // Depth-first (pre-order) pair slots of the clusters: a cluster's first child's
        // subtree follows it, then its second's.
        let mut slot = vec![u32::MAX; nodes.len()];
        let mut order = Vec::new();
        let mut stack = vec![tree.root()];
        while let Some(c) = stack.pop() {
            if let Some([a, b]) = nodes[c as usize].children {
                slot[c as usize] = order.len() as u32;
                order.push(c);
                stack.push(b);
                stack.push(a);
            }
        }
        let pack = |i: u32| {
            let node = &nodes[i as usize];
            // Leaf i is light i.
            let next = if node.children.is_some() {
                slot[i as usize]
            } else {
                LEAF | i
            };
            SamplingNode::new(tree.kind, node, next)
        };
        let pairs = order
            .iter()
            .map(|&c| {
                let [a, b] = nodes[c as usize].children.expect("clusters have children");
                [pack(a), pack(b)]
            })
            .collect();
        SamplingTree {
            kind: tree.kind,
            root: pack(tree.root()),
            pairs,
        }
    }

    /// The importances at (`p`, `n`) of the children of `node` (a cluster; a leaf has none:
    /// zeros), `kind` the tree's.
    #[inline(always)]
    fn importances(&self, kind: LightKind, node: &SamplingNode, p: Vec3, n: Vec3) -> [f64; 2] {
        if node.next & LEAF != 0 {
            return [0.0; 2];
        }
        let children = &self.pairs[node.next as usize];
        [
            importance(kind, p, n, &children[0]),
            importance(kind, p, n, &children[1]),
        ]
    }

    /// The descent from the root with `u` in [0, 1), `p_root` the probability of this tree:
    /// the light reached and its probability, or `None` at a dead end (both children of
    /// importance 0). Adds the nodes whose importance it computed to `visited`.
    ///
    /// The cost is the importances' square roots and divisions, not memory or the choice:
    /// computing the next level's importances ahead of each choice (so that they would not
    /// wait on its unpredictable branch) measured 1.4x slower, for the two importances more.
    #[inline(always)]
    fn descend(
        &self,
        kind: LightKind,
        p: Vec3,
        n: Vec3,
        mut u: f64,
        p_root: f64,
        visited: &mut u64,
    ) -> Option<SampledLight> {
        let (mut node, mut prob) = (&self.root, p_root);
        while node.next & LEAF == 0 {
            *visited += 2;
            let [a, b] = self.importances(kind, node, p, n);
            let sum = a + b;
            if sum.is_nan() || sum <= 0.0 {
                return None;
            }
            let (pa, pb) = (a / sum, b / sum);
            let children = &self.pairs[node.next as usize];
            if u < pa {
                (node, prob, u) = (&children[0], prob * pa, u / pa);
            } else {
                (node, prob, u) = (&children[1], prob * pb, (u - pa) / pb);
            }
            u = u.clamp(0.0, ONE_MINUS_EPSILON);
        }
        Some(SampledLight {
            kind,
            index: node.next & !LEAF,
            p: prob,
        })
    }
}

/// The light trees as a [`LightSampler`] (after [`BvhLightSampler::at`] a receiver): pbrt-v4's
/// `BVHLightSampler` over our per-type trees.
#[derive(Clone, Debug)]
pub struct BvhLightSampler {
    /// Omni, oriented and directional, in [`LightKind`] order; a type without lights has none.
    trees: [Option<SamplingTree>; 3],
}

impl BvhLightSampler {
    /// The sampler over `trees`.
    pub fn new(trees: &LightTrees) -> BvhLightSampler {
        let pack = |t: &Option<LightTree>| t.as_ref().map(SamplingTree::new);
        BvhLightSampler {
            trees: [
                pack(&trees.omni),
                pack(&trees.oriented),
                pack(&trees.directional),
            ],
        }
    }

    /// The sampler for the receiver at `p` with unit normal `n` (turned to the viewer): the
    /// roots' importances computed once for all its draws.
    pub fn at(&self, p: Vec3, n: Vec3) -> BvhAt<'_> {
        let roots = self.trees.each_ref().map(|t| {
            t.as_ref()
                .map_or(0.0, |t| importance(t.kind, p, n, &t.root))
        });
        BvhAt {
            sampler: self,
            p,
            n,
            total: roots.iter().sum(),
            roots,
            visited: Cell::new(self.trees.iter().flatten().count() as u64),
        }
    }
}

/// The tree sampler at one receiver.
#[derive(Debug)]
pub struct BvhAt<'s> {
    sampler: &'s BvhLightSampler,
    p: Vec3,
    n: Vec3,
    /// The roots' importances (0 for a missing tree) and their sum.
    roots: [f64; 3],
    total: f64,
    /// Nodes whose importance was computed, the roots included.
    visited: Cell<u64>,
}

impl BvhAt<'_> {
    /// The nodes whose importance this receiver's draws computed so far, the roots included.
    pub fn visited(&self) -> u64 {
        self.visited.get()
    }

    /// Every light the descents can reach with its probability, by the same choices the
    /// draws make, and the total probability of the dead ends: the two sum to 1 unless no
    /// tree has importance (then both are empty or 0). For tests and analysis.
    pub fn light_probabilities(&self) -> (Vec<SampledLight>, f64) {
        let (mut lights, mut dead) = (Vec::new(), 0.0);
        if self.total <= 0.0 {
            return (lights, dead);
        }
        for (tree, &ri) in self.sampler.trees.iter().zip(&self.roots) {
            let Some(tree) = tree.as_ref().filter(|_| ri > 0.0) else {
                continue;
            };
            let mut stack = vec![(tree.root, ri / self.total)];
            while let Some((node, p)) = stack.pop() {
                if node.next & LEAF != 0 {
                    lights.push(SampledLight {
                        kind: tree.kind,
                        index: node.next & !LEAF,
                        p,
                    });
                    continue;
                }
                let [a, b] = tree.importances(tree.kind, &node, self.p, self.n);
                let sum = a + b;
                if sum > 0.0 {
                    let [ca, cb] = tree.pairs[node.next as usize];
                    stack.extend(
                        [(ca, p * (a / sum)), (cb, p * (b / sum))]
                            .into_iter()
                            .filter(|c| c.1 > 0.0),
                    );
                } else {
                    dead += p;
                }
            }
        }
        (lights, dead)
    }
}

impl LightSampler for BvhAt<'_> {
    fn sample(&self, u: f64) -> Option<SampledLight> {
        if self.total <= 0.0 {
            return None;
        }
        // The tree: the first whose cumulative importance exceeds u * total (the last with
        // importance, should rounding put u * total past the end).
        let target = u * self.total;
        let (mut chosen, mut below, mut cumulative) = (0, 0.0, 0.0);
        for (t, &ri) in self.roots.iter().enumerate() {
            if ri <= 0.0 {
                continue;
            }
            (chosen, below) = (t, cumulative);
            cumulative += ri;
            if target < cumulative {
                break;
            }
        }
        let tree = self.sampler.trees[chosen]
            .as_ref()
            .expect("a tree of positive importance exists");
        let ri = self.roots[chosen];
        let u = ((target - below) / ri).clamp(0.0, ONE_MINUS_EPSILON);
        let (p_root, mut visited) = (ri / self.total, self.visited.get());
        // One descent per kind, so that the importance's type tests fold away.
        let light = match tree.kind {
            LightKind::Omni => {
                tree.descend(LightKind::Omni, self.p, self.n, u, p_root, &mut visited)
            }
            LightKind::Oriented => {
                tree.descend(LightKind::Oriented, self.p, self.n, u, p_root, &mut visited)
            }
            LightKind::Directional => tree.descend(
                LightKind::Directional,
                self.p,
                self.n,
                u,
                p_root,
                &mut visited,
            ),
        };
        self.visited.set(visited);
        light
    }
}

#[cfg(test)]
mod tests;
