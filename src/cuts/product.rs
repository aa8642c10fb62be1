//! Cut selection over a pixel's product graph (Walter et al. 2006, sections 3 and 4; notes
//! section 5): a node is a pair (gather cluster, light cluster) standing for every pair of a
//! gather point and a light below them; its estimate is the representative pair's
//! M * G * V times the gather cluster's strength and the light cluster's intensity, its error
//! bound the light cluster's bound over the gather cluster's box, cones and reflectance times
//! that strength. The cut starts at every (gather root, light root) and refines the pair of
//! largest bound, splitting one side, until every bound is below the threshold times the
//! pixel's estimate.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::bounds::{ConeFrame, Receiver};
use super::cut::{CutStats, Term};
use super::gather_receiver::GatherReceiver;
use super::packed::{PackedNode, PackedTree, PackedTrees};
use super::pending::{NO_RAY, PendingRays, heap_bound, heap_key, heap_slot};
use super::portal_cones::PortalCones;
use crate::color::luminance;
use crate::embree::ShadowRay;
use crate::gather::{GATHER_SETS, GatherForest, GatherNode, GatherTree};
use crate::lighttree::{LightKind, LightTree, Node};
use crate::scene::{CutSettings, Portals};

/// A pair of the cut.
#[derive(Clone, Copy, Debug)]
struct Pair {
    /// M * G of the representative pair (unshadowed): shared with the child that keeps both
    /// representatives.
    rep_mg: Vec3,
    /// `rep_mg` times the light cluster's intensity and the gather cluster's strength: the
    /// estimate if the representative pair is visible.
    estimate: Vec3,
    /// The luminance of its M * G that clamping took.
    rep_clamped: f32,
    /// The representative pair's shadow ray (an index into the cut's rays), or [`NO_RAY`].
    ray: u32,
    /// The representative pair: a gather point and a light.
    rep: (u32, u32),
    gather_tree: u32,
    gather: u32,
    light_tree: u8,
    light: u32,
    /// Where the light node's packed record is ([`record`]).
    light_at: u32,
}

impl Pair {
    /// The estimate of the luminance clamping took from the pair's contributions, if its
    /// representative pair is visible.
    fn clamped(&self, g: &GatherNode, l: &Node) -> f32 {
        if self.rep_clamped == 0.0 {
            0.0
        } else {
            self.rep_clamped * luminance(l.intensity) * g.strength
        }
    }
}

/// [`Pair::light_at`] of a light tree's root.
const ROOT: u32 = u32::MAX;

/// The packed record of the node at `at` in `tree`: its root ([`ROOT`]), or side `at & 1`
/// of the pair of children in slot `at >> 1`.
fn record<'t>(tree: &'t PackedTree, at: u32) -> &'t PackedNode {
    if at == ROOT {
        &tree.root
    } else {
        &tree.pair(at >> 1)[(at & 1) as usize]
    }
}

