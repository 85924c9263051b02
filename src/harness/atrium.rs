//! The built-in Sponza-style atrium, generated in code so the default example needs no files:
//! a courtyard floor, two storeys of arcades on all four sides, a gallery floor with a railing,
//! an open roof, hanging cloths and crates. It has concave detail at every scale: the crates'
//! contact edges (small radius), the arches and balusters (medium), the deep galleries (large).
//! About 1 unit per metre; the courtyard is 16 x 28 units.

use super::raster::Mesh;
use glam::{Mat4, Quat, Vec3};

/// A unit cube [-0.5, 0.5]^3 with flat face normals.
pub fn unit_cube() -> Mesh {
    let mut mesh = Mesh::default();
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Y, Vec3::NEG_Z),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::Z, Vec3::NEG_X),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::X, Vec3::NEG_Y),
    ];
    for (n, u, v) in faces {
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.positions.push(0.5 * (n + su * u + sv * v));
            mesh.normals.push(n);
        }
        mesh.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

fn add_box(mesh: &mut Mesh, cube: &Mesh, center: Vec3, size: Vec3, rotation: Quat) {
    mesh.append(cube, Mat4::from_scale_rotation_translation(size, rotation, center));
}

/// A semicircular arch of `segments` voussoirs spanning `span` along `along` (a unit x or z
/// axis), springing at `base` (its centre), `depth` thick across and `thickness` radially.
fn add_arch(mesh: &mut Mesh, cube: &Mesh, base: Vec3, along: Vec3, span: f32, depth: f32, thickness: f32) {
    let segments = 9;
    let radius = 0.5 * span;
    for i in 0..segments {
        let a = std::f32::consts::PI * (i as f32 + 0.5) / segments as f32;
        let radial = along * a.cos() + Vec3::Y * a.sin();
        let tangent = Vec3::Y * a.cos() - along * a.sin();
        let center = base + radial * (radius + 0.5 * thickness);
        let length = std::f32::consts::PI * (radius + thickness) / segments as f32 * 1.05;
        // Local x runs along the arch, y outwards, z across the arcade.
        let rotation = Quat::from_mat3(&glam::Mat3::from_cols(tangent, radial, tangent.cross(radial)));
        add_box(mesh, cube, center, Vec3::new(length, thickness, depth), rotation);
    }
}

