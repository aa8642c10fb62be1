//! The mesh builder's tests.
use super::*;

#[test]
fn fixed_point_text_reads_back_to_within_half_a_step() {
    for x in [
        0.0f32, -0.0, 1.0, -2.5, 0.000004, -0.000006, 123.4567, 0.1, 7.00001,
    ] {
        let mut buf = Vec::new();
        push_fixed(&mut buf, x);
        let text = String::from_utf8(buf).unwrap();
        let back: f64 = text.parse().unwrap();
        assert!((back - x as f64).abs() <= 0.5e-5 + 1e-9, "{x} -> {text}");
        assert!(!text.ends_with('0') || !text.contains('.'), "{text}");
    }
    let mut buf = Vec::new();
    push_fixed(&mut buf, -0.000001);
    assert_eq!(buf, b"0");
}

#[test]
fn primitives_count_their_triangles_and_close_up() {
    let mut mesh = Mesh::default();
    let m = mesh.material(Mtl::diffuse("grey", [0.5; 3]));
    mesh.cuboid(m, Vec3::ZERO, Vec3::ONE, 10.0);
    assert_eq!(mesh.triangles(), 12);
    mesh.sphere(m, Vec3::ZERO, 1.0, 8);
    // 8 around, 4 bands: two fans of 8 and two bands of 8 quads.
    assert_eq!(mesh.triangles(), 12 + 16 + 32);
    let before = mesh.triangles();
    mesh.wall(
        m,
        Vec3::ZERO,
        (Vec3::X, Vec3::Y),
        Vec2::new(3.0, 3.0),
        &[[1.0, 1.0, 2.0, 2.0]],
        10.0,
    );
    // A 3 x 3 grid of cells less the hole.
    assert_eq!(mesh.triangles() - before, 16);
}

#[test]
fn obj_text_lists_every_face_under_its_material() {
    let mut mesh = Mesh::default();
    let a = mesh.material(Mtl::diffuse("a", [0.5; 3]));
    let b = mesh.material(Mtl::emitter("b", [0.5; 3], [1.0; 3]));
    mesh.plane(a, Vec3::ZERO, Vec3::X, Vec3::Y, 1, 1);
    mesh.torus(b, Vec3::ZERO, 1.0, 0.25, 3, 3);
    let mut obj = Vec::new();
    mesh.write_obj(&mut obj, "test", "t.mtl").unwrap();
    let text = String::from_utf8(obj).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 4 + 9);
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 1 + 9);
    // The quad corners in order round the front (u x v = +z).
    assert!(text.contains("usemtl a\nf 1 2 4 3\n"));
    let mut mtl = Vec::new();
    mesh.write_mtl(&mut mtl, "test").unwrap();
    assert!(
        String::from_utf8(mtl)
            .unwrap()
            .contains("newmtl b\nKd 0.5 0.5 0.5\nillum 1\nKe 1 1 1\n")
    );
}
