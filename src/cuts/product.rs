//! Cut selection over a pixel's product graph (Walter et al. 2006, sections 3 and 4; notes
//! section 5): a node is a pair (gather cluster, light cluster) standing for every pair of a
//! gather point and a light below them; its estimate is the representative pair's
//! M * G * V times the gather cluster's strength and the light cluster's intensity, its error
//! bound the light cluster's bound over the gather cluster's box, cones and reflectance times
//! that strength. The cut starts at every (gather root, light root) and refines the pair of
//! largest bound, splitting one side, until every bound is below the threshold times the
//! pixel's estimate.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::bounds::cluster_bound;
use super::cut::{CutSettings, CutStats};
use crate::color::luminance;
use crate::gather::{GATHER_SETS, GatherForest, GatherNode, GatherTree};
use crate::lighttree::{LightKind, LightTree, LightTrees, Node};

/// A refinable pair of the cut.
#[derive(Clone, Copy, Debug)]
struct Pair {
    bound: f32,
    estimate: Vec3,
    /// Visible M * G of the representative pair: shared with the child that keeps both
    /// representatives.
    rep_value: Vec3,
    /// The luminance of its M * G * V that clamping took.
    rep_clamped: f32,
    /// The representative pair: a gather point and a light.
    rep: (u32, u32),
    gather_tree: u32,
    gather: u32,
    light_tree: u8,
    light: u32,
}

impl Pair {
    /// The estimate of the luminance clamping took from the pair's contributions.
    fn clamped(&self, g: &GatherNode, l: &Node) -> f32 {
        if self.rep_clamped == 0.0 {
            0.0
        } else {
            self.rep_clamped * luminance(l.intensity) * g.strength
        }
    }
}

