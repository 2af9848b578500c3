//! What the 3D view draws, as plain geometry (no GPU here, so it is tested
//! natively): the VRML paper's room with its obstacles, the vehicle with its
//! rotors, body axes and thrust arrows, the trail, the collision marker; and
//! the cameras (orbit, the four room corners, three fixed to the body).
//!
//! World frame of FORMATS §1: z up, ground z = 0, the room x, y ∈ [−2.5, 2.5],
//! z ∈ [0, 2].

use glam::{Mat3, Mat4, Vec3};
use serde::{Deserialize, Serialize};

/// One vertex: position and colour (gamma-space RGBA, lit on the CPU).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    pub pos: [f32; 3],
    pub color: [f32; 4],
}

/// Triangles (opaque and translucent) and lines, world coordinates.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub tris: Vec<Vertex>,
    pub lines: Vec<Vertex>,
    pub glass: Vec<Vertex>,
}

/// An axis-aligned box in the world (an obstacle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: [f32; 3],
    pub max: [f32; 3],
}

/// The room: its size and its obstacles (or open space: a floor only).
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    pub min: [f32; 3],
    pub max: [f32; 3],
    pub obstacles: Vec<Aabb>,
    /// Walls and ceiling (false: open space, the floor is drawn only).
    pub walls: bool,
}

impl Default for Room {
    fn default() -> Self {
        Room::from_core(Some(&quadlab_core::control::Room::vrml()))
    }
}

impl Room {
    /// The room quadlab-core flies in (the VRML paper's 5 × 5 × 2 m with three
    /// obstacles on the floor), or open space.
    pub fn from_core(room: Option<&quadlab_core::control::Room>) -> Room {
        let f = |a: [f64; 3]| a.map(|x| x as f32);
        match room {
            Some(r) => Room {
                min: f(r.bounds.min),
                max: f(r.bounds.max),
                obstacles: r
                    .obstacles
                    .iter()
                    .map(|o| Aabb {
                        min: f(o.bounds.min),
                        max: f(o.bounds.max),
                    })
                    .collect(),
                walls: true,
            },
            None => Room {
                min: [-2.5, -2.5, 0.0],
                max: [2.5, 2.5, 2.0],
                obstacles: vec![],
                walls: false,
            },
        }
    }
}

/// Which camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum CameraMode {
    /// Drag to turn, scroll to zoom, around the vehicle.
    #[default]
    Orbit,
    /// Room corner 1..4 (as the VRML paper's four viewpoints).
    Corner(u8),
    /// Behind rotor 3, turning with the body.
    BehindRotor3,
    /// Perspective from the side of rotors 1 and 2, fixed to the body.
    Side12,
    /// Perspective from the side of rotors 3 and 4, fixed to the body.
    Side34,
}

impl CameraMode {
    /// Every camera, for the picker.
    pub const ALL: [CameraMode; 8] = [
        CameraMode::Orbit,
        CameraMode::Corner(1),
        CameraMode::Corner(2),
        CameraMode::Corner(3),
        CameraMode::Corner(4),
        CameraMode::BehindRotor3,
        CameraMode::Side12,
        CameraMode::Side34,
    ];

    /// The next camera in [`CameraMode::ALL`] (`step` = ±1).
    pub fn cycle(self, step: i32) -> CameraMode {
        let n = CameraMode::ALL.len() as i32;
        let i = CameraMode::ALL.iter().position(|m| *m == self).unwrap_or(0) as i32;
        CameraMode::ALL[((i + step).rem_euclid(n)) as usize]
    }

    /// A label.
    pub fn label(self) -> String {
        match self {
            CameraMode::Orbit => "orbit".into(),
            CameraMode::Corner(i) => format!("room corner {i}"),
            CameraMode::BehindRotor3 => "behind rotor 3".into(),
            CameraMode::Side12 => "rotors 1–2 side".into(),
            CameraMode::Side34 => "rotors 3–4 side".into(),
        }
    }
}

