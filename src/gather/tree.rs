//! The gather trees of one pixel (Walter et al. 2006, section 4.1): the gather points of each
//! material in a binary tree, built with the light trees' locally-ordered builder under the
//! same size metric (strength for intensity), or, for a medium's scattering points, which lie
//! along the pixel's eye rays, along that line (`Builder::AlongLine`); representatives are
//! drawn by strength as the light trees draw theirs by intensity. Each node bounds every
//! point below it: positions, normals, view directions and diffuse reflectance, what the
//! bounds of `cuts` take as a receiver.

use glam::Vec3;

use crate::lighttree::{Builder, ClusterBounds, Clustered, Hierarchy, Representatives};
use crate::math::{Aabb, Cone};
use crate::sampling::{Rng, Stream};
use crate::scene::Material;

/// The search radius of the locally-ordered builder for gather trees. A pixel's tree is
/// rebuilt for every pixel, and at radius 8 the search for nearest neighbours took a quarter of
/// mdlc's time on the depth-of-field scene at 64 gather points per pixel (perf). At radius 2
/// that scene's 320 x 240 frame renders in 2.66 s against 3.25 s at radius 8, the kitchen's
/// in 11.89 s against 13.59 s (medians of 4, alternating), for the same shadow rays per pixel
/// to 1% and the same product-graph nodes visited on the room to 0.1%; its relative RMSE
/// against brute force was lower than radius 8's in 13 of 23 settings and at most 0.06 points
/// higher in the others (the Cornell box, the depth-of-field scene, the kitchen and the room:
/// the spread of the trees' draws of representatives); docs/benchmarks.md, "The gather trees'
/// search radius".
const GATHER_RADIUS: usize = 2;

/// Independent sets of representatives of a gather tree. A cut pairs one gather cluster with
/// many light clusters; were they all to use the same representative point, their errors
/// would add up instead of averaging out, so a pair takes the set its light representative
/// names (`cuts::select_product_cut`).
pub const GATHER_SETS: usize = 16;

/// A node of a gather tree: one gather point (leaf) or a cluster of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatherNode {
    /// Total strength of its points (their weights in the pixel).
    pub strength: f32,
    /// Positions.
    pub bbox: Aabb,
    /// Normals (turned to the viewer's side).
    pub normal: Cone,
    /// Directions toward the viewer.
    pub view: Cone,
    /// Diffuse reflectance, per channel the largest of its points' (texture applied).
    pub kd: Vec3,
    /// The earliest and the latest shutter time of its points (fractions of the shutter).
    pub time: [f32; 2],
    /// Children, or `None` for a leaf.
    pub children: Option<[u32; 2]>,
}

impl GatherNode {
    /// The leaf of one gather point: at `p` with unit normal `n` (turned to the viewer) and
    /// unit direction `wo` toward the viewer, diffuse reflectance `kd` and strength
    /// `strength`, at shutter time `time`; a point in a medium (`volume`) scatters toward
    /// every direction, so its cone of "normals" is the whole sphere and its cosine is
    /// bounded by 1.
    pub fn leaf(
        strength: f32,
        p: Vec3,
        n: Vec3,
        wo: Vec3,
        kd: Vec3,
        volume: bool,
        time: f32,
    ) -> GatherNode {
        GatherNode {
            time: [time; 2],
            strength,
            bbox: Aabb::point(p),
            normal: if volume {
                Cone {
                    axis: Vec3::Z,
                    half_angle: std::f32::consts::PI,
                }
            } else {
                Cone::of(n)
            },
            view: Cone::of(wo),
            kd,
            children: None,
        }
    }
}

impl Clustered for GatherNode {
    fn bounds(&self) -> ClusterBounds {
        ClusterBounds::new(self.bbox, self.normal, self.strength)
    }

    fn parent(a: &GatherNode, b: &GatherNode, union: &ClusterBounds, children: [u32; 2]) -> Self {
        GatherNode {
            strength: a.strength + b.strength,
            bbox: union.bbox,
            normal: union.cone,
            view: a.view.union(b.view),
            kd: a.kd.max(b.kd),
            time: [a.time[0].min(b.time[0]), a.time[1].max(b.time[1])],
            children: Some(children),
        }
    }

