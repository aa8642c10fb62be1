//! A tree over points on nearly one line: the scattering points of a pixel's eye rays through
//! a medium, which lie along a few nearly parallel segments. Sorted along the longest axis of
//! their box, neighbours are the nearest points, and merging them pairwise in rounds gives a
//! balanced tree in O(n log n), with no search: what the locally-ordered builder would find
//! by searching each point's window, at a fraction of its cost.

use super::cluster::{ClusterBounds, Clustering};

/// Clusters `leaves` along the longest axis of their box: sorted by the centre's coordinate
/// on that axis (ties by index, so that the tree is a function of the leaves alone), then
/// merged in rounds, each joining neighbours two by two (an odd one out goes to the next
/// round as it is).
pub fn along_line(leaves: &[ClusterBounds]) -> Clustering {
    let n = leaves.len();
    let mut merges = Vec::with_capacity(n.saturating_sub(1));
    let mut merged: Vec<ClusterBounds> = Vec::with_capacity(n.saturating_sub(1));
    if n < 2 {
        return Clustering { merges, merged };
    }
    let bbox = leaves.iter().fold(leaves[0].bbox, |b, l| b.union(l.bbox));
    let axis = (bbox.max - bbox.min).max_position();
    let key = |i: u32| leaves[i as usize].bbox.centre()[axis];
    let mut live: Vec<u32> = (0..n as u32).collect();
    live.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
    while live.len() > 1 {
        let mut next = Vec::with_capacity(live.len().div_ceil(2));
        for pair in live.chunks(2) {
            match *pair {
                [a, b] => {
                    // Cluster c is leaf c below n, else merge c - n.
                    let get = |c: u32| {
                        leaves
                            .get(c as usize)
                            .unwrap_or_else(|| &merged[c as usize - n])
                    };
                    let union = get(a).union(get(b));
                    next.push((n + merged.len()) as u32);
                    merges.push([a, b]);
                    merged.push(union);
                }
                [a] => next.push(a),
                _ => unreachable!("chunks of two"),
            }
        }
        live = next;
    }
    Clustering { merges, merged }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::math::{Aabb, Cone};

    #[test]
    fn neighbours_along_the_line_merge_first_into_a_balanced_tree() {
        // Seven points along x, given out of order, a little off the line in y.
        let xs = [5.0, 0.0, 3.0, 6.0, 1.0, 4.0, 2.0];
        let leaves: Vec<ClusterBounds> = xs
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let p = Vec3::new(x, 0.01 * i as f32, 0.0);
                ClusterBounds::new(Aabb::point(p), Cone::of(Vec3::Z), 1.0)
            })
            .collect();
        let c = along_line(&leaves);
        assert_eq!(c.merges.len(), 6);
        // Sorted: x = 0, 1, 2, 3, 4, 5, 6 are leaves 1, 4, 6, 2, 5, 0, 3.
        assert_eq!(&c.merges[..3], &[[1, 4], [6, 2], [5, 0]]);
        // Leaf 3 (x = 6) waits a round; then the pairs of pairs, and the root.
        assert_eq!(&c.merges[3..], &[[7, 8], [9, 3], [10, 11]]);
        let root = c.merged.last().unwrap();
        assert_eq!(root.intensity, 7.0);
        assert_eq!(root.bbox.min.x, 0.0);
        assert_eq!(root.bbox.max.x, 6.0);
    }
}
