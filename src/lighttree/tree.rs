//! The tree of one light type: nodes in one arena, leaves first (node i < n is light i), then
//! the clusters in the order they were merged, the root last.

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use super::cluster::ClusterBounds;
use super::hierarchy::{Clustered, Hierarchy, PARALLEL};
use super::locally_ordered::RADIUS;
use super::representatives::Representatives;
use crate::color::luminance;
use crate::flat::Flat;
use crate::lights::{LightKind, LightSet, PerType};
use crate::math::{Aabb, Cone};
use crate::sampling::{Rng, Stream};

/// A node of a light tree: a light (leaf) or a cluster of lights.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Node {
    /// Total intensity of the cluster's lights, per channel (W/sr, or W/m^2 for directional).
    pub intensity: Vec3,
    /// Positions (omni, oriented) or travel directions (directional) of its lights.
    pub bbox: Aabb,
    /// Normals of its lights (oriented only).
    pub cone: Cone,
    /// Children, or `None` for a leaf.
    pub children: Option<[u32; 2]>,
    /// The smallest `clamp_distance_squared` of its lights (oriented only; 0 otherwise):
    /// their G is at most cos / max(d_min^2, this).
    pub clamp_distance_squared: f32,
}

/// A node in the prepared-scene file: 16 little-endian words (intensity, box, cone, children
/// with `u32::MAX` for none, clamp distance), so that a tile decodes its trees as a block.
impl Flat for Node {
    const BYTES: usize = 64;

    fn put(&self, out: &mut Vec<u8>) {
        self.intensity.put(out);
        self.bbox.min.put(out);
        self.bbox.max.put(out);
        self.cone.axis.put(out);
        self.cone.half_angle.put(out);
        self.children.unwrap_or([u32::MAX; 2]).put(out);
        self.clamp_distance_squared.put(out);
    }

    fn take(b: &[u8]) -> Node {
        let children: [u32; 2] = Flat::take(&b[52..60]);
        Node {
            intensity: Flat::take(&b[0..12]),
            bbox: Aabb {
                min: Flat::take(&b[12..24]),
                max: Flat::take(&b[24..36]),
            },
            cone: Cone {
                axis: Flat::take(&b[36..48]),
                half_angle: Flat::take(&b[48..52]),
            },
            children: (children != [u32::MAX; 2]).then_some(children),
            clamp_distance_squared: Flat::take(&b[60..64]),
        }
    }
}

impl Clustered for Node {
    fn bounds(&self) -> ClusterBounds {
        ClusterBounds::new(self.bbox, self.cone, luminance(self.intensity).max(0.0))
    }

    fn parent(a: &Node, b: &Node, union: &ClusterBounds, children: [u32; 2]) -> Node {
        // The builder's bounds are the children's unions already: the same bits as
        // `a.bbox.union(b.bbox)` and `a.cone.union(b.cone)`.
        Node {
            intensity: a.intensity + b.intensity,
            bbox: union.bbox,
            cone: union.cone,
            children: Some(children),
            clamp_distance_squared: a.clamp_distance_squared.min(b.clamp_distance_squared),
        }
    }

    fn weight(&self) -> f32 {
        luminance(self.intensity)
    }
}

/// The most representative sets a tree holds: 4 bytes per cluster each. A pixel's eye rays
/// use one set each, so the error of the representative choice averages out within a pixel
/// as 1 / sqrt(sets); at 64 sets it is an eighth of one set's.
pub const MAX_REPRESENTATIVE_SETS: usize = 64;

/// c^2 of the size metric as a share of the oriented lights' squared box diagonal. Walter et al.
/// 2005 (section 4.1) set c to the scene diagonal; with the locally-ordered builder, c^2 at an
/// eighth of that gives the kitchen 1.8% of shading points at `max_cut` instead of 2.5% and
/// grand-central 10.8% instead of 17.2%, with 1.4% and 6.4% fewer shadow rays, at errors the
/// same within their spread over representative seeds (the room: 10% fewer shadow rays, 10%
/// more error; docs/benchmarks.md, "Tree builders").
pub const ANGULAR_WEIGHT: f32 = 0.125;