    fn weight(&self) -> f32 {
        self.strength
    }
}

/// The gather points of one material: leaves first (node i < n is the tree's i-th point),
/// then the clusters in merge order, the root last.
#[derive(Clone, Debug)]
pub struct GatherTree<'a> {
    /// The material every point of the tree shares.
    pub material: &'a Material,
    /// The nodes.
    pub nodes: Vec<GatherNode>,
    /// Leaf i is gather point `points[i]` of the pixel.
    pub points: Vec<u32>,
    representatives: Representatives,
}

impl<'a> GatherTree<'a> {
    /// The root's index.
    pub fn root(&self) -> u32 {
        self.nodes.len() as u32 - 1
    }

    /// The representative of `node` in set `set` (taken modulo [`GATHER_SETS`]): an index
    /// into the pixel's gather points.
    pub fn representative(&self, node: u32, set: usize) -> u32 {
        self.points[self.representatives.get(node, set) as usize]
    }

    /// Whether its points are a medium's scattering points.
    pub fn volume(&self) -> bool {
        is_volume(self.material)
    }
}

/// One gather tree per material seen in a pixel, in the order the materials first appear
/// among the gather points.
#[derive(Clone, Debug, Default)]
pub struct GatherForest<'a> {
    /// The trees.
    pub trees: Vec<GatherTree<'a>>,
}

