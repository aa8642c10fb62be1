//! Pairs of triangles that share an edge, given to Embree as one quad each.
//!
//! Embree builds and traverses a BVH of quads as it does one of triangles, but a mesh of
//! quads triangulated into pairs has half as many primitives: Grand Central's BVH builds in
//! 0.7 of the time (docs/benchmarks.md, "Quads for Embree"). Embree handles a quad
//! `v0, v1, v2, v3` as the triangles `v0, v1, v3` and `v2, v3, v1`, the second one's
//! barycentrics reported as `u = 1 - u'`, `v = 1 - v'` (Embree's `RTC_GEOMETRY_TYPE_QUAD`).
//! A [`Pair`] remembers which scene triangle each half is and where its first vertex sits in
//! that triangle, so that a hit maps back to the scene triangle's index and its own
//! barycentrics, as if no quad had been built.

/// Scenes of more than this many triangles pair them into quads; smaller ones give Embree
/// triangles. Embree's packet and stream kernels trace the 32-triangle Cornell box 1.9 to 2.5
/// times slower in quads (its time inside Embree, lightcuts in packets of 8 and brute force
/// in streams), while in Grand Central's 1.46 M triangles quads take the BVH's build from
/// 0.36 to 0.25 s and trace as fast, within the machine's noise (docs/benchmarks.md, "Quads
/// for Embree"). The small scenes are the ones whose batches go in packets
/// ([`AUTO_PACKET_TRIANGLES`](super::AUTO_PACKET_TRIANGLES)), and their BVH builds in a
/// millisecond either way: the same bound serves both.
pub(super) const PAIR_ABOVE_TRIANGLES: usize = super::AUTO_PACKET_TRIANGLES;

/// Two scene triangles sharing an edge, as one Embree quad.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Pair {
    /// The quad's vertices, `v0, v1, v2, v3`.
    pub quad: [u32; 4],
    /// Scene indices of the quad's first half (`v0, v1, v3`) and second half (`v2, v3, v1`).
    tris: [u32; 2],
    /// For each half, the position in its scene triangle of the half's first vertex: the half
    /// is the scene triangle's vertices rotated (never reflected), so it keeps its front side.
    rot: [u8; 2],
}

impl Pair {
    /// The pair of triangles `a` (scene index `ia`) and `b` (`ib`), if they share an edge that
    /// they run along in opposite directions (so that both face the same way across it) and
    /// have four distinct vertices; `None` otherwise.
    pub fn new(ia: u32, a: [u32; 3], ib: u32, b: [u32; 3]) -> Option<Pair> {
        let distinct = |t: [u32; 3]| t[0] != t[1] && t[1] != t[2] && t[2] != t[0];
        if !distinct(a) || !distinct(b) {
            return None;
        }
        for k in 0..3 {
            let (s, e) = (a[k], a[(k + 1) % 3]);
            for m in 0..3 {
                if b[m] == e && b[(m + 1) % 3] == s {
                    // The first half is `a` from its vertex k + 2: (a[k+2], s, e) = (v0, v1, v3);
                    // the second is `b` from its vertex m + 2: (b[m+2], e, s) = (v2, v3, v1).
                    let (ra, rb) = ((k + 2) % 3, (m + 2) % 3);
                    let (x, y) = (a[ra], b[rb]);
                    if x == y {
                        return None;
                    }
                    return Some(Pair {
                        quad: [x, s, y, e],
                        tris: [ia, ib],
                        rot: [ra as u8, rb as u8],
                    });
                }
            }
        }
        None
    }

    /// The scene triangle hit and its barycentrics `(u, v)` (the weights of its second and
    /// third vertices), from Embree's quad barycentrics of a hit on this quad.
    pub fn hit(&self, u: f32, v: f32) -> (u32, f32, f32) {
        // Embree's quad parametrisation: u + v <= 1 on the first half, >= 1 on the second
        // (on the shared edge both halves give the same point).
        let (half, w) = if u + v <= 1.0 {
            // Weights of v0, v1, v3.
            (0, [1.0 - u - v, u, v])
        } else {
            // Weights of v2, v3, v1: u' = 1 - u on v3, v' = 1 - v on v1.
            (1, [u + v - 1.0, 1.0 - u, 1.0 - v])
        };
        // w[j] is the weight of the half's vertex j, which is the scene triangle's vertex
        // (rot + j) mod 3; the scene triangle's u and v are its vertices 1 and 2.
        let (tu, tv) = match self.rot[half] {
            0 => (w[1], w[2]),
            1 => (w[0], w[1]),
            _ => (w[2], w[0]),
        };
        (self.tris[half], tu, tv)
    }
}