/// The orbit camera's angles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Orbit {
    /// Azimuth (rad) of the eye around the target.
    pub yaw: f32,
    /// Elevation (rad).
    pub pitch: f32,
    pub distance: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            yaw: -0.75,
            pitch: 0.45,
            distance: 3.0,
        }
    }
}

impl Orbit {
    /// Turn by a mouse drag (pixels).
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.4, 1.5);
    }
    /// Zoom by a scroll amount.
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.002).exp()).clamp(0.3, 20.0);
    }
}

/// The vehicle's pose for drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub pos: Vec3,
    /// Body to world (Rz·Ry·Rx of FORMATS §1).
    pub rot: Mat3,
}

impl Pose {
    /// From a trajectory row (x, y, z, .., roll, pitch, yaw, ..).
    pub fn from_row(row: &[f64; 12]) -> Pose {
        let (roll, pitch, yaw) = (row[6] as f32, row[7] as f32, row[8] as f32);
        let rot =
            Mat3::from_rotation_z(yaw) * Mat3::from_rotation_y(pitch) * Mat3::from_rotation_x(roll);
        Pose {
            pos: Vec3::new(row[0] as f32, row[1] as f32, row[2] as f32),
            rot,
        }
    }
    fn world_point(&self, b: Vec3) -> Vec3 {
        self.pos + self.rot * b
    }
}

/// A camera's eye, target and up (world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view (rad).
    pub fov: f32,
}

impl Eye {
    /// Projection × view for an aspect ratio (depth 0..1, as wgpu wants).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let proj = Mat4::perspective_rh(self.fov, aspect.max(0.01), 0.02, 60.0);
        let view = Mat4::look_at_rh(self.eye, self.target, self.up);
        proj * view
    }
}

/// Where a camera looks from, for a pose of the vehicle of arm length `arm`.
pub fn camera(mode: CameraMode, orbit: &Orbit, pose: &Pose, arm: f32, room: &Room) -> Eye {
    let arm = arm.clamp(0.02, 2.0);
    match mode {
        CameraMode::Orbit => {
            let (cy, sy) = (orbit.yaw.cos(), orbit.yaw.sin());
            let (cp, sp) = (orbit.pitch.cos(), orbit.pitch.sin());
            let dir = Vec3::new(cp * cy, cp * sy, sp);
            Eye {
                eye: pose.pos + dir * orbit.distance,
                target: pose.pos,
                up: Vec3::Z,
                fov: 0.9,
            }
        }
        CameraMode::Corner(i) => {
            let (sx, sy) = match i {
                1 => (1.0, 1.0),
                2 => (-1.0, 1.0),
                3 => (-1.0, -1.0),
                _ => (1.0, -1.0),
            };
            let [x0, y0, _] = room.min;
            let [x1, y1, z1] = room.max;
            let inset = 0.1;
            let ex = if sx > 0.0 { x1 - inset } else { x0 + inset };
            let ey = if sy > 0.0 { y1 - inset } else { y0 + inset };
            Eye {
                eye: Vec3::new(ex, ey, z1 - inset),
                target: Vec3::new((x0 + x1) / 2.0, (y0 + y1) / 2.0, 0.5),
                up: Vec3::Z,
                fov: 1.15,
            }
        }
        CameraMode::BehindRotor3 => Eye {
            eye: pose.world_point(Vec3::new(-arm * 3.5, 0.0, arm * 1.2)),
            target: pose.world_point(Vec3::new(arm * 2.0, 0.0, 0.0)),
            up: pose.rot * Vec3::Z,
            fov: 1.1,
        },
        CameraMode::Side12 => Eye {
            eye: pose.world_point(Vec3::new(arm * 3.0, arm * 3.0, arm * 1.8)),
            target: pose.pos,
            up: pose.rot * Vec3::Z,
            fov: 1.0,
        },
        CameraMode::Side34 => Eye {
            eye: pose.world_point(Vec3::new(-arm * 3.0, -arm * 3.0, arm * 1.8)),
            target: pose.pos,
            up: pose.rot * Vec3::Z,
            fov: 1.0,
        },
    }
}