/// A cut's working memory (as the lightcut's: `cut::Scratch`), kept per thread between
/// pixels so that the steady state allocates nothing.
#[derive(Default)]
struct Scratch {
    /// Refinable pairs by [`heap_key`].
    heap: BinaryHeap<u64>,
    /// Every pair made; heap keys and `settled` index it.
    pairs: Vec<Pair>,
    /// Pairs that are final: two leaves (exact), and pairs of bound zero.
    settled: Vec<u32>,
    /// The representative pairs' shadow rays.
    rays: PendingRays,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// The representative pair of (gather node `g` of `gtree`, light node `l` of `ltree`): the
/// light is `l`'s representative in the set of `g`'s first representative point (at a gather
/// leaf, the set its eye ray uses in lightcuts); the point is `g`'s representative in the set
/// that light names, so that pairs of one gather cluster with different light clusters use
/// different points and their errors average out. Refining either side keeps the pair in at
/// least one child whenever the child keeps both representatives, which the caller checks.
fn representative_pair(
    gtree: &GatherTree,
    g: u32,
    ltree: &LightTree,
    l: u32,
    set_of: &impl Fn(u32) -> usize,
) -> (u32, u32) {
    let light = ltree.representative(l, set_of(gtree.representative(g, 0)));
    // A multiplicative hash of the light spreads neighbouring indices over the sets.
    let set = ((light as u64 ^ (ltree.kind as u64) << 32).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 58)
        as usize
        % GATHER_SETS;
    (gtree.representative(g, set), light)
}

/// How much larger a light cluster must look than the gather cluster it is paired with for
/// the light side to be split. Splitting the gather side more readily spends shadow rays on
/// more gather points per light cluster, whose errors average out: on the Cornell box at
/// 16 gather points per pixel, threshold 0.02 and max_cut 2000, factors 1, 2, 4 and 8 give a
/// relative RMSE against brute force of 1.74%, 1.35%, 1.16% and 1.11% for 7.5, 7.8, 8.0 and
/// 8.0 shadow rays per eye ray (splitting the gather side down to its leaves first: 1.36%;
/// comparing box diagonals alone, factor 1: 2.58%); docs/benchmarks.md, "Multidimensional
/// lightcuts".
const GATHER_PREFERENCE: f32 = 4.0;

/// Whether to refine `(g, l)` by splitting the light side (else the gather side): a leaf is
/// never split; otherwise the light side when its cluster looks [`GATHER_PREFERENCE`] times
/// larger than the gather cluster, each measured by its box diagonal plus the spread its
/// cone of normals gives over the distance between the two (directional lights: the chord of
/// their directions against the spread of the gather normals), so that the side that makes
/// the bound loose is the one refined (Walter et al. 2006, section 4.2: refine the larger).
///
/// A medium's scattering points have no normals: their phase function is the same toward
/// every light, so a cluster of them spreads only by its extent. Against point lights that
/// is its box diagonal; against directional lights, which have no distance to set it
/// against, its box diagonal over its gather tree's root's (`volume`: that diagonal, for a
/// tree of scattering points; the scale the gather trees' builder measures normals against
/// too) stands in for the angle its extent subtends from what shadows it. On the fog scene at 0.02, against brute force on
/// 300 pixels (seeds 1, 2 and 3): 1.68%, 1.60% and 1.68% relative RMSE for 271, 283 and 278
/// shadow rays per pixel, where the whole sphere's spread (the gather side always split
/// first) gave 2.21%, 2.49% and 2.47% for 269, 286 and 276, and no spread (the light side
/// always first) 3.81%, 3.50% and 4.00% (docs/benchmarks.md, "The fog's pairs").
///
/// `normals` is the frame of `g`'s cone of normals.
fn split_light(
    kind: LightKind,
    g: &GatherNode,
    normals: &ConeFrame,
    volume: Option<f32>,
    l: &PackedNode,
) -> bool {
    match g.children {
        None => return true,
        _ if l.is_leaf() => return false,
        _ => {}
    }
    let l_box = l.bbox();
    let g_diag = g.bbox.diagonal_squared().sqrt();
    let l_diag = l_box.diagonal_squared().sqrt();
    match kind {
        LightKind::Directional => {
            let g_spread = match volume {
                Some(root_diagonal) => g_diag / root_diagonal.max(f32::MIN_POSITIVE),
                None => spread(normals),
            };
            l_diag >= GATHER_PREFERENCE * g_spread
        }
        LightKind::Omni | LightKind::Oriented => {
            let distance = (l_box.centre() - g.bbox.centre()).length();
            let l_cone = if kind == LightKind::Oriented {
                spread(&l.cone)
            } else {
                0.0
            };
            let g_spread = match volume {
                Some(_) => 0.0,
                None => spread(normals),
            };
            let l_size = l_diag + distance * l_cone;
            let g_size = g_diag + distance * g_spread;
            l_size >= GATHER_PREFERENCE * g_size
        }
    }
}

/// The chord 2 sin(min(beta, pi / 2)) that the directions of a cone of half-angle beta span,
/// from the sine its frame holds.
fn spread(cone: &ConeFrame) -> f32 {
    use std::f32::consts::FRAC_PI_2;
    if cone.half_angle() <= FRAC_PI_2 {
        2.0 * cone.sin()
    } else {
        2.0 * FRAC_PI_2.sin()
    }
}

/// Node `node` of `tree` (its packed record `packed`) as the pairs with gather points of
/// shutter times `times` see it: its box around where its lights are over those times
/// ([`LightTree::bbox_over`]; the record itself, borrowed, where nothing moves).
fn at_times<'t>(
    tree: &LightTree,
    node: u32,
    packed: &'t PackedNode,
    times: [f32; 2],
) -> Cow<'t, PackedNode> {
    if tree.moves() {
        Cow::Owned(PackedNode {
            pair: packed.pair,
            ..PackedNode::new(&Node {
                bbox: tree.bbox_over(node, times),
                ..tree.nodes[node as usize]
            })
        })
    } else {
        Cow::Borrowed(packed)
    }
}

