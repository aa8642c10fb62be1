//! What reconstruction cuts (Walter et al. 2005, section 5) keep of a full cut at an image
//! sample, and how a cut at a nearby shading point reads it.
//!
//! A sample's cut says, for every node in or above it, whether the light there was seen:
//! a node in the cut as its representative's shadow ray found it; a node above the cut
//! (refined there) visible if everything under it in the cut was, blocked if everything
//! was, mixed otherwise. A node below a sample's cut takes its cut ancestor's answer, and
//! a node the sample never made (its bound was zero there) is unknown, unless its bound was
//! zero because its directions meet none of the scene's portals: then it is blocked. So is a
//! node whose representative's ray passes through no portal. (Taken as unknown, a blocked
//! sky would abstain, and two samples that see the sky would outvote the point's own shadow:
//! the kitchen's relative RMSE went from 2.4% to 6.6%.)
//!
//! At a shading point near some samples, the cut is selected as Lightcuts selects it (the
//! same bounds, threshold and representatives), and as each cluster is made the samples are
//! asked. A sample that knows nothing of the node abstains, and at least two must speak:
//! if they all say visible, its estimate counts without a shadow ray; if they all say
//! blocked, it is dropped and not refined. Otherwise its representative's shadow ray
//! decides, as in Lightcuts. So where the samples know nothing,
//! the cut is the Lightcut, bit for bit; what interpolation can get wrong is a shadow edge
//! that falls between samples that agree.

use super::cut::{CutObserver, Fate, Known, Made};

/// A node's visibility at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// In or below the cut, its representative visible.
    Visible,
    /// In or below the cut, its representative blocked.
    Blocked,
    /// In or below the cut with nothing traced, or never made (zero bound).
    Unknown,
    /// Above the cut, everything under it in the cut visible.
    AboveVisible,
    /// Above the cut, everything under it in the cut blocked.
    AboveBlocked,
    /// Above the cut, the rest.
    AboveMixed,
}

impl State {
    /// Whether the nodes below it take this state (it is in or below the cut).
    fn inherited(self) -> bool {
        matches!(self, State::Visible | State::Blocked | State::Unknown)
    }
}

/// The visibility a full cut found at an image sample, for every node in or above its cut.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SampleCut {
    /// An open-addressing hash table (linear probing, at most half full) of
    /// `(tree << 32 | node) + 1` per node, 0 where empty: a cut at a nearby point looks up
    /// every node it makes in or above the sample's cut, and a binary search over the cut's
    /// nodes measured a fifth of that cut's time on the Cornell box.
    keys: Vec<u64>,
    /// The node's state, by the same index.
    states: Vec<State>,
}