impl<'a> GatherForest<'a> {
    /// The gather trees of pixel `pixel`'s gather points, given as each point's material and
    /// leaf ([`GatherNode::leaf`]) in the pixel's order; representatives drawn from `seed`
    /// and the pixel. With `slots` > 1 the points of each material are also split by shutter
    /// time into `slots` equal intervals, a tree each
    /// ([`TIME_SLOTS`](crate::lighttree::TIME_SLOTS)).
    pub fn build(
        points: &[(&'a Material, GatherNode)],
        seed: u64,
        pixel: u64,
        slots: usize,
    ) -> GatherForest<'a> {
        let mut trees: Vec<GatherTree<'a>> = Vec::new();
        let mut groups: Vec<(&'a Material, usize, Vec<u32>)> = Vec::new();
        for (i, (material, leaf)) in points.iter().enumerate() {
            let slot = ((leaf.time[0] * slots as f32) as usize).min(slots - 1);
            match groups
                .iter_mut()
                .find(|(m, s, _)| std::ptr::eq(*m, *material) && *s == slot)
            {
                Some((_, _, members)) => members.push(i as u32),
                None => groups.push((material, slot, vec![i as u32])),
            }
        }
        for (g, (material, _, members)) in groups.into_iter().enumerate() {
            trees.push(GatherTree::build(material, members, points, seed, pixel, g));
        }
        GatherForest { trees }
    }
}

impl<'a> GatherTree<'a> {
    /// The tree over `members` (indices into `points`, all of `material`), the `group`-th of
    /// pixel `pixel`.
    fn build(
        material: &'a Material,
        members: Vec<u32>,
        points: &[(&'a Material, GatherNode)],
        seed: u64,
        pixel: u64,
        group: usize,
    ) -> GatherTree<'a> {
        let nodes: Vec<GatherNode> = members.iter().map(|&i| points[i as usize].1).collect();
        // c as in the light trees' metric (Walter et al. 2005, section 4.1): the diagonal of
        // the points' box, so that normals weigh as much as positions at any scale.
        let c2 = nodes
            .iter()
            .fold(Aabb::EMPTY, |b, n| b.union(n.bbox))
            .diagonal_squared();
        let Hierarchy {
            nodes,
            representatives,
        } = Hierarchy::build(
            nodes,
            c2,
            if is_volume(material) {
                Builder::AlongLine
            } else {
                Builder::LocallyOrdered(GATHER_RADIUS)
            },
            GATHER_SETS,
            |node| {
                Rng::new(
                    seed,
                    Stream::GatherTree,
                    &[pixel, group as u64, node as u64],
                )
            },
        );
        GatherTree {
            material,
            nodes,
            points: members,
            representatives,
        }
    }
}

/// Whether `material` is a medium's: the material of its scattering points.
fn is_volume(material: &Material) -> bool {
    std::ptr::eq(material, &crate::scene::VOLUME_MATERIAL)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};

    /// A gather point of `material` at random: its position, normal, view and reflectance, and
    /// its leaf.
    struct Point<'a> {
        material: &'a Material,
        p: Vec3,
        n: Vec3,
        wo: Vec3,
        kd: Vec3,
        strength: f32,
    }

    fn point<'a>(rng: &mut Rng, material: &'a Material) -> Point<'a> {
        let mut f = || rng.next_f32();
        Point {
            material,
            p: Vec3::new(f(), f(), f()) * 10.0,
            n: Vec3::new(f() - 0.5, f() - 0.5, 1.0).normalize(),
            wo: Vec3::new(f() - 0.5, f() - 0.5, 1.0).normalize(),
            kd: Vec3::new(f(), f(), f()),
            strength: 0.1 + f(),
        }
    }

    #[test]
    fn every_node_bounds_its_points_and_each_material_has_its_tree() {
        let (a, b) = (
            Material::diffuse("a", Vec3::splat(0.5)),
            Material::diffuse("b", Vec3::splat(0.3)),
        );
        let mut rng = Rng::new(5, Stream::Camera, &[]);
        // Surface points of two materials, and a medium's scattering points (whose tree is
        // built along a line).
        let volume_material = &crate::scene::VOLUME_MATERIAL;
        let points: Vec<Point> = (0..40)
            .map(|i| {
                let material = match i {
                    _ if i % 3 == 0 => &b,
                    _ if i % 4 == 1 => volume_material,
                    _ => &a,
                };
                point(&mut rng, material)
            })
            .collect();
        let leaves: Vec<(&Material, GatherNode)> = points
            .iter()
            .map(|p| {
                let volume = std::ptr::eq(p.material, volume_material);
                let leaf = GatherNode::leaf(p.strength, p.p, p.n, p.wo, p.kd, volume, 0.0);
                (p.material, leaf)
            })
            .collect();
        let forest = GatherForest::build(&leaves, 1, 7, 1);
        // Materials in the order they first appear: point 0 is b, point 1 in the medium.
        assert_eq!(forest.trees.len(), 3);
        assert!(std::ptr::eq(forest.trees[0].material, &b));
        assert!(forest.trees[1].volume() && !forest.trees[0].volume());
        let mut seen = vec![false; points.len()];
        for tree in &forest.trees {
            assert_eq!(tree.nodes.len(), 2 * tree.points.len() - 1);
            // The leaves below each node, found by walking down.
            fn below(tree: &GatherTree, node: u32, out: &mut Vec<u32>) {
                match tree.nodes[node as usize].children {
                    None => out.push(tree.points[node as usize]),
                    Some([l, r]) => {
                        below(tree, l, out);
                        below(tree, r, out);
                    }
                }
            }
            for (i, node) in tree.nodes.iter().enumerate() {
                let mut members = Vec::new();
                below(tree, i as u32, &mut members);
                let strength: f32 = members.iter().map(|&m| points[m as usize].strength).sum();
                assert!((node.strength - strength).abs() <= 1e-5 * strength);
                for &m in &members {
                    let p = &points[m as usize];
                    assert!(std::ptr::eq(p.material, tree.material));
                    assert!(node.bbox.contains(p.p));
                    assert!(node.normal.contains(p.n) && node.view.contains(p.wo));
                    assert!(p.kd.cmple(node.kd).all());
                }
                // Every set's representative is one of the node's points.
                for set in 0..GATHER_SETS {
                    assert!(members.contains(&tree.representative(i as u32, set)));
                }
            }
            for &p in &tree.points {
                assert!(!seen[p as usize]);
                seen[p as usize] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        // A point in a medium: every direction is a "normal".
        let volume = GatherNode::leaf(1.0, Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::ONE, true, 0.0);
        assert!(volume.normal.contains(-Vec3::Z) && volume.normal.contains(Vec3::Y));
    }
}