const LIGHT: Vec3 = Vec3::new(0.35, 0.5, 0.8);

fn shade(c: [f32; 4], n: Vec3) -> [f32; 4] {
    let l = LIGHT.normalize();
    let k = 0.45 + 0.55 * n.normalize_or_zero().dot(l).abs();
    [c[0] * k, c[1] * k, c[2] * k, c[3]]
}

impl Mesh {
    /// Remove everything (keeping the allocations).
    pub fn clear(&mut self) {
        self.tris.clear();
        self.lines.clear();
        self.glass.clear();
    }

    fn tri_into(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, c: Vec3, color: [f32; 4]) {
        let n = (b - a).cross(c - a);
        let col = shade(color, n);
        for p in [a, b, c] {
            out.push(Vertex {
                pos: p.to_array(),
                color: col,
            });
        }
    }

    /// A quad (a, b, c, d in order).
    pub fn quad(&mut self, q: [Vec3; 4], color: [f32; 4], glass: bool) {
        let out = if glass {
            &mut self.glass
        } else {
            &mut self.tris
        };
        Mesh::tri_into(out, q[0], q[1], q[2], color);
        Mesh::tri_into(out, q[0], q[2], q[3], color);
    }

    /// A line.
    pub fn line(&mut self, a: Vec3, b: Vec3, color: [f32; 4]) {
        self.lines.push(Vertex {
            pos: a.to_array(),
            color,
        });
        self.lines.push(Vertex {
            pos: b.to_array(),
            color,
        });
    }

    /// A box given by a centre, three half-axes (world) and a colour.
    pub fn cuboid(&mut self, c: Vec3, ax: [Vec3; 3], color: [f32; 4]) {
        let [u, v, w] = ax;
        let corner = |i: i32, j: i32, k: i32| c + u * i as f32 + v * j as f32 + w * k as f32;
        let faces = [
            [
                corner(1, -1, -1),
                corner(1, 1, -1),
                corner(1, 1, 1),
                corner(1, -1, 1),
            ],
            [
                corner(-1, 1, -1),
                corner(-1, -1, -1),
                corner(-1, -1, 1),
                corner(-1, 1, 1),
            ],
            [
                corner(1, 1, -1),
                corner(-1, 1, -1),
                corner(-1, 1, 1),
                corner(1, 1, 1),
            ],
            [
                corner(-1, -1, -1),
                corner(1, -1, -1),
                corner(1, -1, 1),
                corner(-1, -1, 1),
            ],
            [
                corner(-1, -1, 1),
                corner(1, -1, 1),
                corner(1, 1, 1),
                corner(-1, 1, 1),
            ],
            [
                corner(-1, 1, -1),
                corner(1, 1, -1),
                corner(1, -1, -1),
                corner(-1, -1, -1),
            ],
        ];
        for f in faces {
            self.quad(f, color, false);
        }
    }

    /// A disk of radius `r` about `c`, normal `n`, `seg` segments.
    pub fn disk(&mut self, c: Vec3, n: Vec3, r: f32, seg: usize, color: [f32; 4], glass: bool) {
        let (u, v) = n.normalize().any_orthonormal_pair();
        let out = if glass {
            &mut self.glass
        } else {
            &mut self.tris
        };
        for i in 0..seg {
            let a0 = i as f32 / seg as f32 * std::f32::consts::TAU;
            let a1 = (i + 1) as f32 / seg as f32 * std::f32::consts::TAU;
            let p0 = c + (u * a0.cos() + v * a0.sin()) * r;
            let p1 = c + (u * a1.cos() + v * a1.sin()) * r;
            let col = shade(color, n);
            for p in [c, p0, p1] {
                out.push(Vertex {
                    pos: p.to_array(),
                    color: col,
                });
            }
        }
    }

