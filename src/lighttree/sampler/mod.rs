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
//! and padded radius, the sine and cosine of its cone's half-angle, its intensity's
//! luminance) is computed once, and the two children of a cluster sit side by side in
//! depth-first order in one structure-of-arrays [`Pair`] (as pbrt-v4's `LightBVHNode`s and
//! the cut's packed trees). A step of a descent evaluates four importances in the lanes of
//! SIMD vectors (the children's children, ahead of the choice: [`SamplingTree::descend`]),
//! each with no trigonometry and no division: the sines and cosines are lengths over the
//! distance and the importances fractions ([`importances`]). The values are pbrt-v4's
//! formula rounded otherwise; the unit tests check them against the former per-node form.
//!
//! Simplifications, named: no adaptive tree splitting (Conty Estevez and Kulla's splitting of
//! a sample into several down clusters whose estimate is uncertain), and the directional
//! lights are one more tree chosen by importance rather than pbrt-v4's separate
//! infinite-light probability. One random number per draw, rescaled after each choice as
//! pbrt-v4 does, in f64 so that deep trees keep about 53 bits to choose with.

use std::cell::Cell;

use glam::{Vec3, Vec4};

use super::tree::{LightTree, LightTrees, Node};
use crate::color::luminance;
use crate::lights::{LightKind, LightSampler, SampledLight};

/// The largest f64 below 1: where a rescaled random number is clamped.
const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

/// Relative growth of a cluster's bounding sphere's squared radius, so that float rounding in
/// the angles never makes a cluster that can contribute look as if it cannot.
const SPHERE_PAD: f32 = 1e-4;

/// [`SamplingNode::next`] of a leaf: this bit and the light's index.
const LEAF: u32 = 1 << 31;

/// What the importance of one node needs, receiver-independent parts computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SamplingNode {
    /// The centre of the box of positions; for directional lights the negated centre of the
    /// box of travel directions (the direction toward the lights, seen from the origin).
    centre: Vec3,
    /// The radius of the bounding sphere, half the box's diagonal, padded by [`SPHERE_PAD`].
    radius: f32,
    /// The axis of the cone of normals (oriented lights).
    axis: Vec3,
    /// Sine of the cone's half-angle.
    sin_o: f32,
    /// Cosine of the cone's half-angle.
    cos_o: f32,
    /// Luminance of the total intensity, at least 0.
    intensity: f32,
    /// The smallest squared distance the importance divides by: the sphere's squared radius
    /// (unpadded) and the clamp distance squared, whichever is larger.
    d2_min: f32,
    /// A cluster: the index of its children's pair; a leaf: [`LEAF`] | its light's index.
    next: u32,
}

impl SamplingNode {
    /// A node of no intensity (importance 0 everywhere): the empty second lane of a root.
    const EMPTY: SamplingNode = SamplingNode {
        centre: Vec3::ZERO,
        radius: 0.0,
        axis: Vec3::Z,
        sin_o: 0.0,
        cos_o: 1.0,
        intensity: 0.0,
        d2_min: 0.0,
        next: LEAF,
    };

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
            radius: (r2 * (1.0 + SPHERE_PAD)).sqrt(),
            axis: node.cone.axis,
            sin_o,
            cos_o,
            intensity: luminance(node.intensity).max(0.0),
            d2_min: r2.max(node.clamp_distance_squared),
            next,
        }
    }
}

/// Two sibling nodes in structure-of-arrays form, lane 0 the first child and lane 1 the
/// second, so that the two importances of a step of a descent are computed side by side
/// (the compiler puts the lanes in one SIMD register) from one 96-byte record.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
struct Pair {
    /// [`SamplingNode::centre`]'s x, y and z.
    centre: [[f32; 2]; 3],
    /// [`SamplingNode::axis`]'s x, y and z.
    axis: [[f32; 2]; 3],
    radius: [f32; 2],
    sin_o: [f32; 2],
    cos_o: [f32; 2],
    intensity: [f32; 2],
    d2_min: [f32; 2],
    next: [u32; 2],
}

impl Pair {
    fn new(nodes: [SamplingNode; 2]) -> Pair {
        let lanes = |f: fn(&SamplingNode) -> f32| nodes.map(|n| f(&n));
        Pair {
            centre: [
                lanes(|n| n.centre.x),
                lanes(|n| n.centre.y),
                lanes(|n| n.centre.z),
            ],
            axis: [
                lanes(|n| n.axis.x),
                lanes(|n| n.axis.y),
                lanes(|n| n.axis.z),
            ],
            radius: lanes(|n| n.radius),
            sin_o: lanes(|n| n.sin_o),
            cos_o: lanes(|n| n.cos_o),
            intensity: lanes(|n| n.intensity),
            d2_min: lanes(|n| n.d2_min),
            next: nodes.map(|n| n.next),
        }
    }
}

