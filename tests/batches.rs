//! Lightcuts' shadow rays in batches: the batched cut makes the refinements of the
//! sequential algorithm (checked against a plain implementation of it here), and the image
//! (lightcuts and multidimensional lightcuts) has the same bits for every packet width, for
//! single rays (`--no-batch`) and for one and two threads.

mod common;

use std::collections::BinaryHeap;

use common::{cornell, room};
use glam::{Vec2, Vec3};
use lightcuts::color::luminance;
use lightcuts::cuts::{CutSettings, PackedNode, PackedTrees, select_cut};
use lightcuts::embree::Tracing;
use lightcuts::lighttree::LightKind;
use lightcuts::render::{Pixels, Prepared, RenderOptions, Selection, ShadingPoint, render};
use lightcuts::scene::{Camera, Method};

fn bits(prepared: &Prepared, method: Method, tracing: Tracing, threads: usize) -> Vec<u32> {
    let options = RenderOptions {
        threads,
        tracing,
        ..RenderOptions::new(method, Selection::Full)
    };
    let output = render(prepared, &options).unwrap();
    let Pixels::Image(image) = output.pixels else {
        panic!("a full frame")
    };
    image.pixels.iter().flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn every_packet_width_single_rays_and_thread_count_give_the_same_bits() {
    let mut anti_aliased = cornell(24, 18);
    anti_aliased.scene.film.spp = 4;
    for (prepared, method) in [
        (cornell(40, 30), Method::Lightcuts),
        (room(24, 18, 3000), Method::Lightcuts),
        (anti_aliased, Method::Mdlc),
    ] {
        let reference = bits(&prepared, method, Tracing::Single, 1);
        assert!(reference.iter().any(|&b| f32::from_bits(b) > 0.0));
        for tracing in Tracing::ALL.into_iter().chain([Tracing::Auto]) {
            for threads in [1, 2] {
                assert!(
                    bits(&prepared, method, tracing, threads) == reference,
                    "{method:?}: {tracing} on {threads} threads"
                );
            }
        }
    }
}

/// The sequential cut of Walter et al. 2005, section 4.3, written plainly: refine the
/// largest bound while it exceeds the threshold times the exact estimate, tracing each new
/// representative's shadow ray at once. Returns the estimate and the cut size.
fn sequential_cut(
    prepared: &Prepared,
    packed: &PackedTrees,
    sp: &ShadingPoint,
    settings: CutSettings,
) -> (Vec3, u32) {
    let receiver = sp.point_receiver();
    let value = |t: usize, light: u32| -> Vec3 {
        let kind = packed.by_kind[t].as_ref().unwrap().kind();
        match sp.term(&prepared.lights, kind, light) {
            Some(term) if !prepared.rays.occluded(&term.ray) => term.mg,
            _ => Vec3::ZERO,
        }
    };
    // (bound bits, tree, node, its children and their records, M * G * V of the
    // representative)
    type Entry = (u32, usize, u32, ([u32; 2], u32), [u32; 3]);
    let mut heap: BinaryHeap<Entry> = BinaryHeap::new();
    let mut settled = Vec3::ZERO;
    let mut size = 0u32;
    let mut total = Vec3::ZERO;
    let visit = |heap: &mut BinaryHeap<Entry>,
                 t: usize,
                 node: u32,
                 n: &PackedNode,
                 rep: Vec3,
                 size: &mut u32,
                 total: &mut Vec3,
                 settled: &mut Vec3| {
        let kind = packed.by_kind[t].as_ref().unwrap().kind();
        let bound = if n.is_leaf() {
            0.0
        } else {
            receiver.bound(kind, n)
        };
        if !n.is_leaf() && bound == 0.0 {
            return;
        }
        *size += 1;
        *total += rep * Vec3::from(n.intensity);
        if bound > 0.0 {
            let rep = rep.to_array().map(f32::to_bits);
            heap.push((bound.to_bits(), t, node, (n.children, n.pair), rep));
        } else {
            *settled += rep * Vec3::from(n.intensity);
        }
    };
    for t in 0..3 {
        if let Some(tree) = &packed.by_kind[t] {
            let rep = value(t, tree.tree.representative(tree.root_id, 0));
            let (root, n) = (tree.root_id, &tree.root);
            visit(
                &mut heap,
                t,
                root,
                n,
                rep,
                &mut size,
                &mut total,
                &mut settled,
            );
        }
    }
    let intensity = |t: usize, node: u32| node_intensity(packed, t, node);
    while let Some(&(bound, t, node, (children, pair), rep)) = heap.peek() {
        if f32::from_bits(bound) <= settings.threshold * luminance(total)
            || size >= settings.max_cut
        {
            break;
        }
        heap.pop();
        size -= 1;
        let tree = packed.by_kind[t].as_ref().unwrap();
        let rep = Vec3::from_array(rep.map(f32::from_bits));
        total -= rep * intensity(t, node);
        let parent_light = tree.tree.representative(node, 0);
        for (&child, n) in children.iter().zip(tree.pair(pair)) {
            let light = tree.tree.representative(child, 0);
            let rep = if light == parent_light {
                rep
            } else {
                value(t, light)
            };
            visit(
                &mut heap,
                t,
                child,
                n,
                rep,
                &mut size,
                &mut total,
                &mut settled,
            );
        }
    }
    let mut radiance = settled;
    for &(_, t, node, _, rep) in heap.iter() {
        radiance += Vec3::from_array(rep.map(f32::from_bits)) * intensity(t, node);
    }
    (radiance, size)
}

/// The total intensity of `node` of tree `t`, from the tree itself.
fn node_intensity(packed: &PackedTrees, t: usize, node: u32) -> Vec3 {
    packed.by_kind[t].as_ref().unwrap().tree.nodes[node as usize].intensity
}

#[test]
fn the_batched_cut_refines_as_the_sequential_cut_does() {
    let prepared = room(32, 24, 5000);
    let trees = prepared.trees();
    let packed = PackedTrees::new(trees);
    let camera: Camera = prepared.scene.camera();
    let film = prepared.scene.film;
    let settings = CutSettings::default();
    let (mut points, mut shadowed, mut batches) = (0, 0, 0u32);
    for y in 0..film.height {
        for x in 0..film.width {
            let eye = camera.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let Some(hit) = prepared.rays.intersect(&eye) else {
                continue;
            };
            let sp = ShadingPoint::new(&prepared.scene, &eye, &hit);
            let receiver = sp.point_receiver();
            let mut any_blocked = false;
            let (batched, stats) = select_cut(
                &packed,
                &receiver,
                settings,
                0,
                |kind: LightKind, light| sp.cut_term(&prepared.lights, kind, light, None),
                |rays, blocked| {
                    prepared.rays.occluded_by(Tracing::Single, rays, blocked);
                    any_blocked |= blocked.iter().any(|&b| b);
                },
            );
            let (sequential, size) = sequential_cut(&prepared, &packed, &sp, settings);
            assert_eq!(stats.size, size, "cut size at pixel ({x}, {y})");
            let scale = luminance(sequential).max(1e-30);
            assert!(
                (batched - sequential).abs().max_element() <= 1e-5 * scale,
                "pixel ({x}, {y}): batched {batched} against sequential {sequential}"
            );
            points += 1;
            shadowed += any_blocked as u32;
            batches += stats.batches;
        }
    }
    eprintln!("{points} points, {shadowed} with a blocked representative, {batches} batches");
    // The room's furniture shadows many points: the batches resumed refinement there.
    assert!(
        points > 500 && shadowed > points / 10,
        "{points} points, {shadowed} shadowed"
    );
    assert!(batches > points, "{batches} batches at {points} points");
}