/// The shutter-time intervals over which the cuts bound moving lights
/// ([`LightTree::bbox_over`]) where emitters move: lightcuts packs its trees once per
/// interval, and mdlc splits a pixel's gather points by them, a gather tree each (its
/// gather builder clusters by position and normal only, so without the split every cluster
/// would span the whole shutter and every bound a light's whole path). On a lamp crossing a
/// floor at 64 eye rays per pixel, mdlc's relative RMSE against brute force is 13.5%, 1.9%,
/// 0.71%, 0.56% and 0.15% at 1, 4, 8, 16 and 32 intervals; on the roulette table with its
/// balls glowing, 1.6%, 1.4%, 1.4%, 2.0% and 3.1% (more intervals, more pairs of smaller
/// clusters, whose errors add): docs/benchmarks.md, "Moving emitters". A power of two, so
/// that a time's interval (time times this, rounded down) is exact.
pub const TIME_SLOTS: usize = 8;

/// The binary tree of one light type.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct LightTree {
    /// The type of its lights.
    pub kind: LightKind,
    /// Leaves (one per light, in light order) then clusters; the root is last.
    #[serde(with = "crate::flat")]
    pub nodes: Vec<Node>,
    /// Independent sets of representatives (Walter et al. 2005 choose one at random per
    /// cluster; several independent choices let each eye ray of a pixel use its own, so that
    /// their errors average out within the pixel instead of repeating); node i < the number
    /// of lights is light i.
    representatives: Representatives,
    /// Empty when no light of the tree moves; else each node's boxes around its lights'
    /// positions at shutter open and at shutter close (`nodes[i].bbox` holds both).
    ends: Vec<[Aabb; 2]>,
}

/// How the trees are clustered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Builder {
    /// Parallel locally-ordered clustering along a Morton curve
    /// ([`locally_ordered`](super::locally_ordered)) with this search radius: O(n) per round,
    /// the builder for every light count (the default, at [`RADIUS`]).
    LocallyOrdered(usize),
    /// Exact greedy clustering ([`agglomerate`](super::agglomerate), exact kd-tree search):
    /// the reference the fast builder is measured against; superlinear on oriented lights.
    Greedy,
    /// Sorted along the longest axis of the leaves' box and merged as neighbours, pairwise in
    /// rounds ([`along_line`](super::along_line)): for points on nearly one line, a pixel's
    /// scattering points (the gather trees of a medium).
    AlongLine,
}

impl Default for Builder {
    fn default() -> Builder {
        Builder::LocallyOrdered(RADIUS)
    }
}

impl LightTree {
    /// Builds the tree over lights described by their leaf nodes (leaf i being light i). `c2`
    /// is the size metric's c^2 (0 for omni and directional lights).
    /// Representatives: in each of `sets` independent sets (1 to [`MAX_REPRESENTATIVE_SETS`]),
    /// a cluster takes the representative of one child with probability proportional to that
    /// child's luminous intensity, drawn from `seed` and the node's index. Set 0 draws first,
    /// so it is the same for any number of sets.
    pub fn build(
        kind: LightKind,
        leaves: Vec<Node>,
        c2: f32,
        seed: u64,
        sets: usize,
        builder: Builder,
    ) -> Option<LightTree> {
        let sets = sets.clamp(1, MAX_REPRESENTATIVE_SETS);
        if leaves.is_empty() {
            return None;
        }
        let Hierarchy {
            nodes,
            representatives,
        } = Hierarchy::build(leaves, c2, builder, sets, |node| {
            Rng::new(seed, Stream::LightTree, &[kind as u64, node as u64])
        });
        Some(LightTree {
            kind,
            nodes,
            representatives,
            ends: Vec::new(),
        })
    }