/// The importances of the four nodes of `pairs` (both children of each) of a tree of `kind`
/// lights at the receiver at `p` with unit normal `n` (turned to the viewer), each as a
/// fraction: numerators and (positive) denominators in f64, in the order of the pairs and
/// their children. The module documentation gives the formula; 0 only when no light of the
/// cluster can light the point. The four nodes are the four lanes of SIMD vectors; inlined
/// into the descent, where `kind` is a constant.
///
/// The same angles as pbrt-v4's `LightBounds::Importance`, without normalising a direction:
/// with t the vector from p to the centre, L = |t|^2 and d = sqrt(L), every sine and cosine
/// is a length over d (sin_b = r / d, cos_b = sqrt(L - r^2) / d, cos_i = n.t / d,
/// sin_i = sqrt(L - (n.t)^2) / d, and so on), so a cosine lowered by theta_b,
/// cos_a cos_b + sin_a sin_b, is a length over L. What a node costs is then four square roots
/// (two for omni and directional lights: d is needed only against the cone's cosine) and no
/// division; the fractions are kept unreduced, as the choice between two siblings needs only
/// the ratio of their importances ([`weights`]), and multiplied out in f64, where products
/// of f32 can neither overflow nor underflow.
#[inline(always)]
fn importances(kind: LightKind, p: Vec3, n: Vec3, pairs: [&Pair; 2]) -> ([f64; 4], [f64; 4]) {
    let [a, b] = pairs;
    let lanes = |f: fn(&Pair) -> [f32; 2]| {
        let (a, b) = (f(a), f(b));
        Vec4::new(a[0], a[1], b[0], b[1])
    };
    let (cx, cy, cz) = (
        lanes(|q| q.centre[0]),
        lanes(|q| q.centre[1]),
        lanes(|q| q.centre[2]),
    );
    // From the point toward the cluster's centre.
    let (tx, ty, tz) = match kind {
        LightKind::Directional => (cx, cy, cz),
        LightKind::Omni | LightKind::Oriented => (cx - p.x, cy - p.y, cz - p.z),
    };
    let l = tx * tx + ty * ty + tz * tz;
    // Denominators are at least the smallest normal f32, so that a node's fraction is never
    // 0 / 0 (products of three of them stay normal in f64).
    let l_den = l.max(Vec4::splat(f32::MIN_POSITIVE));
    let r = lanes(|q| q.radius);
    let r2 = r * r;
    // Inside the sphere theta_b covers every direction: both cosines are 1.
    let inside = r2.cmpgt(Vec4::ZERO) & l.cmple(r2);
    // d cos_b and d sin_i.
    let x = tx * n.x + ty * n.y + tz * n.z;
    let b = (l - r2).max(Vec4::ZERO).sqrt();
    let xs = (l - x * x).max(Vec4::ZERO).sqrt();
    // The receiver's cosine lowered by theta_b (pbrt-v4's `CosSubClamped`: 1 when
    // theta_i <= theta_b), times L.
    let clamped = inside | x.cmpgt(b);
    let ci_num = Vec4::select(clamped, Vec4::ONE, (x * b + xs * r).max(Vec4::ZERO));
    let ci_den = Vec4::select(clamped, Vec4::ONE, l_den);
    let (cp_num, cp_den) = match kind {
        LightKind::Oriented => {
            // The emitters' cosine toward the point: the angle theta_w from the cone's axis
            // to the direction toward the point, lowered by the cone's half-angle theta_o
            // (1 when theta_w <= theta_o), then by theta_b; times L. A cosine emitter emits
            // up to 90 degrees: 0 past it.
            let (ax, ay, az) = (
                lanes(|q| q.axis[0]),
                lanes(|q| q.axis[1]),
                lanes(|q| q.axis[2]),
            );
            let (sin_o, cos_o) = (lanes(|q| q.sin_o), lanes(|q| q.cos_o));
            let y = -(tx * ax + ty * ay + tz * az);
            let ys = (l - y * y).max(Vec4::ZERO).sqrt();
            let d = l.sqrt();
            // d cos(theta_w - theta_o) and d sin(theta_w - theta_o).
            let cx = y * cos_o + ys * sin_o;
            let sx = ys * cos_o - y * sin_o;
            let clamped = inside | y.cmpgt(d * cos_o) | cx.cmpgt(b);
            (
                Vec4::select(clamped, Vec4::ONE, (cx * b + sx * r).max(Vec4::ZERO)),
                Vec4::select(clamped, Vec4::ONE, l_den),
            )
        }
        LightKind::Omni | LightKind::Directional => (Vec4::ONE, Vec4::ONE),
    };
    let d2 = match kind {
        LightKind::Directional => Vec4::ONE,
        LightKind::Omni | LightKind::Oriented => l_den.max(lanes(|q| q.d2_min)),
    };
    let f64s = |a: Vec4, b: Vec4, c: Vec4| (a.as_dvec4() * b.as_dvec4() * c.as_dvec4()).to_array();
    (
        f64s(lanes(|q| q.intensity), ci_num, cp_num),
        f64s(ci_den, cp_den, d2),
    )
}

