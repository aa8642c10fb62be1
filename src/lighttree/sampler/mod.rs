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
//! unoccluded contribution up to the constant albedo / pi. A receiver given no normal (n = 0: a
//! scattering point in a medium, whose phase function is the same toward every direction)
//! has cos(theta_i') = 1. As in pbrt-v4 the BRDF is left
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

use glam::Vec3;

use super::tree::{LightTree, LightTrees};
use crate::lights::{LightKind, LightSampler, SampledLight};
use importance::{LEAF, Pair, SamplingNode, importance, importances, weights};

mod importance;

/// The largest f64 below 1: where a rescaled random number is clamped.
const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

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