    /// Records where each node's lights are at shutter open and close: light i at
    /// `open(i)` and `close(i)`, moving linearly between them (see
    /// [`LightTree::bbox_over`]).
    fn track(&mut self, open: impl Fn(usize) -> Vec3, close: impl Fn(usize) -> Vec3) {
        let n = self.nodes.len().div_ceil(2);
        let mut ends: Vec<[Aabb; 2]> = Vec::with_capacity(self.nodes.len());
        ends.extend((0..n).map(|i| [Aabb::point(open(i)), Aabb::point(close(i))]));
        // Clusters follow their children: one pass in node order.
        for node in &self.nodes[n..] {
            let [a, b] = node.children.expect("clusters follow the leaves");
            let ([oa, ca], [ob, cb]) = (ends[a as usize], ends[b as usize]);
            ends.push([oa.union(ob), ca.union(cb)]);
        }
        self.ends = ends;
    }

    /// The box around `node`'s lights at every time of `[t0, t1]` (fractions of the
    /// shutter, 0 <= t0 <= t1 <= 1): the node's box where nothing moves.
    ///
    /// A light moving linearly from p to p + d is at p + t d; a box's corners interpolated
    /// between the box of the lights at open (B0) and at close (B1) are linear bounds of
    /// every one of them, (1 - t) B0.min + t B1.min <= p + t d, so at time t the lights are
    /// inside lerp(B0, B1, t), and over [t0, t1] inside the union of that box at t0 and at
    /// t1 (its corners move along straight lines). Padded by a millionth of the coordinates'
    /// magnitude for rounding (a light's position at t is p + fl(t d), within a few ulps),
    /// and never larger than the node's box over the whole shutter.
    pub fn bbox_over(&self, node: u32, [t0, t1]: [f32; 2]) -> Aabb {
        let bbox = self.nodes[node as usize].bbox;
        let Some(&[open, close]) = self.ends.get(node as usize) else {
            return bbox;
        };
        let at = |t: f32| Aabb {
            min: open.min + t * (close.min - open.min),
            max: open.max + t * (close.max - open.max),
        };
        let b = at(t0).union(at(t1));
        let pad = 1e-6 * bbox.min.abs().max(bbox.max.abs()).max_element();
        Aabb {
            min: (b.min - pad).max(bbox.min),
            max: (b.max + pad).min(bbox.max),
        }
    }

    /// Whether any light of the tree moves (its nodes' boxes over time ranges are tighter
    /// than over the whole shutter).
    pub fn moves(&self) -> bool {
        !self.ends.is_empty()
    }

    /// The representative of `node` in representative set `set` (taken modulo the number of
    /// sets): an index into the type's light list. A leaf is its own light.
    pub fn representative(&self, node: u32, set: usize) -> u32 {
        self.representatives.get(node, set)
    }

    /// The number of representative sets.
    pub fn sets(&self) -> usize {
        self.representatives.sets()
    }

    /// Whether its representatives are those of a tree of its nodes over `lights` lights
    /// ([`Representatives::fit`]): then every [`LightTree::representative`] is in bounds.
    pub fn representatives_fit(&self, lights: usize) -> bool {
        self.representatives.fit(self.nodes.len(), lights)
    }

    /// The root's index.
    pub fn root(&self) -> u32 {
        self.nodes.len() as u32 - 1
    }
}

/// Sizes of the trees, for the statistics.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct TreeSizes {
    /// Nodes of the omni tree (0: no tree).
    pub omni: usize,
    /// Nodes of the oriented tree.
    pub oriented: usize,
    /// Nodes of the directional tree.
    pub directional: usize,
    /// Representative sets of each tree (0: no trees).
    pub representative_sets: usize,
}

/// The trees of a scene; a type without lights has none.
pub type LightTrees = PerType<Option<LightTree>>;