impl PartialEq for Pair {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Pair {}
impl PartialOrd for Pair {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Pair {
    /// Largest bound first; ties by the nodes, so that the cut never depends on the heap.
    fn cmp(&self, o: &Self) -> Ordering {
        self.bound
            .total_cmp(&o.bound)
            .then(o.gather_tree.cmp(&self.gather_tree))
            .then(o.gather.cmp(&self.gather))
            .then(o.light_tree.cmp(&self.light_tree))
            .then(o.light.cmp(&self.light))
    }
}

thread_local! {
    /// Each rendering thread's heap, kept between pixels so that the steady state allocates
    /// nothing.
    static HEAP: RefCell<BinaryHeap<Pair>> = const { RefCell::new(BinaryHeap::new()) };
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
fn split_light(kind: LightKind, g: &GatherNode, l: &Node) -> bool {
    match (g.children, l.children) {
        (None, _) => return true,
        (_, None) => return false,
        _ => {}
    }
    let spread = |half_angle: f32| 2.0 * half_angle.min(std::f32::consts::FRAC_PI_2).sin();
    let g_spread = spread(g.normal.half_angle);
    let l_diag = l.bbox.diagonal_squared().sqrt();
    match kind {
        LightKind::Directional => l_diag >= GATHER_PREFERENCE * g_spread,
        LightKind::Omni | LightKind::Oriented => {
            let distance = (l.bbox.centre() - g.bbox.centre()).length();
            let l_cone = if kind == LightKind::Oriented {
                spread(l.cone.half_angle)
            } else {
                0.0
            };
            let l_size = l_diag + distance * l_cone;
            let g_size = g.bbox.diagonal_squared().sqrt() + distance * g_spread;
            l_size >= GATHER_PREFERENCE * g_size
        }
    }
}

/// Selects a cut through the product of the pixel's gather trees `gather` and the light
/// trees `lights` and returns its estimate of the pixel's reflected radiance (strengths
/// included). Refinement stops when every pair's bound is at most `settings.threshold` times
/// the estimate plus `direct` (the luminance the pixel has besides reflected light).
/// `set_of(point)` is the light trees' representative set a gather point uses;
/// `visible_term(point, kind, light)` returns M * G * V between gather point `point` and one
/// light (tracing its shadow ray) and the luminance of the M * G * V that VPL clamping took
/// from it; it is called once for each representative pair the cut needs, never for a pair
/// whose bound is zero.
pub fn select_product_cut(
    gather: &GatherForest,
    lights: &LightTrees,
    settings: CutSettings,
    direct: f32,
    set_of: impl Fn(u32) -> usize,
    mut visible_term: impl FnMut(u32, LightKind, u32) -> (Vec3, f32),
) -> (Vec3, CutStats) {
    let by_index = [&lights.omni, &lights.oriented, &lights.directional];
    let light_tree = |t: u8| {
        by_index[t as usize]
            .as_ref()
            .expect("pairs come from existing trees")
    };
    let mut stats = CutStats::default();
    // Radiance of the pairs that are final: two leaves (exact) and zero-bound pairs.
    let mut settled = Vec3::ZERO;
    let mut settled_clamped = 0.0;
    let mut total = Vec3::ZERO;
    HEAP.with_borrow_mut(|heap| {
        heap.clear();
        // The pair (gather node g of tree gt, light node l of tree lt), evaluated with the
        // representative pair's value when the parent's is shared; `None` if it cannot
        // contribute.
        let mut visit = |gt: u32,
                         g: u32,
                         lt: u8,
                         l: u32,
                         shared: Option<((u32, u32), Vec3, f32)>,
                         stats: &mut CutStats|
         -> Option<Pair> {
            stats.nodes_visited += 1;
            let (gtree, ltree) = (&gather.trees[gt as usize], light_tree(lt));
            let (gn, ln) = (&gtree.nodes[g as usize], &ltree.nodes[l as usize]);
            let exact = gn.children.is_none() && ln.children.is_none();
            let bound = if exact {
                0.0
            } else {
                gn.strength * cluster_bound(ltree.kind, &gtree.receiver(g), ln)
            };
            if !exact && bound == 0.0 {
                return None;
            }
            stats.size += 1;
            let rep = representative_pair(gtree, g, ltree, l, &set_of);
            let (rep_value, rep_clamped) = match shared {
                Some((parent, value, clamped)) if parent == rep => (value, clamped),
                _ => visible_term(rep.0, ltree.kind, rep.1),
            };
            Some(Pair {
                bound,
                estimate: rep_value * ln.intensity * gn.strength,
                rep_value,
                rep_clamped,
                rep,
                gather_tree: gt,
                gather: g,
                light_tree: lt,
                light: l,
            })
        };
        let place = |p: Pair,
                     heap: &mut BinaryHeap<Pair>,
                     settled: &mut Vec3,
                     settled_clamped: &mut f32,
                     total: &mut Vec3| {
            *total += p.estimate;
            if p.bound > 0.0 {
                heap.push(p);
            } else {
                let gn = &gather.trees[p.gather_tree as usize].nodes[p.gather as usize];
                *settled += p.estimate;
                *settled_clamped +=
                    p.clamped(gn, &light_tree(p.light_tree).nodes[p.light as usize]);
            }
        };
        for (gt, gtree) in gather.trees.iter().enumerate() {
            for lt in 0..3u8 {
                let Some(ltree) = by_index[lt as usize] else {
                    continue;
                };
                if let Some(p) = visit(gt as u32, gtree.root(), lt, ltree.root(), None, &mut stats)
                {
                    place(p, heap, &mut settled, &mut settled_clamped, &mut total);
                }
            }
        }
        while let Some(&top) = heap.peek() {
            if top.bound <= settings.threshold * (luminance(total) + direct) {
                break;
            }
            if stats.size >= settings.max_cut {
                stats.at_max_cut = true;
                break;
            }
            heap.pop();
            stats.size -= 1;
            total -= top.estimate;
            let gtree: &GatherTree = &gather.trees[top.gather_tree as usize];
            let ltree: &LightTree = light_tree(top.light_tree);
            let (gn, ln) = (
                &gtree.nodes[top.gather as usize],
                &ltree.nodes[top.light as usize],
            );
            // A child whose representative pair is the parent's reuses its value.
            let shared = Some((top.rep, top.rep_value, top.rep_clamped));
            let children: [(u32, u32); 2] = if split_light(ltree.kind, gn, ln) {
                ln.children
                    .expect("a light cluster")
                    .map(|c| (top.gather, c))
            } else {
                gn.children
                    .expect("a gather cluster")
                    .map(|c| (c, top.light))
            };
            for (g, l) in children {
                if let Some(p) = visit(top.gather_tree, g, top.light_tree, l, shared, &mut stats) {
                    place(p, heap, &mut settled, &mut settled_clamped, &mut total);
                }
            }
        }
        // Summed afresh: `total` has had estimates added and taken away.
        let mut radiance = settled;
        stats.clamped = settled_clamped;
        for p in heap.iter() {
            radiance += p.estimate;
            let gn = &gather.trees[p.gather_tree as usize].nodes[p.gather as usize];
            stats.clamped += p.clamped(gn, &light_tree(p.light_tree).nodes[p.light as usize]);
        }
        (radiance, stats)
    })
}