/// What the bounds see of node `node` of `tree`: a box of points with cones of normals and
/// views, the tree's material and the largest reflectance.
fn receiver<'a>(tree: &GatherTree<'a>, node: u32) -> Receiver<'a> {
    let n = &tree.nodes[node as usize];
    Receiver {
        bbox: n.bbox,
        normal: n.normal,
        view: n.view,
        material: tree.material,
        kd: n.kd,
    }
}

/// What a product cut makes its pairs from: the pixel's gather trees, the light trees, each
/// gather tree's first node in the cut's views of gather clusters (`offsets`) and its
/// portals' cones, and the representatives' sets and M * G.
struct Maker<'m, 'g, 'l, S, T> {
    gather: &'m GatherForest<'g>,
    lights: &'m PackedTrees<'l>,
    offsets: &'m [usize],
    cones: &'m [Option<PortalCones>],
    set_of: &'m S,
    term: &'m mut T,
}

impl<'g, S, T> Maker<'_, 'g, '_, S, T>
where
    S: Fn(u32) -> usize,
    T: FnMut(u32, LightKind, u32) -> Option<Term>,
{
    /// Makes the pair (gather node g of tree gt, light node l of tree lt at its packed
    /// record `light_at`), with the parent's representative pair when it keeps it, and adds
    /// its estimate to `total`; nothing if it cannot contribute. Inlined: it runs twice per
    /// refinement, and a call passes a dozen arguments.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn visit(
        &mut self,
        s: &mut Scratch,
        receivers: &mut [Option<GatherReceiver<'g>>],
        gt: u32,
        g: u32,
        lt: u8,
        (l, light_at): (u32, u32),
        shared: Option<((u32, u32), Vec3, f32, u32)>,
        stats: &mut CutStats,
        total: &mut Vec3,
    ) {
        stats.nodes_visited += 1;
        let gtree = &self.gather.trees[gt as usize];
        let packed = self.lights.tree(lt as usize);
        let ltree = packed.tree;
        let gn = &gtree.nodes[g as usize];
        let ln = &*at_times(ltree, l, record(packed, light_at), gn.time);
        let exact = gn.children.is_none() && ln.is_leaf();
        let blocked = || {
            ltree.kind == LightKind::Directional
                && self.cones[gt as usize]
                    .as_ref()
                    .is_some_and(|c| !c.may_pass(-ln.centre, ln.half))
        };
        let bound = if exact {
            0.0
        } else if blocked() {
            return;
        } else {
            let r = receivers[self.offsets[gt as usize] + g as usize]
                .get_or_insert_with(|| GatherReceiver::new(&receiver(gtree, g)));
            gn.strength * r.bound(ltree.kind, ln)
        };
        if !exact && bound == 0.0 {
            return;
        }
        stats.size += 1;
        let slot = s.pairs.len() as u32;
        let rep = representative_pair(gtree, g, ltree, l, self.set_of);
        let (rep_mg, rep_clamped, ray) = match shared {
            Some((parent, mg, clamped, ray)) if parent == rep => {
                s.rays.hand_over(ray, slot);
                (mg, clamped, ray)
            }
            _ => match (self.term)(rep.0, ltree.kind, rep.1) {
                Some((mg, clamped, Some(r))) => (mg, clamped, s.rays.push(r, slot)),
                // Known blocked (no portal admits its ray) or M * G exactly zero.
                Some((_, _, None)) | None => (Vec3::ZERO, 0.0, NO_RAY),
            },
        };
        let p = Pair {
            rep_mg,
            estimate: rep_mg * Vec3::from(ln.intensity) * gn.strength,
            rep_clamped,
            ray,
            rep,
            gather_tree: gt,
            gather: g,
            light_tree: lt,
            light: l,
            light_at,
        };
        *total += s.rays.value(p.ray, p.estimate);
        s.pairs.push(p);
        if bound > 0.0 {
            s.heap.push(heap_key(bound, slot));
        } else {
            s.settled.push(slot);
        }
    }
}