    /// An arrow from `a` along `d` (a square shaft and a pyramid head).
    pub fn arrow(&mut self, a: Vec3, d: Vec3, width: f32, color: [f32; 4]) {
        let len = d.length();
        if !(len > 1e-5) || !len.is_finite() {
            return;
        }
        let z = d / len;
        let (u, v) = z.any_orthonormal_pair();
        let head = (len * 0.3).min(width * 4.0);
        let shaft = len - head;
        self.cuboid(
            a + z * shaft / 2.0,
            [u * width / 2.0, v * width / 2.0, z * shaft / 2.0],
            color,
        );
        let base = a + z * shaft;
        let tip = a + d;
        let hw = width * 1.6;
        let pts = [base + u * hw, base + v * hw, base - u * hw, base - v * hw];
        for i in 0..4 {
            Mesh::tri_into(&mut self.tris, pts[i], pts[(i + 1) % 4], tip, color);
        }
    }

    /// A small marker (octahedron) of radius r.
    pub fn marker(&mut self, c: Vec3, r: f32, color: [f32; 4]) {
        let p = [Vec3::X, Vec3::Y, Vec3::NEG_X, Vec3::NEG_Y];
        for i in 0..4 {
            let a = c + p[i] * r;
            let b = c + p[(i + 1) % 4] * r;
            Mesh::tri_into(&mut self.tris, a, b, c + Vec3::Z * r, color);
            Mesh::tri_into(&mut self.tris, b, a, c - Vec3::Z * r, color);
        }
    }
}

/// The room: floor with a grid, translucent walls and ceiling (as the
/// paper's 50 %), obstacles.
pub fn room(mesh: &mut Mesh, room: &Room) {
    let [x0, y0, z0] = room.min;
    let [x1, y1, z1] = room.max;
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    mesh.quad(
        [
            v(x0, y0, z0 - 0.001),
            v(x1, y0, z0 - 0.001),
            v(x1, y1, z0 - 0.001),
            v(x0, y1, z0 - 0.001),
        ],
        [0.55, 0.57, 0.6, 1.0],
        false,
    );
    let grid = [0.42, 0.44, 0.48, 1.0];
    let mut x = x0;
    while x <= x1 + 1e-4 {
        mesh.line(v(x, y0, z0), v(x, y1, z0), grid);
        x += 0.5;
    }
    let mut y = y0;
    while y <= y1 + 1e-4 {
        mesh.line(v(x0, y, z0), v(x1, y, z0), grid);
        y += 0.5;
    }
    if !room.walls {
        return;
    }
    let wall = [0.7, 0.8, 0.95, 0.18];
    mesh.quad(
        [v(x0, y0, z0), v(x1, y0, z0), v(x1, y0, z1), v(x0, y0, z1)],
        wall,
        true,
    );
    mesh.quad(
        [v(x1, y1, z0), v(x0, y1, z0), v(x0, y1, z1), v(x1, y1, z1)],
        wall,
        true,
    );
    mesh.quad(
        [v(x0, y1, z0), v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1)],
        wall,
        true,
    );
    mesh.quad(
        [v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1), v(x1, y0, z1)],
        wall,
        true,
    );
    mesh.quad(
        [v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1)],
        [0.8, 0.85, 0.95, 0.10],
        true,
    );
    let edge = [0.75, 0.8, 0.9, 1.0];
    for (a, b) in [
        (v(x0, y0, z1), v(x1, y0, z1)),
        (v(x1, y0, z1), v(x1, y1, z1)),
        (v(x1, y1, z1), v(x0, y1, z1)),
        (v(x0, y1, z1), v(x0, y0, z1)),
        (v(x0, y0, z0), v(x0, y0, z1)),
        (v(x1, y0, z0), v(x1, y0, z1)),
        (v(x1, y1, z0), v(x1, y1, z1)),
        (v(x0, y1, z0), v(x0, y1, z1)),
    ] {
        mesh.line(a, b, edge);
    }
    let colors = [
        [0.80, 0.45, 0.25, 1.0],
        [0.35, 0.65, 0.40, 1.0],
        [0.55, 0.45, 0.75, 1.0],
    ];
    for (i, o) in room.obstacles.iter().enumerate() {
        let mn = Vec3::from(o.min);
        let mx = Vec3::from(o.max);
        let c = (mn + mx) / 2.0;
        let h = (mx - mn) / 2.0;
        mesh.cuboid(
            c,
            [Vec3::X * h.x, Vec3::Y * h.y, Vec3::Z * h.z],
            colors[i % 3],
        );
    }
}