impl LightTrees {
    /// Whether a tree's lights move (it keeps their boxes at shutter open and close).
    pub fn moves(&self) -> bool {
        self.iter().any(LightTree::moves)
    }

    /// Builds a tree for each light type present in `lights`, with `sets` representative
    /// sets (see [`LightTree::build`]).
    pub fn build(lights: &LightSet, seed: u64, sets: usize) -> LightTrees {
        Self::build_with(lights, seed, sets, Builder::default())
    }

    /// Builds a tree for each light type present in `lights`, clustered by `builder`.
    pub fn build_with(lights: &LightSet, seed: u64, sets: usize, builder: Builder) -> LightTrees {
        let [omni, oriented, directional] = leaves(lights);
        let c2 = oriented
            .iter()
            .fold(Aabb::EMPTY, |b, n| b.union(n.bbox))
            .diagonal_squared()
            * ANGULAR_WEIGHT;
        let oriented_tree = || {
            let mut tree = LightTree::build(LightKind::Oriented, oriented, c2, seed, sets, builder);
            if let Some(tree) = tree.as_mut().filter(|_| lights.moves()) {
                let at = |i: usize, t: f32| lights.oriented_at(i, t).position;
                tree.track(|i| at(i, 0.0), |i| at(i, 1.0));
            }
            tree
        };
        let (omni, (oriented, directional)) = rayon::join(
            || LightTree::build(LightKind::Omni, omni, 0.0, seed, sets, builder),
            || {
                rayon::join(oriented_tree, || {
                    LightTree::build(
                        LightKind::Directional,
                        directional,
                        0.0,
                        seed,
                        sets,
                        builder,
                    )
                })
            },
        );
        LightTrees {
            omni,
            oriented,
            directional,
        }
    }

    /// The trees that exist.
    pub fn iter(&self) -> impl Iterator<Item = &LightTree> {
        self.as_array().into_iter().flatten()
    }

    /// Whether these trees can be trees of `lights` ([`LightTrees::build`]'s, whichever
    /// clusters it merged), as far as a pass in node order can tell: each tree's leaves are
    /// its type's lights' leaves, in order; each cluster's children come before it, and its
    /// intensity, box, cone and clamp distance are finite and in range (a non-negative
    /// intensity, an ordered box, a unit axis, a half-angle in [0, pi]), as are its boxes
    /// over the shutter. What a prepared file read back must hold before a render trusts
    /// it: every bound and estimate is then finite. (That each cluster is exactly its
    /// children's union would take a visit of both children per cluster: on Grand Central,
    /// 0.035 s of cache misses, a tenth of a tile's fixed cost; its payload's checksum
    /// stands for that.)
    pub fn check(&self, lights: &LightSet) -> std::result::Result<(), String> {
        let kinds = [LightKind::Omni, LightKind::Oriented, LightKind::Directional];
        for ((tree, leaves), kind) in self.as_array().into_iter().zip(leaves(lights)).zip(kinds) {
            let Some(tree) = tree else {
                continue;
            };
            let bad = |i: usize, what: &str| Err(format!("node {i} of the {kind:?} tree: {what}"));
            let n = leaves.len();
            if tree.nodes.len() + 1 != 2 * n {
                return Err(format!("the {kind:?} tree does not fit its {n} lights"));
            }
            for (i, (node, leaf)) in tree.nodes.iter().zip(&leaves).enumerate() {
                if node != leaf {
                    return bad(i, "not its light's leaf");
                }
            }
            let ordered =
                |b: &Aabb| b.min.is_finite() && b.max.is_finite() && b.min.cmple(b.max).all();
            for (i, node) in tree.nodes.iter().enumerate().skip(n) {
                let children = node
                    .children
                    .is_some_and(|c| c.iter().all(|&c| (c as usize) < i));
                let c = &node.cone;
                let values = node.intensity.is_finite()
                    && node.intensity.min_element() >= 0.0
                    && ordered(&node.bbox)
                    && c.axis.is_finite()
                    && (c.axis.length_squared() - 1.0).abs() < 1e-4
                    && (0.0..=std::f32::consts::PI).contains(&c.half_angle)
                    && node.clamp_distance_squared.is_finite()
                    && node.clamp_distance_squared >= 0.0;
                if !(children && values) {
                    return bad(i, "a cluster out of order or with a value out of its range");
                }
            }
            let moving = kind == LightKind::Oriented && lights.moves();
            if moving == tree.ends.is_empty()
                || (moving && tree.ends.len() != tree.nodes.len())
                || !tree.ends.iter().flatten().all(ordered)
            {
                return Err(format!(
                    "the {kind:?} tree's boxes over the shutter do not fit it"
                ));
            }
        }
        Ok(())
    }