/// The slot of `key` in a table of `mask + 1` slots (Fibonacci hashing).
fn home(key: u64, mask: usize) -> usize {
    (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask
}

impl SampleCut {
    /// The cut whose clusters are `made` (in the order made, as
    /// [`CutObserver::finished`] gives them).
    pub fn new(made: &[Made]) -> SampleCut {
        // Children are made after their parents: in reverse order, every child is folded
        // into its parent before the parent is folded into its own.
        let mut state: Vec<Option<State>> = made
            .iter()
            .map(|m| match m.fate {
                Fate::Refined => None,
                Fate::Visible => Some(State::Visible),
                Fate::Blocked => Some(State::Blocked),
                Fate::Untested => Some(State::Unknown),
                Fate::Outside => Some(State::Blocked),
            })
            .collect();
        let mut children = vec![0u8; made.len()];
        for slot in (0..made.len()).rev() {
            let Some(parent) = made[slot].parent else {
                continue;
            };
            let p = parent as usize;
            children[p] += 1;
            let child = match state[slot] {
                Some(State::Visible | State::AboveVisible) => State::AboveVisible,
                Some(State::Blocked | State::AboveBlocked) => State::AboveBlocked,
                _ => State::AboveMixed,
            };
            state[p] = Some(match state[p] {
                None => child,
                Some(s) if s == child => s,
                Some(_) => State::AboveMixed,
            });
        }
        let size = (2 * made.len()).next_power_of_two().max(2);
        let mut table = SampleCut {
            keys: vec![0; size],
            states: vec![State::Unknown; size],
        };
        for ((m, s), &n) in made.iter().zip(&state).zip(&children) {
            let s = match s {
                // A refined node with a child of zero bound (never made, and not for
                // passing through no portal) holds lights nothing was learnt of.
                Some(_) if m.fate == Fate::Refined && n < 2 => State::AboveMixed,
                Some(s) => *s,
                None => State::AboveMixed,
            };
            let key = key(m.tree as usize, m.node);
            let mut i = home(key, size - 1);
            while table.keys[i] != 0 {
                i = (i + 1) & (size - 1);
            }
            table.keys[i] = key;
            table.states[i] = s;
        }
        table
    }

    /// Its state of node `node` of tree `tree`: `Unknown` for a node it never made.
    fn state(&self, tree: usize, node: u32) -> State {
        let key = key(tree, node);
        let mask = self.keys.len() - 1;
        let mut i = home(key, mask);
        loop {
            match self.keys[i] {
                0 => return State::Unknown,
                k if k == key => return self.states[i],
                _ => i = (i + 1) & mask,
            }
        }
    }
}

/// The table key of node `node` of tree `tree`: never 0.
fn key(tree: usize, node: u32) -> u64 {
    ((tree as u64) << 32 | node as u64) + 1
}

/// Records a full cut for [`SampleCut::new`], knowing nothing while it is made.
#[derive(Default)]
pub struct SampleRecorder {
    /// The clusters the cut made, once it is final.
    pub made: Vec<Made>,
}

impl CutObserver for SampleRecorder {
    fn known(&mut self, _: u32, _: Option<u32>, _: usize, _: u32) -> Known {
        Known::Unknown
    }

    const RECORDS: bool = true;

    fn finished(&mut self, made: &mut dyn Iterator<Item = Made>) {
        self.made.clear();
        self.made.extend(made);
    }
}

/// The most samples a shading point reads: the four corners of its block.
pub const MAX_NEIGHBOURS: usize = 4;

/// Answers a cut's questions from the cuts of up to [`MAX_NEIGHBOURS`] nearby samples: a
/// cluster is visible (or blocked) when every sample says so.
pub struct Neighbours<'s> {
    samples: [&'s SampleCut; MAX_NEIGHBOURS],
    count: usize,
    /// Per cluster made (by slot), each sample's state of its node.
    states: Vec<[State; MAX_NEIGHBOURS]>,
}

/// The memory of a [`Neighbours`], kept between cuts so that the steady state allocates
/// nothing.
#[derive(Default)]
pub struct NeighbourScratch(Vec<[State; MAX_NEIGHBOURS]>);

impl<'s> Neighbours<'s> {
    /// Reads `samples` (at least one, at most [`MAX_NEIGHBOURS`]), in `scratch`'s memory.
    pub fn new(samples: &[&'s SampleCut], scratch: NeighbourScratch) -> Neighbours<'s> {
        assert!(
            (1..=MAX_NEIGHBOURS).contains(&samples.len()),
            "1 to {MAX_NEIGHBOURS} samples"
        );
        let mut s = [samples[0]; MAX_NEIGHBOURS];
        s[..samples.len()].copy_from_slice(samples);
        let mut states = scratch.0;
        states.clear();
        Neighbours {
            samples: s,
            count: samples.len(),
            states,
        }
    }

    /// Its memory, for the next cut.
    pub fn into_scratch(self) -> NeighbourScratch {
        NeighbourScratch(self.states)
    }
}

impl CutObserver for Neighbours<'_> {
    fn known(&mut self, slot: u32, parent: Option<u32>, tree: usize, node: u32) -> Known {
        debug_assert_eq!(slot as usize, self.states.len(), "clusters in slot order");
        let mut states = [State::Unknown; MAX_NEIGHBOURS];
        let (mut visible, mut blocked, mut unknown) = (0, 0, 0);
        let above = parent.map(|p| self.states[p as usize]);
        for (k, (state, sample)) in states
            .iter_mut()
            .zip(&self.samples)
            .take(self.count)
            .enumerate()
        {
            // A node below the sample's cut is its cut ancestor; one in or above it is
            // looked up.
            *state = match above {
                Some(a) if a[k].inherited() => a[k],
                _ => sample.state(tree, node),
            };
            match *state {
                State::Visible | State::AboveVisible => visible += 1,
                State::Blocked | State::AboveBlocked => blocked += 1,
                State::Unknown => unknown += 1,
                State::AboveMixed => {}
            }
        }
        self.states.push(states);
        // A sample that knows nothing of the node (it never made it: its lights were below
        // the sample's horizon, or their M * G there was exactly zero) abstains; two must
        // speak.
        let informed = self.count - unknown;
        if informed >= 2 && visible == informed {
            Known::Visible
        } else if informed >= 2 && blocked == informed {
            Known::Blocked
        } else {
            Known::Unknown
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn made(tree: u8, node: u32, parent: Option<u32>, fate: Fate) -> Made {
        Made {
            tree,
            node,
            parent,
            fate,
        }
    }

    /// Root 0 refined into 1 and 2; 1 refined into 3 and 4: 3 visible, 4 visible, 2
    /// blocked. A second tree's root 0, one child never made (zero bound), the other
    /// visible.
    fn sample() -> SampleCut {
        SampleCut::new(&[
            made(0, 0, None, Fate::Refined),
            made(1, 0, None, Fate::Refined),
            made(0, 1, Some(0), Fate::Refined),
            made(0, 2, Some(0), Fate::Blocked),
            made(1, 7, Some(1), Fate::Visible),
            made(0, 3, Some(2), Fate::Visible),
            made(0, 4, Some(2), Fate::Visible),
        ])
    }

    #[test]
    fn states_fold_up_the_tree() {
        let s = sample();
        assert_eq!(s.keys.iter().filter(|&&k| k != 0).count(), 7);
        assert_eq!(s.state(0, 0), State::AboveMixed);
        assert_eq!(s.state(0, 1), State::AboveVisible);
        assert_eq!(s.state(0, 2), State::Blocked);
        assert_eq!(s.state(0, 3), State::Visible);
        // One child never made: nothing is known of its lights.
        assert_eq!(s.state(1, 0), State::AboveMixed);
        assert_eq!(s.state(1, 7), State::Visible);
        assert_eq!(s.state(1, 8), State::Unknown);
    }

    #[test]
    fn a_cluster_outside_the_portals_is_blocked_and_counts_as_made() {
        // Root 0 refined into 1 (visible) and 2 (left out: no portal); root 0 of the
        // directional tree refined into 5 and 6, both left out.
        let s = SampleCut::new(&[
            made(0, 0, None, Fate::Refined),
            made(2, 0, None, Fate::Refined),
            made(0, 1, Some(0), Fate::Visible),
            made(0, 2, Some(0), Fate::Outside),
            made(2, 5, Some(1), Fate::Outside),
            made(2, 6, Some(1), Fate::Outside),
        ]);
        assert_eq!(s.state(0, 2), State::Blocked);
        // Both children are known: mixed for what they say, not for a child never made.
        assert_eq!(s.state(0, 0), State::AboveMixed);
        assert_eq!(s.state(2, 0), State::AboveBlocked);
        // Two such samples drop the sky's root at a point between them.
        let mut n = Neighbours::new(&[&s, &s], NeighbourScratch::default());
        assert_eq!(n.known(0, None, 2, 0), Known::Blocked);
    }

    #[test]
    fn agreement_decides_and_cut_states_are_inherited() {
        let a = sample();
        // A second sample where node 2 is visible.
        let b = SampleCut::new(&[
            made(0, 0, None, Fate::Refined),
            made(0, 1, Some(0), Fate::Visible),
            made(0, 2, Some(0), Fate::Visible),
        ]);
        let mut n = Neighbours::new(&[&a, &b], NeighbourScratch::default());
        // The root: mixed under it in a, all visible in b.
        assert_eq!(n.known(0, None, 0, 0), Known::Unknown);
        // Node 1: above a's cut (all visible), in b's (visible).
        assert_eq!(n.known(1, Some(0), 0, 1), Known::Visible);
        // Node 2: blocked in a, visible in b.
        assert_eq!(n.known(2, Some(0), 0, 2), Known::Unknown);
        // Node 3, under 1: visible in a, b's cut node 1 visible.
        assert_eq!(n.known(3, Some(1), 0, 3), Known::Visible);
        // A node below a's blocked node 2 inherits, whatever its number; c never made
        // node 2 (zero bound there) and abstains.
        let c = SampleCut::new(&[
            made(0, 0, None, Fate::Refined),
            made(0, 1, Some(0), Fate::Visible),
        ]);
        let mut blocked = Neighbours::new(&[&a, &c, &a], NeighbourScratch::default());
        blocked.known(0, None, 0, 0);
        assert_eq!(blocked.known(1, Some(0), 0, 2), Known::Blocked);
        assert_eq!(blocked.known(2, Some(1), 0, 11), Known::Blocked);
        // One sample speaking is not enough.
        let mut alone = Neighbours::new(&[&a, &c], NeighbourScratch::default());
        alone.known(0, None, 0, 0);
        assert_eq!(alone.known(1, Some(0), 0, 2), Known::Unknown);
    }
}
