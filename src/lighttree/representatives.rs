//! Representatives of a binary tree's clusters (Walter et al. 2005, section 4.1): each
//! cluster takes the representative of one child, chosen with probability proportional to
//! the child's weight (a light's luminous intensity, a gather point's strength), so that a
//! refinement reuses the parent's representative in one child. Shared by the light trees and
//! the gather trees of multidimensional lightcuts.

use std::ops::Range;

use rayon::prelude::*;

use super::hierarchy::PARALLEL;
use crate::sampling::Rng;

/// Independent sets of representatives of every cluster of a tree whose nodes are the leaves
/// (node i < `leaves` is leaf i) then the clusters in merge order.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Representatives {
    leaves: usize,
    sets: usize,
    /// The representative (a leaf) of cluster `c` in set `s`: `of[(c - leaves) * sets + s]`.
    #[serde(with = "crate::flat::compact")]
    of: Vec<u32>,
}

impl Representatives {
    /// Which child of a cluster each of `sets` (1 to 64) representative sets takes its
    /// representative from, the first child (of weight `wa`) with probability
    /// `wa / (wa + wb)` (weights below 0 count as 0, and equal when both are 0): bit s set
    /// for the first. `rng` is the cluster's generator: one draw per set, set 0 first, so
    /// that set 0 is the same for any number of sets.
    pub fn choose(wa: f32, wb: f32, sets: usize, mut rng: Rng) -> u64 {
        debug_assert!((1..=64).contains(&sets), "one bit per set");
        let (wa, wb) = (wa.max(0.0), wb.max(0.0));
        let p_a = if wa + wb > 0.0 { wa / (wa + wb) } else { 0.5 };
        (0..sets).fold(0u64, |bits, s| bits | ((rng.next_f32() < p_a) as u64) << s)
    }

    /// The `sets` (at least 1) sets of the tree of `leaves` leaves whose merge k (cluster
    /// `leaves + k`) joins `merges[k]`, made in `rounds` (see
    /// [`rounds`](super::hierarchy::rounds)), each cluster's children chosen by
    /// `choices[k]` ([`choose`](Self::choose)).
    pub fn from_choices(
        leaves: usize,
        merges: &[[u32; 2]],
        rounds: &[Range<usize>],
        sets: usize,
        choices: &[u64],
    ) -> Representatives {
        let sets = sets.max(1);
        // Filled round by round: a cluster's representatives are looked up in its children,
        // which earlier rounds put in place.
        let mut of = vec![0; merges.len() * sets];
        for round in rounds {
            let (done, todo) = of.split_at_mut(round.start * sets);
            let fill = |(out, (&[a, b], bits)): (&mut [u32], (&[u32; 2], &u64))| {
                for (s, r) in out.iter_mut().enumerate() {
                    let child = if bits >> s & 1 == 1 { a } else { b };
                    *r = lookup(done, leaves, sets, child, s);
                }
            };
            let todo = &mut todo[..round.len() * sets];
            let (merged, chosen) = (&merges[round.clone()], &choices[round.clone()]);
            if round.len() < PARALLEL {
                todo.chunks_exact_mut(sets)
                    .zip(merged.iter().zip(chosen))
                    .for_each(fill);
            } else {
                todo.par_chunks_exact_mut(sets)
                    .zip(merged.par_iter().zip(chosen))
                    .for_each(fill);
            }
        }
        Representatives { leaves, sets, of }
    }

    /// The representative of `node` in set `set` (taken modulo the number of sets): a leaf,
    /// itself for a leaf.
    pub fn get(&self, node: u32, set: usize) -> u32 {
        // The set is almost always in range: spare the division then.
        let set = if set < self.sets {
            set
        } else {
            set % self.sets
        };
        lookup(&self.of, self.leaves, self.sets, node, set)
    }

    /// The number of sets.
    pub fn sets(&self) -> usize {
        self.sets
    }

    /// Whether these are the representatives of a tree of `nodes` nodes over `leaves`
    /// leaves, so that [`Representatives::get`] of any of its nodes stays in bounds: at least
    /// one set, and one entry per set for each cluster. (A decoded prepared file holds
    /// whatever it holds: an entry short panicked its check, found by its fuzz target.)
    pub fn fit(&self, nodes: usize, leaves: usize) -> bool {
        self.leaves == leaves
            && self.sets >= 1
            && nodes
                .checked_sub(leaves)
                .and_then(|clusters| clusters.checked_mul(self.sets))
                == Some(self.of.len())
    }
}

/// The representative of `node` in set `set` (< `sets`) of a tree of `leaves` leaves whose
/// clusters' representatives, `sets` per cluster in merge order, begin `of`: a leaf is its
/// own.
fn lookup(of: &[u32], leaves: usize, sets: usize, node: u32, set: usize) -> u32 {
    let i = node as usize;
    if i < leaves {
        node
    } else {
        of[(i - leaves) * sets + set]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn representatives_fit_only_a_tree_with_an_entry_per_set_for_each_cluster() {
        // Three leaves and two clusters, two sets: four entries.
        let reps = |leaves, sets, entries| Representatives {
            leaves,
            sets,
            of: vec![0; entries],
        };
        assert!(reps(3, 2, 4).fit(5, 3));
        assert!(!reps(3, 2, 3).fit(5, 3), "an entry short");
        assert!(!reps(3, 2, 5).fit(5, 3), "an entry over");
        assert!(!reps(2, 2, 4).fit(5, 3), "other leaves");
        assert!(!reps(3, 0, 0).fit(5, 3), "no set");
        assert!(!reps(3, 2, 4).fit(2, 3), "fewer nodes than leaves");
    }
}