    /// Node counts.
    pub fn sizes(&self) -> TreeSizes {
        let n = |t: &Option<LightTree>| t.as_ref().map_or(0, |t| t.nodes.len());
        TreeSizes {
            omni: n(&self.omni),
            oriented: n(&self.oriented),
            directional: n(&self.directional),
            representative_sets: self.iter().next().map_or(0, LightTree::sets),
        }
    }
}

/// Each light's leaf, by type in [`LightKind`] order, each array with room for its tree's
/// clusters, which follow the leaves in it ([`Hierarchy`]): growing it would copy the
/// leaves into fresh memory (a million oriented lights: 64 MB copied, 192 MB faulted in
/// instead of 128 MB).
fn leaves(lights: &LightSet) -> [Vec<Node>; 3] {
    fn with_room(n: usize, leaf: impl Fn(usize) -> Node + Send + Sync) -> Vec<Node> {
        let mut nodes = Vec::with_capacity((2 * n).saturating_sub(1));
        if n < PARALLEL {
            nodes.extend((0..n).map(leaf));
        } else {
            nodes.par_extend((0..n).into_par_iter().map(&leaf));
        }
        nodes
    }
    let omni = with_room(lights.omni.len(), |i| {
        let l = &lights.omni[i];
        leaf(l.intensity, Aabb::point(l.position), Cone::of(Vec3::Z))
    });
    // A moving light's leaf holds it at every time of the shutter: its box spans both
    // ends of its (linear) path, and every bound over the box holds at any time.
    let path = |i: usize, p: Vec3| match lights.motion.get(i) {
        Some(&d) => Aabb::point(p).union(Aabb::point(p + d)),
        None => Aabb::point(p),
    };
    let oriented = with_room(lights.oriented.len(), |i| {
        let l = &lights.oriented[i];
        Node {
            clamp_distance_squared: l.clamp_distance_squared,
            ..leaf(l.intensity, path(i, l.position), Cone::of(l.normal))
        }
    });
    let directional = with_room(lights.directional.len(), |i| {
        let l = &lights.directional[i];
        leaf(l.intensity, Aabb::point(l.direction), Cone::of(Vec3::Z))
    });
    [omni, oriented, directional]
}