/// What the vehicle drawing needs besides its pose.
#[derive(Clone, Copy, Debug)]
pub struct VehicleLook {
    pub arm: f32,
    /// Rotor positions in the body frame (x, y).
    pub rotors: [[f32; 2]; 4],
    /// Blade angles (rad), from the integrated (slowed-down) rotor speeds.
    pub blade: [f32; 4],
    /// Thrust of each rotor over a quarter of the weight.
    pub thrust_ratio: [f32; 4],
    pub show_axes: bool,
    pub show_thrust: bool,
}

/// The vehicle: arms, hub, rotors with blades, body axes, thrust arrows.
pub fn vehicle(mesh: &mut Mesh, pose: &Pose, look: &VehicleLook) {
    let arm = look.arm.max(0.02);
    let w = arm * 0.06;
    let r = pose.rot;
    let (bx, by, bz) = (r * Vec3::X, r * Vec3::Y, r * Vec3::Z);
    let arm_colors = [
        [0.85, 0.2, 0.2, 1.0],
        [0.25, 0.25, 0.28, 1.0],
        [0.25, 0.25, 0.28, 1.0],
        [0.25, 0.25, 0.28, 1.0],
    ];
    for (i, rp) in look.rotors.iter().enumerate() {
        let tip = Vec3::new(rp[0], rp[1], 0.0);
        let len = tip.length().max(1e-4);
        let dir = r * (tip / len);
        let side = bz.cross(dir);
        mesh.cuboid(
            pose.world_point(tip / 2.0),
            [dir * len / 2.0, side * w, bz * w],
            arm_colors[i],
        );
        // Motor, blades and the disk.
        let hub = pose.world_point(tip + Vec3::Z * w * 1.5);
        mesh.cuboid(
            hub,
            [bx * w * 1.2, by * w * 1.2, bz * w * 1.5],
            [0.15, 0.15, 0.15, 1.0],
        );
        let rr = arm * 0.45;
        let a = look.blade[i];
        let bd = r * Vec3::new(a.cos(), a.sin(), 0.0);
        let top = hub + bz * w * 1.6;
        mesh.cuboid(
            top,
            [bd * rr, bz.cross(bd) * w * 0.7, bz * w * 0.15],
            [0.9, 0.9, 0.92, 1.0],
        );
        let spin_col = if i % 2 == 0 {
            [0.3, 0.6, 1.0, 0.22]
        } else {
            [1.0, 0.6, 0.3, 0.22]
        };
        mesh.disk(top, bz, rr, 20, spin_col, true);
        if look.show_thrust {
            let k = look.thrust_ratio[i];
            if k.is_finite() && k > 0.0 {
                mesh.arrow(
                    top + bz * w,
                    bz * (k * arm * 0.8).min(arm * 4.0),
                    w * 0.8,
                    [1.0, 0.85, 0.1, 1.0],
                );
            }
        }
    }
    mesh.cuboid(
        pose.pos,
        [bx * arm * 0.22, by * arm * 0.22, bz * arm * 0.09],
        [0.3, 0.3, 0.35, 1.0],
    );
    if look.show_axes {
        let l = arm * 1.8;
        mesh.arrow(pose.pos, bx * l, w * 0.6, [0.95, 0.25, 0.25, 1.0]);
        mesh.arrow(pose.pos, by * l, w * 0.6, [0.25, 0.85, 0.3, 1.0]);
        mesh.arrow(pose.pos, bz * l, w * 0.6, [0.3, 0.5, 1.0, 1.0]);
    }
}