/// The importance of `node` of a tree of `kind` lights at (`p`, `n`), as [`importances`]
/// gives it: luminous intensity times cosines over a squared distance (scene units).
fn importance(kind: LightKind, p: Vec3, n: Vec3, node: &SamplingNode) -> f64 {
    let pair = Pair::new([*node, SamplingNode::EMPTY]);
    let (num, den) = importances(kind, p, n, [&pair; 2]);
    num[0] / den[0]
}

/// The weights of the siblings of pair `i` (0 or 1) of [`importances`]' fractions (`num`,
/// `den`): in the ratio of their importances, num_0 den_1 against num_1 den_0, without a
/// division.
#[inline(always)]
fn weights((num, den): ([f64; 4], [f64; 4]), i: usize) -> [f64; 2] {
    let (a, b) = (2 * i, 2 * i + 1);
    [num[a] * den[b], num[b] * den[a]]
}

/// One step of a descent: the child chosen by `u` in [0, 1) between siblings of weights `w`
/// (not both 0), its probability and `u` rescaled to [0, 1) within its interval, as pbrt-v4's
/// `SampleDiscrete`. The choice compares u (w_0 + w_1) with w_0 and so does not wait on a
/// division.
#[inline(always)]
fn choose(w: [f64; 2], u: f64) -> (usize, f64, f64) {
    let sum = w[0] + w[1];
    let us = u * sum;
    let child = usize::from(us >= w[0] && w[1] != 0.0);
    let below = if child == 0 { 0.0 } else { w[0] };
    let (p, u) = (w[child] / sum, (us - below) / w[child]);
    (child, p, u.clamp(0.0, ONE_MINUS_EPSILON))
}

/// [`SamplingTree::up`] of the root's pair, and [`SamplingTree::leaf`] of a light that is
/// the root: no pair above.
const NO_PAIR: u32 = u32::MAX;

