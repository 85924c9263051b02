//! Synthetic G-buffers: analytic primitives ray-cast exactly through the module's own pixel
//! centres, so the CPU reference and the GPU see the same eye-space geometry.

use crate::frame::{FrameConstants, Projection};
use crate::reference::{f16_to_f32, f32_to_f16, CpuFrame, GBuffer};
use crate::Camera;
use glam::{Mat4, Vec3};

/// An analytic primitive.
#[derive(Clone, Copy, Debug)]
pub enum Prim {
    /// Infinite plane.
    Plane {
        /// A point on it.
        point: Vec3,
        /// Its unit normal.
        normal: Vec3,
    },
    /// Sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// Axis-aligned box.
    Cuboid {
        /// Lowest corner.
        min: Vec3,
        /// Highest corner.
        max: Vec3,
    },
}

fn hit(prim: &Prim, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
    match *prim {
        Prim::Plane { point, normal } => {
            let den = normal.dot(d);
            if den.abs() < 1e-9 {
                return None;
            }
            let t = (point - o).dot(normal) / den;
            (t > 0.0).then_some((t, normal))
        }
        Prim::Sphere { center, radius } => {
            let oc = o - center;
            let a = d.dot(d);
            let b = oc.dot(d);
            let c = oc.dot(oc) - radius * radius;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            // From outside the near root; from inside the far one, its normal facing inwards.
            let (near, far) = ((-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a);
            if near > 0.0 {
                Some((near, (o + d * near - center) / radius))
            } else {
                (far > 0.0).then(|| (far, (center - (o + d * far)) / radius))
            }
        }
        Prim::Cuboid { min, max } => {
            let inv = d.recip();
            let t0 = (min - o) * inv;
            let t1 = (max - o) * inv;
            let tmin = t0.min(t1);
            let tmax = t0.max(t1);
            let enter = tmin.max_element();
            let exit = tmax.min_element();
            if enter > exit || enter <= 0.0 {
                return None;
            }
            let normal = if enter == tmin.x {
                Vec3::new(-d.x.signum(), 0.0, 0.0)
            } else if enter == tmin.y {
                Vec3::new(0.0, -d.y.signum(), 0.0)
            } else {
                Vec3::new(0.0, 0.0, -d.z.signum())
            };
            Some((enter, normal))
        }
    }
}

/// A camera at `eye` looking at `target`, 60 degree vertical field of view, standard Z.
pub fn camera(eye: Vec3, target: Vec3, aspect: f32, near: f32, far: f32) -> Camera {
    Camera {
        view: Mat4::look_at_rh(eye, target, Vec3::Y),
        projection: Mat4::perspective_rh(60f32.to_radians(), aspect, near, far),
    }
}

/// The frame of a synthetic G-buffer for the CPU references alone (no images behind the
/// inputs): depth D32, normals RGBA16F or, with `normals` false, from depth.
pub fn cpu_frame(settings: &crate::Settings, camera: Camera, w: u32, h: u32, normals: bool) -> crate::Result<CpuFrame> {
    let image = |format| crate::InputImage {
        image: ash::vk::Image::null(),
        view: ash::vk::ImageView::null(),
        format,
        extent: ash::vk::Extent2D { width: w, height: h },
        last_access: crate::ImageAccess::UNDEFINED,
    };
    let inputs = crate::FrameInputs {
        frame_index: 0,
        depth: image(ash::vk::Format::D32_SFLOAT),
        normal: normals.then(|| image(ash::vk::Format::R16G16B16A16_SFLOAT)),
        camera,
        previous_camera: None,
    };
    CpuFrame::new(settings, ash::vk::Extent2D { width: w, height: h }, &inputs, crate::frame::FrameSequence::FIRST)
}

/// Frame constants for ray generation only (the eye_position mapping depends on the
/// projection and the extent alone).
fn ray_constants(camera: &Camera, w: u32, h: u32) -> FrameConstants {
    let p = Projection::from_matrix(&camera.projection).expect("a perspective camera");
    FrameConstants {
        proj_00: p.scale_offset[0],
        proj_11: p.scale_offset[1],
        proj_20: p.scale_offset[2],
        proj_21: p.scale_offset[3],
        proj_22: p.depth[0],
        proj_32: p.depth[1],
        sky_depth: 1.0,
        height: h as f32,
        inv_width: 1.0 / w as f32,
        inv_height: 1.0 / h as f32,
        ..Default::default()
    }
}

/// Ray-casts `scene` into a G-buffer: depth-buffer values as the projection writes them
/// (sky: `sky_depth`) and eye-space normals rounded to f16 (the format the tests upload).
pub fn raycast(scene: &[Prim], camera: &Camera, w: u32, h: u32, sky_depth: f32) -> GBuffer {
    let fc = ray_constants(camera, w, h);
    let inv_view = camera.view.inverse();
    let eye = inv_view.transform_point3(Vec3::ZERO);
    let view3 = glam::Mat3::from_mat4(camera.view);
    let mut depth = Vec::with_capacity((w * h) as usize);
    let mut normal = Vec::with_capacity((w * h) as usize);
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            let dir_eye = fc.eye_position([x, y], 1, 1.0); // z = -1
            let dir = inv_view.transform_vector3(dir_eye);
            let nearest = scene.iter().filter_map(|p| hit(p, eye, dir)).min_by(|a, b| a.0.total_cmp(&b.0));
            match nearest {
                // t along a direction with eye z = -1 is the eye depth itself.
                Some((t, n)) => {
                    let c = camera.projection.to_cols_array_2d();
                    depth.push(-c[2][2] + c[3][2] / t);
                    let n_eye = (view3 * n).normalize();
                    normal.push(n_eye.map(|v| f16_to_f32(f32_to_f16(v))));
                }
                None => {
                    depth.push(sky_depth);
                    normal.push(Vec3::ZERO);
                }
            }
        }
    }
    GBuffer { width: w, height: h, depth, normal }
}

