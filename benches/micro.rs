//! Criterion micro-benchmarks of the pieces lightcuts spends its time in: the light-tree build
//! (1,000,000 lights, with one and with 16 representative sets), one cluster bound, one cut selection (shadow rays replaced by a fixed
//! visibility, so that only the selection is timed), and shadow rays one at a time against a
//! coherent batch.
//!
//!     cargo bench --bench micro

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use lightcuts::cuts::{
    CutSettings, PackedNode, PackedTrees, PointReceiver, Receiver, cluster_bound, select_cut,
};
use lightcuts::embree::{self, ShadowRay, Tracing};
use lightcuts::lights::{LightSet, OrientedLight, area_lights};
use lightcuts::lighttree::{LightKind, LightTrees};
use lightcuts::sampling::{Rng, Stream};
use lightcuts::scene::{Material, Portals, Scene};

/// `n` oriented lights of random position, normal and colour in a 1,000-unit cube.
fn oriented_lights(n: usize) -> LightSet {
    let mut rng = Rng::new(5, Stream::Camera, &[0x4d]);
    let mut f = || rng.next_f32();
    LightSet {
        oriented: (0..n)
            .map(|_| OrientedLight {
                position: Vec3::new(f(), f(), f()) * 1000.0,
                normal: Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).normalize_or(Vec3::Y),
                intensity: Vec3::new(f(), f(), f()),
                clamp_distance_squared: 0.0,
            })
            .collect(),
        ..LightSet::default()
    }
}

fn tree_build(c: &mut Criterion) {
    // The Cornell box's light as 1,000,000 area-light samples (the scaling benchmark's
    // largest case), and 1,000,000 lights of random normals through a volume: the worst case
    // for the size metric, whose cone term then no longer tells candidates apart.
    let scene = Scene::load(&common::cornell_box()).expect("Cornell box loads");
    let area = LightSet {
        oriented: area_lights(&scene.geometry, &scene.materials, &[], 1_000_000, 1),
        ..LightSet::default()
    };
    let random = oriented_lights(1_000_000);
    let mut group = c.benchmark_group("tree");
    group.sample_size(10);
    group.bench_function("build, 1M area-light samples", |b| {
        b.iter(|| LightTrees::build(black_box(&area), 1, 1))
    });
    // One representative set per eye ray at 16 eye rays per pixel: 15 more draws per cluster.
    group.bench_function(
        "build, 1M area-light samples, 16 representative sets",
        |b| b.iter(|| LightTrees::build(black_box(&area), 1, 16)),
    );
    group.bench_function("build, 1M lights of random normals in a cube", |b| {
        b.iter(|| LightTrees::build(black_box(&random), 1, 1))
    });
    group.finish();
}

fn bounds_and_cut(c: &mut Criterion) {
    let lights = common::room_lights(20_000, 7);
    let trees = LightTrees::build(&lights, 1, 1);
    let material = Material::diffuse("wall", Vec3::new(0.7, 0.6, 0.5));
    // A point on the room's floor, seen from the camera's side.
    let (x, n) = (Vec3::new(500.0, 0.0, 400.0), Vec3::Y);
    let receiver = Receiver::point(x, n, Vec3::new(0.0, 0.6, -0.8), &material, material.kd);
    let tree = trees
        .oriented
        .as_ref()
        .expect("the room has oriented lights");
    let node_index = tree.nodes.len() - 100;
    let node = &tree.nodes[node_index];
    let packed = PackedTrees::new(&trees);
    let point = PointReceiver::new(
        x,
        n,
        Vec3::new(0.0, 0.6, -0.8),
        &material,
        material.kd,
        false,
        &Portals::default(),
    );
    let packed_node = &PackedNode::new(node);
    c.bench_function("bound: one oriented cluster at a point", |b| {
        b.iter(|| cluster_bound(LightKind::Oriented, black_box(&receiver), black_box(node)))
    });
    c.bench_function("bound: one oriented cluster at a point, packed", |b| {
        b.iter(|| black_box(&point).bound(LightKind::Oriented, black_box(packed_node)))
    });
    c.bench_function("cut: 20k-light room, threshold 0.02, visibility 1", |b| {
        b.iter(|| {
            select_cut(
                &packed,
                black_box(&point),
                CutSettings::default(),
                0,
                |kind, i| {
                    let mg = unoccluded(&lights, kind, i as usize, x, n, material.kd);
                    Some((mg, 0.0, Some(ShadowRay::to_point(x, n, x + Vec3::Y))))
                },
                |_, blocked| blocked.fill(false),
            )
        })
    });
}