/// Selects a cut through the product of the pixel's gather trees `gather` and the light
/// trees `lights` (packed over the whole shutter) and returns its estimate of the pixel's
/// reflected radiance (strengths included). Refinement stops when every pair's bound is at most `settings.threshold` times
/// the estimate plus `direct` (the luminance the pixel has besides reflected light).
/// `set_of(point)` is the light trees' representative set a gather point uses;
/// `term(point, kind, light)` gives M * G between gather point `point` and one light, the
/// luminance of the M * G that VPL clamping took and the shadow ray (`None` where M * G is
/// exactly zero); `trace(rays, blocked)` traces a batch of those rays. The batches are made
/// as the lightcut's are ([`select_cut`](super::select_cut)): the refinements of the
/// sequential algorithm, the rays traced when an upper estimate counting pending ones as
/// visible says stop. In a scene with `portals`, a pair of directional lights none of whose
/// directions meets a portal from its gather tree's box is bounded by 0 and leaves the cut
/// (each of its lights' rays would miss every portal: `ShadingPoint::directional`).
#[allow(clippy::too_many_arguments)]
pub fn select_product_cut<'g>(
    gather: &GatherForest<'g>,
    lights: &PackedTrees,
    settings: CutSettings,
    direct: f32,
    portals: &Portals,
    set_of: impl Fn(u32) -> usize,
    mut term: impl FnMut(u32, LightKind, u32) -> Option<Term>,
    mut trace: impl FnMut(&[ShadowRay], &mut [bool]),
) -> (Vec3, CutStats) {
    // Each gather cluster's view for the bounds, made the first time a pair needs it (a
    // cluster meets many light clusters).
    let offsets: Vec<usize> = gather
        .trees
        .iter()
        .scan(0, |n, t| {
            let first = *n;
            *n += t.nodes.len();
            Some(first)
        })
        .collect();
    let mut receivers: Vec<Option<GatherReceiver>> =
        vec![None; gather.trees.iter().map(|t| t.nodes.len()).sum()];
    // The portals from each gather tree's whole box, which holds every cluster of the tree:
    // a pixel's points lie within its footprint (or its circle of confusion), so one set of
    // cones per tree culls nearly what one per cluster would, for a handful per pixel.
    let cones: Vec<Option<PortalCones>> = gather
        .trees
        .iter()
        .map(|t| PortalCones::around(portals, t.nodes[t.root() as usize].bbox))
        .collect();
    let mut maker = Maker {
        gather,
        lights,
        offsets: &offsets,
        cones: &cones,
        set_of: &set_of,
        term: &mut term,
    };
    let mut stats = CutStats::default();
    SCRATCH.with_borrow_mut(|s| {
        s.heap.clear();
        s.pairs.clear();
        s.settled.clear();
        s.rays.clear();
        let mut total = Vec3::ZERO;
        for (gt, gtree) in gather.trees.iter().enumerate() {
            for lt in 0..3u8 {
                let Some(packed) = &lights.by_kind[lt as usize] else {
                    continue;
                };
                let (g, l) = (gtree.root(), (packed.root_id, ROOT));
                maker.visit(
                    s,
                    &mut receivers,
                    gt as u32,
                    g,
                    lt,
                    l,
                    None,
                    &mut stats,
                    &mut total,
                );
            }
        }
        let over = |key: u64, total: Vec3| {
            heap_bound(key) > settings.threshold * (luminance(total) + direct)
        };
        loop {
            while let Some(&top) = s.heap.peek() {
                if !over(top, total) || stats.size >= settings.max_cut {
                    break;
                }
                s.heap.pop();
                stats.size -= 1;
                let parent = s.pairs[heap_slot(top) as usize];
                total -= s.rays.value(parent.ray, parent.estimate);
                s.rays.release(parent.ray);
                let gtree: &GatherTree = &gather.trees[parent.gather_tree as usize];
                let packed = lights.tree(parent.light_tree as usize);
                let gn = &gtree.nodes[parent.gather as usize];
                let ln = &*at_times(
                    packed.tree,
                    parent.light,
                    record(packed, parent.light_at),
                    gn.time,
                );
                // A child whose representative pair is the parent's reuses its value.
                let shared = Some((parent.rep, parent.rep_mg, parent.rep_clamped, parent.ray));
                // A tree of scattering points splits by its root's diagonal.
                let volume = gtree.volume().then(|| {
                    gtree.nodes[gtree.root() as usize]
                        .bbox
                        .diagonal_squared()
                        .sqrt()
                });
                // The pair was bounded, so its gather cluster's view is made.
                let normals = receivers
                    [offsets[parent.gather_tree as usize] + parent.gather as usize]
                    .as_ref()
                    .expect("a bounded pair's gather cluster has its view")
                    .normals();
                let children: [(u32, (u32, u32)); 2] =
                    if split_light(packed.kind(), gn, normals, volume, ln) {
                        let [a, b] = ln.children;
                        [
                            (parent.gather, (a, 2 * ln.pair)),
                            (parent.gather, (b, 2 * ln.pair + 1)),
                        ]
                    } else {
                        let light = (parent.light, parent.light_at);
                        gn.children.expect("a gather cluster").map(|c| (c, light))
                    };
                let (gt, lt) = (parent.gather_tree, parent.light_tree);
                for (g, l) in children {
                    maker.visit(
                        s,
                        &mut receivers,
                        gt,
                        g,
                        lt,
                        l,
                        shared,
                        &mut stats,
                        &mut total,
                    );
                }
            }
            let (pairs, rays) = (&s.pairs, &mut s.rays);
            if !rays.trace(&mut trace, |owner| total -= pairs[owner as usize].estimate) {
                // Every estimate exact: the stop is final.
                break;
            }
            stats.batches += 1;
        }
        stats.at_max_cut = s.heap.peek().is_some_and(|&top| over(top, total));
        // Summed afresh: `total` has had estimates added and taken away.
        let mut radiance = Vec3::ZERO;
        let slots: Vec<u32> = s
            .settled
            .iter()
            .copied()
            .chain(s.heap.iter().map(|&k| heap_slot(k)))
            .collect();
        for slot in slots {
            let p = &s.pairs[slot as usize];
            radiance += s.rays.value(p.ray, p.estimate);
            if s.rays.visible(p.ray) {
                let gn = &gather.trees[p.gather_tree as usize].nodes[p.gather as usize];
                stats.clamped += p.clamped(
                    gn,
                    &lights.tree(p.light_tree as usize).tree.nodes[p.light as usize],
                );
            }
        }
        (radiance, stats)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Aabb, Cone};

    /// A gather cluster over `bbox` with normals in `normal`.
    fn gather(bbox: Aabb, normal: Cone) -> GatherNode {
        GatherNode {
            strength: 1.0,
            bbox,
            normal,
            view: Cone::of(Vec3::Z),
            kd: Vec3::ONE,
            time: [0.0; 2],
            children: Some([0, 1]),
        }
    }

    /// The frame of a gather cluster's normals.
    fn frame(g: &GatherNode) -> ConeFrame {
        ConeFrame::new(g.normal)
    }

    /// A light cluster over `bbox` (positions, or directions for directional lights).
    fn light(bbox: Aabb) -> PackedNode {
        PackedNode::new(&Node {
            intensity: Vec3::ONE,
            bbox,
            cone: Cone::of(Vec3::Y),
            children: Some([0, 1]),
            clamp_distance_squared: 0.0,
        })
    }

    #[test]
    fn scattering_points_spread_by_their_extent_not_by_a_cone_of_normals() {
        let sphere = Cone {
            axis: Vec3::Z,
            half_angle: std::f32::consts::PI,
        };
        let segment = |length: f32| Aabb {
            min: Vec3::ZERO,
            max: Vec3::new(length, 0.0, 0.0),
        };
        // A sky of directions over a hemisphere: chord 3 (its box diagonal).
        let sky = light(Aabb {
            min: Vec3::new(-1.0, 0.0, -1.0),
            max: Vec3::new(1.0, 1.0, 1.0),
        });
        let root = 1000.0;
        let (whole, eighth) = (
            gather(segment(root), sphere),
            gather(segment(root / 8.0), sphere),
        );
        // As a surface cluster with normals all round it would always split itself first.
        assert!(!split_light(
            LightKind::Directional,
            &whole,
            &frame(&whole),
            None,
            &sky
        ));
        assert!(!split_light(
            LightKind::Directional,
            &eighth,
            &frame(&eighth),
            None,
            &sky
        ));
        // As scattering points: the whole segment (spread 1, 3 < 4 x 1) first, an eighth of it
        // (spread 1/8, 3 >= 4 / 8) after the sky.
        assert!(!split_light(
            LightKind::Directional,
            &whole,
            &frame(&whole),
            Some(root),
            &sky
        ));
        assert!(split_light(
            LightKind::Directional,
            &eighth,
            &frame(&eighth),
            Some(root),
            &sky
        ));
        // Against point lights 10 units across and 500 away: a surface cluster's cone of
        // normals counts over the distance (10 < 4 x (125 + 500 x 2)), scattering points'
        // extent alone (10 >= 4 x 2, but not 10 >= 4 x 125).
        let lamps = light(Aabb {
            min: Vec3::new(0.0, 500.0, 0.0),
            max: Vec3::new(10.0, 500.0, 0.0),
        });
        let (short, long) = (
            gather(segment(2.0), sphere),
            gather(segment(root / 8.0), sphere),
        );
        assert!(!split_light(
            LightKind::Omni,
            &long,
            &frame(&long),
            None,
            &lamps
        ));
        assert!(split_light(
            LightKind::Omni,
            &short,
            &frame(&short),
            Some(root),
            &lamps
        ));
        assert!(!split_light(
            LightKind::Omni,
            &long,
            &frame(&long),
            Some(root),
            &lamps
        ));
    }
}