/// Pairs consecutive triangles of `ids` (scene indices into `triangles`) where they form a
/// quad, the way an OBJ's quads come out of triangulation; returns the pairs and the
/// triangles left single, both in the order of `ids`.
pub(super) fn pair(triangles: &[[u32; 3]], ids: &[u32]) -> (Vec<Pair>, Vec<u32>) {
    let mut pairs = Vec::with_capacity(ids.len() / 2);
    let mut single = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let ia = ids[i];
        let paired = ids
            .get(i + 1)
            .and_then(|&ib| Pair::new(ia, triangles[ia as usize], ib, triangles[ib as usize]));
        match paired {
            Some(p) => {
                pairs.push(p);
                i += 2;
            }
            None => {
                single.push(ia);
                i += 1;
            }
        }
    }
    (pairs, single)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weights of a scene triangle's three vertices, from its `(u, v)`.
    fn weights(u: f32, v: f32) -> [f32; 3] {
        [1.0 - u - v, u, v]
    }

    #[test]
    fn a_triangulated_quad_pairs_into_the_quad_it_came_from() {
        // An OBJ face `a b c d` triangulated as (a, b, c), (a, c, d).
        let tris = [[0, 1, 2], [0, 2, 3]];
        let (pairs, single) = pair(&tris, &[0, 1]);
        assert!(single.is_empty());
        // Rotated so that the shared edge a-c is the quad's diagonal v1-v3.
        assert_eq!(pairs[0].quad, [1, 2, 3, 0]);
    }

    #[test]
    fn triangles_that_do_not_form_a_quad_stay_single() {
        // Sharing only a vertex; sharing an edge in the same direction (facing opposite
        // ways); a degenerate triangle; the same triangle twice, reversed (no fourth vertex).
        for (a, b) in [
            ([0, 1, 2], [2, 3, 4]),
            ([0, 1, 2], [0, 1, 3]),
            ([0, 0, 2], [0, 2, 3]),
            ([0, 1, 2], [2, 1, 0]),
        ] {
            let (pairs, single) = pair(&[a, b], &[0, 1]);
            assert!(pairs.is_empty(), "{a:?} {b:?}");
            assert_eq!(single, [0, 1]);
        }
        // An odd one out at the end, and one between two pairs.
        let tris = [[0, 1, 2], [0, 2, 3], [5, 6, 7], [4, 5, 6], [4, 6, 8]];
        let (pairs, single) = pair(&tris, &[0, 1, 2, 3, 4]);
        assert_eq!(pairs.len(), 2);
        assert_eq!(single, [2]);
    }

    /// Every way two triangles can share an edge (each rotated three ways): a point given by
    /// Embree's quad parametrisation maps back to the triangle it lies in, with that
    /// triangle's own barycentrics of the same point.
    #[test]
    fn quad_barycentrics_map_back_to_the_scene_triangle() {
        let rot = |t: [u32; 3], r: usize| [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
        let p = [
            glam::Vec3::new(0.0, 0.0, 0.0),
            glam::Vec3::new(2.0, 0.1, 0.0),
            glam::Vec3::new(2.5, 1.7, 0.3),
            glam::Vec3::new(-0.2, 1.5, 0.1),
        ];
        let at = |t: [u32; 3], w: [f32; 3]| {
            w[0] * p[t[0] as usize] + w[1] * p[t[1] as usize] + w[2] * p[t[2] as usize]
        };
        for ra in 0..3 {
            for rb in 0..3 {
                let (a, b) = (rot([0, 1, 2], ra), rot([0, 2, 3], rb));
                let pair = Pair::new(7, a, 9, b).unwrap();
                let q = pair.quad.map(|i| i as usize);
                for (u, v) in [(0.2, 0.3), (0.7, 0.1), (0.6, 0.8), (0.3, 0.9), (0.5, 0.5)] {
                    // The point Embree's (u, v) names: on the first half below the diagonal,
                    // on the second (u' = 1 - u, v' = 1 - v) above it.
                    let point = if u + v <= 1.0 {
                        (1.0 - u - v) * p[q[0]] + u * p[q[1]] + v * p[q[3]]
                    } else {
                        let (u2, v2) = (1.0 - u, 1.0 - v);
                        (1.0 - u2 - v2) * p[q[2]] + u2 * p[q[3]] + v2 * p[q[1]]
                    };
                    let (tri, tu, tv) = pair.hit(u, v);
                    let t = if tri == 7 { a } else { b };
                    assert_eq!(tri, if u + v <= 1.0 { 7 } else { 9 });
                    assert!(weights(tu, tv).iter().all(|&w| w > -1e-6));
                    let back = at(t, weights(tu, tv));
                    assert!((back - point).length() < 1e-5, "{ra} {rb} {u} {v}");
                }
            }
        }
    }
}