/// A simple deterministic generator for random scenes.
pub struct Rng(pub u64);
impl Rng {
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

/// A named scene and a camera (eye, target) that sees it.
pub type NamedScene = (&'static str, Vec<Prim>, Vec3, Vec3);

/// The synthetic scenes of the pass tests: a tilted plane, an inner corner, a step edge, a sphere
/// on a plane, a height field of boxes with sky around it, a block under open sky and an inner
/// corner seen from within one eye unit.
pub fn named_scenes() -> Vec<NamedScene> {
    let floor = Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y };
    let mut height_field = vec![floor];
    let mut rng = Rng(42);
    for i in 0..8 {
        for j in 0..8 {
            let h = rng.next_f32() * 1.5;
            let (x, z) = (i as f32 - 4.0, j as f32 - 4.0);
            height_field.push(Prim::Cuboid { min: Vec3::new(x, 0.0, z), max: Vec3::new(x + 1.0, h, z + 1.0) });
        }
    }
    vec![
        (
            "tilted plane",
            vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::new(0.3, 1.0, 0.2).normalize() }],
            Vec3::new(0.0, 3.0, 6.0),
            Vec3::ZERO,
        ),
        (
            "inner corner",
            vec![floor, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }],
            Vec3::new(1.0, 2.5, 5.0),
            Vec3::new(0.0, 0.5, 0.0),
        ),
        (
            "step edge",
            vec![floor, Prim::Cuboid { min: Vec3::new(-10.0, 0.0, -10.0), max: Vec3::new(0.0, 0.7, 10.0) }],
            Vec3::new(2.0, 3.0, 5.0),
            Vec3::ZERO,
        ),
        (
            "sphere on plane",
            vec![floor, Prim::Sphere { center: Vec3::new(0.0, 1.0, 0.0), radius: 1.0 }],
            Vec3::new(0.0, 2.0, 5.0),
            Vec3::new(0.0, 0.5, 0.0),
        ),
        ("height field with sky", height_field, Vec3::new(5.0, 4.0, 6.0), Vec3::new(0.0, 0.0, -2.0)),
        (
            "block on a slab under open sky",
            vec![
                Prim::Cuboid { min: Vec3::new(-3.0, -0.2, -3.0), max: Vec3::new(3.0, 0.0, 3.0) },
                Prim::Cuboid { min: Vec3::new(-0.5, 0.0, -0.5), max: Vec3::new(0.5, 0.8, 0.5) },
            ],
            Vec3::new(0.0, 0.6, 4.0),
            Vec3::new(0.0, 1.6, 0.0),
        ),
        // Surfaces nearer than one eye unit: depth-dependent clamps (such as an engine normal's
        // decode depth, never below 1) must not touch normals rebuilt from depth.
        (
            "inner corner within one unit",
            vec![floor, Prim::Plane { point: Vec3::ZERO, normal: Vec3::Z }],
            Vec3::new(0.15, 0.5, 0.6),
            Vec3::new(0.0, 0.1, 0.0),
        ),
    ]
}