/// The trajectory trail, fading from old (dim) to new.
pub fn trail<'a>(mesh: &mut Mesh, pts: impl ExactSizeIterator<Item = &'a [f32; 3]>) {
    let n = pts.len();
    let mut prev: Option<Vec3> = None;
    for (i, p) in pts.enumerate() {
        let p = Vec3::from(*p);
        if !p.is_finite() {
            prev = None;
            continue;
        }
        if let Some(q) = prev {
            let a = 0.25 + 0.75 * i as f32 / n.max(1) as f32;
            mesh.line(q, p, [1.0 * a, 0.55 * a, 0.1 * a, 1.0]);
        }
        prev = Some(p);
    }
}

/// The bench: a post from the floor to the pivot (gimbal) or an axle
/// through it (hinges, along the hinge axis).
pub fn stand(mesh: &mut Mesh, pivot: Vec3, axis: Option<Vec3>, arm: f32) {
    let w = (arm * 0.05).max(0.005);
    let base = Vec3::new(pivot.x, pivot.y, 0.0);
    let h = (pivot.z - arm * 0.15).max(0.0);
    mesh.cuboid(
        base + Vec3::Z * h / 2.0,
        [Vec3::X * w, Vec3::Y * w, Vec3::Z * h / 2.0],
        [0.6, 0.6, 0.62, 1.0],
    );
    mesh.cuboid(
        base + Vec3::Z * 0.01,
        [Vec3::X * arm * 0.6, Vec3::Y * arm * 0.6, Vec3::Z * 0.01],
        [0.45, 0.45, 0.5, 1.0],
    );
    if let Some(a) = axis {
        let a = a.normalize_or_zero();
        mesh.cuboid(
            pivot,
            [
                a * arm * 1.4,
                a.any_orthonormal_vector() * w * 0.6,
                a.cross(a.any_orthonormal_vector()) * w * 0.6,
            ],
            [0.75, 0.75, 0.3, 1.0],
        );
    } else {
        mesh.marker(pivot, w * 2.0, [0.75, 0.75, 0.3, 1.0]);
    }
}

/// The 26 collision points of the body (the VRML paper's).
pub fn body_points(mesh: &mut Mesh, pts: &[[f64; 3]]) {
    let c = [0.95, 0.95, 0.3, 1.0];
    let r = 0.012;
    for p in pts {
        let p = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
        mesh.line(p - Vec3::X * r, p + Vec3::X * r, c);
        mesh.line(p - Vec3::Y * r, p + Vec3::Y * r, c);
        mesh.line(p - Vec3::Z * r, p + Vec3::Z * r, c);
    }
}

/// The Monte Carlo's runs at one instant: a faint translucent marker per run
/// (the vehicle's centre), small beside the vehicle (`arm`).
pub fn ghosts(mesh: &mut Mesh, pts: &[[f32; 3]], arm: f32) {
    let r = (0.12 * arm).clamp(0.01, 0.05);
    let c = [0.55, 0.8, 1.0, 0.35];
    let dirs = [Vec3::X, Vec3::Y, Vec3::NEG_X, Vec3::NEG_Y];
    for p in pts {
        let p = Vec3::from_array(*p);
        if !p.is_finite() {
            continue;
        }
        for i in 0..4 {
            let a = p + dirs[i] * r;
            let b = p + dirs[(i + 1) % 4] * r;
            Mesh::tri_into(&mut mesh.glass, a, b, p + Vec3::Z * r, c);
            Mesh::tri_into(&mut mesh.glass, b, a, p - Vec3::Z * r, c);
        }
    }
}