/// A cloth hanging between two points, `drop` long, bulging by `sag` towards `bulge_dir`,
/// subdivided for curvature.
fn add_cloth(mesh: &mut Mesh, left: Vec3, right: Vec3, drop: f32, sag: f32, bulge_dir: Vec3) {
    let (nu, nv) = (16, 12);
    let base = mesh.positions.len() as u32;
    let mut grid = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let (u, v) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let top = left.lerp(right, u);
            let bulge = 4.0 * u * (1.0 - u) * sag * (1.0 - 0.5 * v);
            grid.push(top - Vec3::Y * (v * drop + bulge * 0.3) + bulge_dir * bulge);
        }
    }
    let at = |i: usize, j: usize| grid[j * (nu + 1) + i];
    for j in 0..=nv {
        for i in 0..=nu {
            let du = at(i.min(nu - 1) + 1, j) - at(i.max(1) - 1, j);
            let dv = at(i, j.min(nv - 1) + 1) - at(i, j.max(1) - 1);
            mesh.positions.push(at(i, j));
            mesh.normals.push(du.cross(dv).normalize_or_zero());
        }
    }
    for j in 0..nv as u32 {
        for i in 0..nu as u32 {
            let a = base + j * (nu as u32 + 1) + i;
            let b = a + nu as u32 + 1;
            mesh.indices.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
}

/// The atrium mesh.
pub fn atrium() -> Mesh {
    let cube = unit_cube();
    let mut m = Mesh::default();
    let (half_x, half_z) = (8.0f32, 14.0f32);
    let storey = 4.5f32;
    // Courtyard floor and the galleries' floors.
    add_box(
        &mut m,
        &cube,
        Vec3::new(0.0, -0.25, 0.0),
        Vec3::new(2.0 * half_x + 8.0, 0.5, 2.0 * half_z + 8.0),
        Quat::IDENTITY,
    );
    // Outer walls behind the galleries, two storeys high.
    for (c, s) in [
        (Vec3::new(-half_x - 4.25, storey, 0.0), Vec3::new(0.5, 2.0 * storey, 2.0 * half_z + 8.0)),
        (Vec3::new(half_x + 4.25, storey, 0.0), Vec3::new(0.5, 2.0 * storey, 2.0 * half_z + 8.0)),
        (Vec3::new(0.0, storey, -half_z - 4.25), Vec3::new(2.0 * half_x + 8.0, 2.0 * storey, 0.5)),
        (Vec3::new(0.0, storey, half_z + 4.25), Vec3::new(2.0 * half_x + 8.0, 2.0 * storey, 0.5)),
    ] {
        add_box(&mut m, &cube, c, s, Quat::IDENTITY);
    }
    for floor in 0..2 {
        let y0 = floor as f32 * storey;
        let pier_h = if floor == 0 { 2.6 } else { 2.2 };
        // Gallery ceiling / upper floor slab over the arcades, leaving the courtyard open.
        let slab_y = y0 + storey - 0.2;
        for (c, s) in [
            (Vec3::new(-half_x - 2.0, slab_y, 0.0), Vec3::new(4.0, 0.4, 2.0 * half_z + 8.0)),
            (Vec3::new(half_x + 2.0, slab_y, 0.0), Vec3::new(4.0, 0.4, 2.0 * half_z + 8.0)),
            (Vec3::new(0.0, slab_y, -half_z - 2.0), Vec3::new(2.0 * half_x, 0.4, 4.0)),
            (Vec3::new(0.0, slab_y, half_z + 2.0), Vec3::new(2.0 * half_x, 0.4, 4.0)),
        ] {
            add_box(&mut m, &cube, c, s, Quat::IDENTITY);
        }
        // Arcades: piers on the courtyard's edge with arches between them.
        for (along, count, half_len, across, sign) in [
            (Vec3::Z, 7, half_z, half_x, -1.0),
            (Vec3::Z, 7, half_z, half_x, 1.0),
            (Vec3::X, 4, half_x, half_z, -1.0),
            (Vec3::X, 4, half_x, half_z, 1.0),
        ] {
            let normal_axis = if along == Vec3::Z { Vec3::X } else { Vec3::Z };
            let bay = 2.0 * half_len / count as f32;
            for i in 0..=count {
                let t = -half_len + i as f32 * bay;
                let pos = along * t + normal_axis * across * sign;
                let pier = Vec3::new(0.7, pier_h, 0.7);
                add_box(&mut m, &cube, pos + Vec3::Y * (y0 + 0.5 * pier_h), pier, Quat::IDENTITY);
                // Capital.
                add_box(&mut m, &cube, pos + Vec3::Y * (y0 + pier_h + 0.1), Vec3::new(1.0, 0.2, 1.0), Quat::IDENTITY);
                if i < count {
                    let centre = along * (t + 0.5 * bay) + normal_axis * across * sign + Vec3::Y * (y0 + pier_h + 0.2);
                    add_arch(&mut m, &cube, centre, along, bay - 0.7, 0.7, 0.35);
                    // Spandrel wall above the arch up to the slab.
                    let top = y0 + storey - 0.4;
                    let bottom = y0 + pier_h + 0.2 + 0.5 * (bay - 0.7) + 0.2;
                    if top > bottom {
                        let size = along * bay + normal_axis * 0.6 + Vec3::Y * (top - bottom);
                        add_box(
                            &mut m,
                            &cube,
                            along * (t + 0.5 * bay) + normal_axis * across * sign + Vec3::Y * (0.5 * (top + bottom)),
                            size.abs(),
                            Quat::IDENTITY,
                        );
                    }
                }
            }
            // Railing of the upper gallery: a rail on balusters.
            if floor == 1 {
                let rail_y = y0 + 1.0;
                let rail_pos = normal_axis * (across * sign) + Vec3::Y * rail_y;
                add_box(
                    &mut m,
                    &cube,
                    rail_pos,
                    (along * 2.0 * half_len + normal_axis * 0.25 + Vec3::Y * 0.12).abs(),
                    Quat::IDENTITY,
                );
                let balusters = (2.0 * half_len / 0.5) as i32;
                for k in 0..balusters {
                    let t = -half_len + (k as f32 + 0.5) * 0.5;
                    add_box(
                        &mut m,
                        &cube,
                        along * t + normal_axis * (across * sign) + Vec3::Y * (y0 + 0.45),
                        Vec3::new(0.12, 0.9, 0.12),
                        Quat::IDENTITY,
                    );
                }
            }
        }
    }
    // Banners hanging from the upper railing into the courtyard, bulging inwards.
    for (i, z) in [-10.0f32, -4.0, 2.0, 8.0].into_iter().enumerate() {
        for side in [-1.0f32, 1.0] {
            let x = side * (half_x - 0.3);
            let drop = 2.2 + 0.3 * i as f32;
            add_cloth(
                &mut m,
                Vec3::new(x, storey + 1.0, z),
                Vec3::new(x, storey + 1.0, z + 2.6),
                drop,
                0.6,
                Vec3::X * -side,
            );
        }
    }
    // Crates on the courtyard floor, some stacked.
    for (x, y, z, s, r) in [
        (-5.0, 0.5, -6.0, 1.0, 0.1),
        (-3.9, 0.4, -6.2, 0.8, 0.5),
        (-4.9, 1.35, -6.1, 0.7, 0.3),
        (4.5, 0.6, 3.0, 1.2, 0.0),
        (5.4, 0.45, 4.5, 0.9, 0.7),
        (0.5, 0.5, 9.0, 1.0, 0.4),
        (-1.0, 0.7, -11.0, 1.4, 0.2),
    ] {
        add_box(&mut m, &cube, Vec3::new(x, y, z), Vec3::splat(s), Quat::from_rotation_y(r));
    }
    m
}

/// A good view of the atrium: (eye, target).
pub const ATRIUM_VIEW: (Vec3, Vec3) = (Vec3::new(-3.0, 1.8, 13.0), Vec3::new(1.0, 3.2, -6.0));