/// M * G of light `i` of `kind` at a diffuse point `x` with normal `n`: the cut's estimate
/// as if every light were visible, so that the cut's own work is all that is timed.
fn unoccluded(lights: &LightSet, kind: LightKind, i: usize, x: Vec3, n: Vec3, kd: Vec3) -> Vec3 {
    let (p, emitter) = match kind {
        LightKind::Omni => (lights.omni[i].position, None),
        LightKind::Oriented => (lights.oriented[i].position, Some(lights.oriented[i].normal)),
        LightKind::Directional => {
            let wi = -lights.directional[i].direction;
            return kd / std::f32::consts::PI * n.dot(wi).max(0.0);
        }
    };
    let d = p - x;
    let wi = d.normalize_or_zero();
    let emit = emitter.map_or(1.0, |e| e.dot(-wi).max(0.0));
    kd / std::f32::consts::PI * (n.dot(wi).max(0.0) * emit / d.length_squared().max(1e-12))
}

fn shadow_rays(c: &mut Criterion) {
    let scene = Scene::load(&common::cornell_box()).expect("Cornell box loads");
    let device = Arc::new(embree::Device::new(0).expect("Embree starts"));
    let rays = embree::Scene::new(
        device,
        &scene.geometry.positions,
        &scene.geometry.triangles,
        &scene.geometry.motion,
    )
    .unwrap();
    let mut rng = Rng::new(3, Stream::Camera, &[0x5e]);
    let mut f = || rng.next_f32();
    let light =
        |f: &mut dyn FnMut() -> f32| Vec3::new(213.0 + 130.0 * f(), 548.0, 227.0 + 105.0 * f());
    // From a point on the floor to 1,024 points spread over the ceiling light's area.
    let origin = Vec3::new(278.0, 0.0, 279.0);
    let coherent: Vec<ShadowRay> = (0..1024)
        .map(|_| ShadowRay::to_point(origin, Vec3::Y, light(&mut f)))
        .collect();
    // Incoherent: 1,024 rays from 64 points scattered over the floor, the back wall and the
    // two boxes' tops, 16 rays each (a cut's batch), each to its own point of the light.
    let mut incoherent = Vec::new();
    for k in 0..64 {
        let (p, n) = match k % 3 {
            0 => (Vec3::new(556.0 * f(), 0.0, 559.0 * f()), Vec3::Y),
            1 => (Vec3::new(556.0 * f(), 548.0 * f(), 559.0), -Vec3::Z),
            _ => (
                Vec3::new(130.0 + 300.0 * f(), 165.0, 65.0 + 300.0 * f()),
                Vec3::Y,
            ),
        };
        for _ in 0..16 {
            incoherent.push(ShadowRay::to_point(p, n, light(&mut f)));
        }
    }
    let mut blocked = vec![false; 1024];
    for (name, batch) in [("one point", &coherent), ("64 points", &incoherent)] {
        let mut group = c.benchmark_group(format!("shadow rays, 1,024 from {name}"));
        group.bench_function("one at a time", |b| {
            b.iter(|| batch.iter().filter(|r| rays.occluded(r)).count())
        });
        group.bench_function("one coherent stream", |b| {
            b.iter(|| {
                rays.occluded_batch(black_box(batch), &mut blocked);
                blocked.iter().filter(|&&x| x).count()
            })
        });
        for tracing in Tracing::ALL {
            group.bench_function(format!("{tracing}"), |b| {
                b.iter(|| {
                    rays.occluded_by(tracing, black_box(batch), &mut blocked);
                    blocked.iter().filter(|&&x| x).count()
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, tree_build, bounds_and_cut, shadow_rays);
criterion_main!(benches);