fn leaf(intensity: Vec3, bbox: Aabb, cone: Cone) -> Node {
    Node {
        intensity,
        bbox,
        cone,
        children: None,
        clamp_distance_squared: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lights::{DirectionalLight, OmniLight, OrientedLight};

    fn lights(n: usize) -> LightSet {
        let mut rng = Rng::new(3, Stream::Camera, &[]);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let mut set = LightSet::default();
        for _ in 0..n {
            set.omni.push(OmniLight {
                position: v() * 10.0,
                intensity: v() * 1e3,
            });
            set.oriented.push(OrientedLight {
                position: v() * 10.0,
                normal: (v() - 0.5).normalize(),
                intensity: v(),
                clamp_distance_squared: 0.0,
            });
        }
        set.directional.push(DirectionalLight {
            direction: -Vec3::Y,
            intensity: Vec3::ONE,
        });
        set
    }

    #[test]
    fn a_moving_light_is_inside_its_leaf_and_every_ancestor_at_every_time() {
        let mut set = lights(500);
        let mut rng = Rng::new(4, Stream::Camera, &[]);
        // Half the lights move, some far (across the whole set), some not at all.
        set.motion = (0..set.oriented.len())
            .map(|i| match i % 4 {
                0 | 1 => Vec3::ZERO,
                2 => (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 2.0,
                _ => (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 40.0,
            })
            .collect();
        let trees = LightTrees::build(&set, 1, 1);
        let tree = trees.oriented.as_ref().expect("oriented lights");
        let mut parent = vec![u32::MAX; tree.nodes.len()];
        for (i, node) in tree.nodes.iter().enumerate() {
            if let Some([a, b]) = node.children {
                (parent[a as usize], parent[b as usize]) = (i as u32, i as u32);
            }
        }
        let times = [0.0, 1.0, 0.5, 1.0 / 3.0, 0.999_999_9, 1e-7, 0.123_456_7];
        for i in 0..set.oriented.len() {
            for &t in &times {
                let p = set.oriented_at(i, t).position;
                let mut node = i as u32;
                while node != u32::MAX {
                    let b = tree.nodes[node as usize].bbox;
                    assert!(
                        p.cmpge(b.min).all() && p.cmple(b.max).all(),
                        "light {i} at time {t}: {p} outside node {node} {b:?}"
                    );
                    node = parent[node as usize];
                }
            }
        }
        // Static lights keep the boxes they had: a point.
        assert_eq!(tree.nodes[0].bbox, Aabb::point(set.oriented[0].position));
        // Over a time range, a node's box holds its lights at every time of the range, and
        // over a short range it is much smaller than over the shutter (the far movers spread
        // the whole-shutter box from 10 wide to about 50).
        assert!(tree.moves());
        let root = tree.nodes.len() as u32 - 1;
        let whole = tree.nodes[root as usize].bbox.diagonal_squared();
        let early = tree.bbox_over(root, [0.0, 0.05]).diagonal_squared();
        assert!(early < 0.25 * whole, "{early} against {whole}");
        for _ in 0..200 {
            let (a, b) = (rng.next_f32(), rng.next_f32());
            let range = [a.min(b), a.max(b)];
            let node = tree.nodes.len() as u32 - 1 - (rng.next_f32() * 300.0) as u32;
            let bbox = tree.bbox_over(node, range);
            let mut below = Vec::new();
            let mut stack = vec![node];
            while let Some(n) = stack.pop() {
                match tree.nodes[n as usize].children {
                    Some([x, y]) => stack.extend([x, y]),
                    None => below.push(n as usize),
                }
            }
            for k in 0..=16 {
                let t = range[0] + (range[1] - range[0]) * k as f32 / 16.0;
                for &i in &below {
                    let p = set.oriented_at(i, t).position;
                    assert!(
                        p.cmpge(bbox.min).all() && p.cmple(bbox.max).all(),
                        "light {i} at {t} outside node {node} over {range:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn cluster_intensity_is_the_sum_of_its_children_and_bounds_nest() {
        let trees = LightTrees::build(&lights(2000), 1, 4);
        assert_eq!(trees.sizes().directional, 1);
        assert_eq!(trees.sizes().representative_sets, 4);
        for tree in trees.iter() {
            let n = tree.nodes.len().div_ceil(2);
            for (i, node) in tree.nodes.iter().enumerate() {
                let Some([a, b]) = node.children else {
                    assert!(i < n, "leaves come first");
                    continue;
                };
                let (ca, cb) = (tree.nodes[a as usize], tree.nodes[b as usize]);
                assert_eq!(node.intensity, ca.intensity + cb.intensity, "node {i}");
                assert_eq!(node.bbox, ca.bbox.union(cb.bbox));
                for set in 0..tree.sets() {
                    let r = tree.representative(i as u32, set);
                    assert!(
                        r == tree.representative(a, set) || r == tree.representative(b, set),
                        "node {i}, set {set}: the representative is a child's"
                    );
                }
            }
            // The root holds every light: its intensity is the sum over all of them (to f32
            // rounding of the different summation order).
            let total: Vec3 = tree.nodes[..n].iter().map(|l| l.intensity).sum();
            let root = tree.nodes[tree.root() as usize].intensity;
            assert!((root - total).abs().max_element() <= 1e-4 * total.max_element());
        }
    }

    #[test]
    fn representatives_are_drawn_in_proportion_to_intensity() {
        // Two lights, one three times brighter: over many seeds it represents the pair 3/4 of
        // the time.
        let mut set = LightSet::default();
        set.omni.push(OmniLight {
            position: Vec3::ZERO,
            intensity: Vec3::splat(1.0),
        });
        set.omni.push(OmniLight {
            position: Vec3::X,
            intensity: Vec3::splat(3.0),
        });
        let n = 20_000;
        let bright = (0..n)
            .filter(|&s| {
                LightTrees::build(&set, s, 1)
                    .omni
                    .unwrap()
                    .representative(2, 0)
                    == 1
            })
            .count();
        let f = bright as f64 / n as f64;
        // Standard deviation sqrt(0.75 * 0.25 / n) = 0.003; 5 sigma.
        assert!((f - 0.75).abs() < 0.015, "{f}");
    }

    #[test]
    fn representative_sets_are_independent_draws_and_set_zero_does_not_depend_on_their_number() {
        // The same two lights: over 4,000 seeds, each of 16 sets picks the bright one 3/4 of
        // the time, and sets 0 and 1 both pick it 9/16 of the time (independence).
        let mut set = LightSet::default();
        for (x, i) in [(0.0, 1.0), (1.0, 3.0)] {
            set.omni.push(OmniLight {
                position: Vec3::X * x,
                intensity: Vec3::splat(i),
            });
        }
        let seeds = 4000;
        let mut bright = [0u32; 16];
        let mut both = 0;
        for seed in 0..seeds {
            let tree = LightTrees::build(&set, seed, 16).omni.unwrap();
            let single = LightTrees::build(&set, seed, 1).omni.unwrap();
            assert_eq!(tree.representative(2, 0), single.representative(2, 0));
            for (s, count) in bright.iter_mut().enumerate() {
                *count += (tree.representative(2, s) == 1) as u32;
            }
            both += (tree.representative(2, 0) == 1 && tree.representative(2, 1) == 1) as u32;
        }
        let n = seeds as f64;
        // Standard deviations sqrt(0.75 * 0.25 / n) = 0.0068 and sqrt(0.5625 * 0.4375 / n) =
        // 0.0078; 5 sigma.
        for (s, &count) in bright.iter().enumerate() {
            let f = count as f64 / n;
            assert!((f - 0.75).abs() < 0.035, "set {s}: {f}");
        }
        let f = both as f64 / n;
        assert!((f - 0.5625).abs() < 0.04, "sets 0 and 1 together: {f}");
        // A leaf is its own representative in every set; set indices wrap around.
        let tree = LightTrees::build(&set, 1, 16).omni.unwrap();
        assert_eq!(tree.representative(1, 9), 1);
        assert_eq!(tree.representative(2, 16 + 3), tree.representative(2, 3));
    }

    #[test]
    fn types_without_lights_have_no_tree() {
        let mut set = LightSet::default();
        set.omni.push(OmniLight {
            position: Vec3::ZERO,
            intensity: Vec3::ONE,
        });
        let trees = LightTrees::build(&set, 1, 1);
        assert!(trees.oriented.is_none() && trees.directional.is_none());
        assert_eq!(trees.sizes().omni, 1);
    }
}