/// The collision marker.
pub fn collision(mesh: &mut Mesh, at: Vec3) {
    mesh.marker(at, 0.06, [1.0, 0.1, 0.1, 1.0]);
    let r = 0.18;
    let c = [1.0, 0.15, 0.15, 1.0];
    mesh.line(at - Vec3::X * r, at + Vec3::X * r, c);
    mesh.line(at - Vec3::Y * r, at + Vec3::Y * r, c);
    mesh.line(at - Vec3::Z * r, at + Vec3::Z * r, c);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(z: f32) -> Pose {
        Pose {
            pos: Vec3::new(0.0, 0.0, z),
            rot: Mat3::IDENTITY,
        }
    }

    fn in_view(vp: Mat4, p: Vec3) -> bool {
        let c = vp * p.extend(1.0);
        let n = c.truncate() / c.w;
        c.w > 0.0 && n.x.abs() <= 1.0 && n.y.abs() <= 1.0 && (0.0..=1.0).contains(&n.z)
    }

    #[test]
    fn every_camera_sees_the_vehicle() {
        let room = Room::default();
        for pose in [
            level(1.0),
            Pose::from_row(&[0.5, -0.3, 1.2, 0.0, 0.0, 0.0, 0.3, -0.2, 2.0, 0.0, 0.0, 0.0]),
        ] {
            for m in CameraMode::ALL {
                let e = camera(m, &Orbit::default(), &pose, 0.225, &room);
                assert!(in_view(e.view_proj(16.0 / 9.0), pose.pos), "{m:?}");
            }
        }
    }

    #[test]
    fn cameras_cycle() {
        let mut m = CameraMode::Orbit;
        for _ in 0..CameraMode::ALL.len() {
            m = m.cycle(1);
        }
        assert_eq!(m, CameraMode::Orbit);
        assert_eq!(CameraMode::Orbit.cycle(-1), CameraMode::Side34);
    }

    #[test]
    fn body_cameras_turn_with_the_body() {
        let room = Room::default();
        let a = Pose::from_row(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let b = Pose::from_row(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let ea = camera(CameraMode::BehindRotor3, &Orbit::default(), &a, 0.2, &room);
        let eb = camera(CameraMode::BehindRotor3, &Orbit::default(), &b, 0.2, &room);
        assert!(ea.eye.x < 0.0, "behind rotor 3 is on -x_b");
        let turned = Mat3::from_rotation_z(1.0) * (ea.eye - a.pos);
        assert!((turned - (eb.eye - b.pos)).length() < 1e-5);
    }

    #[test]
    fn corners_are_inside_the_room() {
        let room = Room::default();
        let mut eyes = Vec::new();
        for i in 1..=4 {
            let e = camera(
                CameraMode::Corner(i),
                &Orbit::default(),
                &level(1.0),
                0.2,
                &room,
            );
            assert!(e.eye.x.abs() < 2.5 && e.eye.y.abs() < 2.5 && e.eye.z < 2.0 && e.eye.z > 0.0);
            eyes.push(e.eye);
        }
        for i in 0..4 {
            for j in 0..i {
                assert!((eyes[i] - eyes[j]).length() > 1.0);
            }
        }
    }

    #[test]
    fn scene_geometry_is_finite_and_bounded() {
        let mut m = Mesh::default();
        room(&mut m, &Room::default());
        let look = VehicleLook {
            arm: 0.225,
            rotors: [[0.225, 0.0], [0.0, 0.225], [-0.225, 0.0], [0.0, -0.225]],
            blade: [0.1, 0.2, 0.3, 0.4],
            thrust_ratio: [1.0, 1.0, f32::NAN, 1e9],
            show_axes: true,
            show_thrust: true,
        };
        vehicle(&mut m, &level(1.0), &look);
        let pts = [
            [0.0, 0.0, 1.0],
            [f32::NAN, 0.0, 0.0],
            [0.1, 0.0, 1.0],
            [0.2, 0.0, 1.0],
        ];
        trail(&mut m, pts.iter());
        collision(&mut m, Vec3::new(2.5, 0.0, 1.0));
        assert_eq!(m.tris.len() % 3, 0);
        assert_eq!(m.glass.len() % 3, 0);
        assert_eq!(m.lines.len() % 2, 0);
        for v in m.tris.iter().chain(&m.lines).chain(&m.glass) {
            assert!(
                v.pos.iter().all(|x| x.is_finite() && x.abs() < 10.0),
                "{v:?}"
            );
        }
        assert!(m.tris.len() > 300 && !m.glass.is_empty());
    }
}