/// A closed courtyard for benchmarks: floor, four walls, two rows of pillars, crates and
/// spheres, seen from inside so that every pixel is a surface (no sky to skip). Radius of
/// influence around 1 unit suits it.
pub fn courtyard() -> NamedScene {
    let mut prims = vec![Prim::Plane { point: Vec3::ZERO, normal: Vec3::Y }];
    let wall = |min: Vec3, max: Vec3| Prim::Cuboid { min, max };
    prims.push(wall(Vec3::new(-12.0, 0.0, -12.5), Vec3::new(12.0, 30.0, -12.0)));
    prims.push(wall(Vec3::new(-12.0, 0.0, 12.0), Vec3::new(12.0, 30.0, 12.5)));
    prims.push(wall(Vec3::new(-12.5, 0.0, -12.0), Vec3::new(-12.0, 30.0, 12.0)));
    prims.push(wall(Vec3::new(12.0, 0.0, -12.0), Vec3::new(12.5, 30.0, 12.0)));
    for i in 0..6 {
        let z = -10.0 + i as f32 * 4.0;
        for x in [-8.0, 8.0] {
            prims.push(wall(Vec3::new(x - 0.5, 0.0, z - 0.5), Vec3::new(x + 0.5, 8.0, z + 0.5)));
        }
    }
    let mut rng = Rng(7);
    for _ in 0..24 {
        let (x, z) = (rng.next_f32() * 14.0 - 7.0, rng.next_f32() * 20.0 - 10.0);
        let s = 0.3 + rng.next_f32() * 0.9;
        if rng.next_f32() < 0.5 {
            prims.push(wall(Vec3::new(x, 0.0, z), Vec3::new(x + s, s, z + s)));
        } else {
            prims.push(Prim::Sphere { center: Vec3::new(x, s, z), radius: s });
        }
    }
    ("courtyard", prims, Vec3::new(-3.0, 3.0, 10.0), Vec3::new(2.0, 1.0, -6.0))
}

/// The eye and target of [`thin_railings`], and the distance at which its poles stand from the
/// eye (about): 6 units, where a texel of a 256-texel-high image with the 60 degree field of
/// view spans `THIN_TEXEL` units.
pub const THIN_VIEW: (Vec3, Vec3) = (Vec3::new(0.2, 1.3, 6.5), Vec3::new(0.0, 1.1, 0.0));

/// One texel at the poles' distance (6 units) in a 256x256 image: 2 * 6 * tan(30 deg) / 256.
pub const THIN_TEXEL: f32 = 0.0271;

/// Very thin geometry before a wall and a floor, all axis-aligned boxes (so that both the
/// ray-cast G-buffer and, through [`cuboid_mesh`], the raster G-buffer and the ray-traced ground
/// truth see it): a floor slab, a back wall, eight vertical poles 1 to 3 texels wide (at
/// 256x256 from [`THIN_VIEW`]) standing 0.5 in front of the wall, two railings across them
/// (1.5 and 2 texels high) and two wires further out (1 texel), the radius of influence 1
/// spanning poles, wall and floor alike.
pub fn thin_railings() -> NamedScene {
    let cuboid = |min: Vec3, max: Vec3| Prim::Cuboid { min, max };
    let t = THIN_TEXEL;
    let mut prims = vec![
        cuboid(Vec3::new(-8.0, -0.3, -0.3), Vec3::new(8.0, 0.0, 9.0)),
        cuboid(Vec3::new(-8.0, 0.0, -0.6), Vec3::new(8.0, 6.0, 0.0)),
    ];
    let widths = [1.0, 1.5, 2.0, 3.0, 1.0, 1.5, 2.0, 3.0];
    for (i, width) in widths.iter().enumerate() {
        let x = -2.1 + 0.6 * i as f32;
        let half = 0.5 * width * t;
        prims.push(cuboid(Vec3::new(x - half, 0.0, 0.5 - half), Vec3::new(x + half, 2.6, 0.5 + half)));
    }
    for (y, height) in [(0.9, 1.5), (1.6, 2.0)] {
        let half = 0.5 * height * t;
        prims.push(cuboid(Vec3::new(-2.3, y - half, 0.5 - half), Vec3::new(2.3, y + half, 0.5 + half)));
    }
    // Wires 0.8 and 1.2 in front of the wall, nearer the eye: a texel there is a little smaller.
    for (y, z) in [(2.2, 0.8), (0.5, 1.2)] {
        let half = 0.5 * t * (6.5 - z) / 6.0;
        prims.push(cuboid(Vec3::new(-3.0, y - half, z - half), Vec3::new(3.0, y + half, z + half)));
    }
    ("thin railings", prims, THIN_VIEW.0, THIN_VIEW.1)
}

/// The triangles of `prims`, which must all be [`Prim::Cuboid`]s (planes are infinite and
/// spheres curved: the ray-cast G-buffer and a mesh would not agree on them).
pub fn cuboid_mesh(prims: &[Prim]) -> crate::harness::raster::Mesh {
    let cube = crate::harness::atrium::unit_cube();
    let mut mesh = crate::harness::raster::Mesh::default();
    for prim in prims {
        let Prim::Cuboid { min, max } = *prim else {
            panic!("cuboid_mesh takes cuboids only, got {prim:?}");
        };
        mesh.append(&cube, Mat4::from_scale_rotation_translation(max - min, glam::Quat::IDENTITY, 0.5 * (min + max)));
    }
    mesh
}