/// One tree in sampling form: the root, and the two children of every cluster side by side
/// in depth-first order.
#[derive(Clone, Debug)]
struct SamplingTree {
    kind: LightKind,
    root: SamplingNode,
    pairs: Vec<Pair>,
    /// Where each pair's cluster sits: 2 * the pair holding it + its lane there, or
    /// [`NO_PAIR`] for the root's pair.
    up: Vec<u32>,
    /// Where each light's leaf sits, as in `up`, by light index.
    leaf: Vec<u32>,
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
        let pairs: Vec<Pair> = order
            .iter()
            .map(|&c| {
                let [a, b] = nodes[c as usize].children.expect("clusters have children");
                Pair::new([pack(a), pack(b)])
            })
            .collect();
        let leaves = nodes.iter().filter(|n| n.children.is_none()).count();
        let (mut up, mut leaf) = (vec![NO_PAIR; pairs.len()], vec![NO_PAIR; leaves]);
        for (k, pair) in pairs.iter().enumerate() {
            for (lane, &next) in pair.next.iter().enumerate() {
                let at = 2 * k as u32 + lane as u32;
                if next & LEAF != 0 {
                    leaf[(next & !LEAF) as usize] = at;
                } else {
                    up[next as usize] = at;
                }
            }
        }
        SamplingTree {
            kind: tree.kind,
            root: pack(tree.root()),
            pairs,
            up,
            leaf,
        }
    }

    /// The probability that a descent from the root reaches light `index`, given this tree:
    /// the product of the choices' probabilities on the path to its leaf, taken from the
    /// leaf upward (so equal to the descent's product to rounding, not bit for bit), two
    /// levels per evaluation of [`importances`].
    #[inline(always)]
    fn probability(&self, kind: LightKind, p: Vec3, n: Vec3, index: u32) -> f64 {
        // The probability of lane `at % 2` of the pair `i` of the evaluation `e`.
        let choice = |e, i, at: u32| {
            let w = weights(e, i);
            let sum = w[0] + w[1];
            if sum.is_nan() || sum <= 0.0 {
                0.0
            } else {
                w[(at % 2) as usize] / sum
            }
        };
        let (mut at, mut prob) = (self.leaf[index as usize], 1.0);
        while at != NO_PAIR && prob > 0.0 {
            let a = &self.pairs[(at / 2) as usize];
            let above = self.up[(at / 2) as usize];
            if above == NO_PAIR {
                return prob * choice(importances(kind, p, n, [a; 2]), 0, at);
            }
            let b = &self.pairs[(above / 2) as usize];
            let e = importances(kind, p, n, [a, b]);
            prob *= choice(e, 0, at) * choice(e, 1, above);
            at = self.up[(above / 2) as usize];
        }
        prob
    }

    /// The pair of children of the node `next` refers to, or (for a leaf, which has none)
    /// the first pair, whose importances are then computed for nothing.
    #[inline(always)]
    fn children(&self, next: u32) -> &Pair {
        &self.pairs[if next & LEAF == 0 { next as usize } else { 0 }]
    }

    /// The descent from the root with `u` in [0, 1), `p_root` the probability of this tree:
    /// the light reached and its probability, or `None` at a dead end (both children of
    /// importance 0). Adds the nodes it chose between to `visited`.
    ///
    /// The importances of both children's children are computed before each choice, as the
    /// four lanes of one evaluation: the choice between the two children then waits only on
    /// importances computed a step earlier, and the next step's evaluation starts as soon as
    /// the choice is known, so that two steps' square roots are in flight at once instead of
    /// each step waiting on its own (the descent is bound by that latency, not by the
    /// arithmetic, which lanes that would otherwise repeat a pair take for free).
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
        let (mut next, mut prob) = (self.root.next, p_root);
        if next & LEAF == 0 {
            let mut pair = &self.pairs[next as usize];
            let mut w = weights(importances(kind, p, n, [pair; 2]), 0);
            loop {
                *visited += 2;
                let below = [self.children(pair.next[0]), self.children(pair.next[1])];
                let ahead = importances(kind, p, n, below);
                let sum = w[0] + w[1];
                if sum.is_nan() || sum <= 0.0 {
                    return None;
                }
                let (child, pc);
                (child, pc, u) = choose(w, u);
                (next, prob) = (pair.next[child], prob * pc);
                if next & LEAF != 0 {
                    break;
                }
                (pair, w) = (below[child], weights(ahead, child));
            }
        }
        Some(SampledLight {
            kind,
            index: next & !LEAF,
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
            let mut stack = vec![(tree.root.next, ri / self.total)];
            while let Some((next, p)) = stack.pop() {
                if next & LEAF != 0 {
                    lights.push(SampledLight {
                        kind: tree.kind,
                        index: next & !LEAF,
                        p,
                    });
                    continue;
                }
                let pair = &tree.pairs[next as usize];
                let w = weights(importances(tree.kind, self.p, self.n, [pair; 2]), 0);
                let sum = w[0] + w[1];
                if sum > 0.0 {
                    // The probabilities as `choose` gives them.
                    stack.extend(
                        [
                            (pair.next[0], p * (w[0] / sum)),
                            (pair.next[1], p * (w[1] / sum)),
                        ]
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

impl BvhAt<'_> {
    /// The probability that a draw gives light `index` of type `kind`: what
    /// [`LightSampler::sample`] returns with it, to rounding (the path's probabilities are
    /// multiplied from the leaf up); 0 for a light no descent reaches. It costs one importance
    /// evaluation per level of the light's leaf.
    pub fn probability(&self, kind: LightKind, index: u32) -> f64 {
        let t = kind as usize;
        match &self.sampler.trees[t] {
            Some(tree) if self.roots[t] > 0.0 => {
                let below = match kind {
                    LightKind::Omni => tree.probability(LightKind::Omni, self.p, self.n, index),
                    LightKind::Oriented => {
                        tree.probability(LightKind::Oriented, self.p, self.n, index)
                    }
                    LightKind::Directional => {
                        tree.probability(LightKind::Directional, self.p, self.n, index)
                    }
                };
                self.roots[t] / self.total * below
            }
            _ => 0.0,
        }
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
