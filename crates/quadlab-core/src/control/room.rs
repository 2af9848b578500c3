//! The room of the VRML paper on FORMATS §1's ground, its obstacles, and
//! collision detection of the vehicle's body.
//!
//! The paper's scene is a 5 × 5 × 2 m room centred on its origin with three
//! obstacles of different sizes standing on the floor; the simulation stops
//! when one of 26 collision points placed around the body enters a wall, the
//! floor, the ceiling or an obstacle (its section 4–5). Here the floor is
//! z = 0 (the contract's ground): x, y ∈ [−2.5, 2.5], z ∈ [0, 2].
//!
//! The body ([`Body`]) is a box in the body frame, half sizes
//! (max|x_i| + r_p, max|y_i| + r_p, h) with (x_i, y_i) the rotor positions,
//! r_p the propeller radius (`ground_effect.R_p` if the model has it, else
//! arm/2) and h = max(0.05, arm/4); its 26 collision points are the 8
//! corners, 12 edge midpoints and 6 face centres of that box (a 3 × 3 × 3
//! grid without its centre), carried to the world by p + R·r_b.
//!
//! A point is in contact when it is outside the room's box or inside an
//! obstacle's box (boundaries count as contact). The clearance is the least
//! distance of any point to any surface (to the walls from inside, to an
//! obstacle's box from outside); it is what the flight reports as the margin
//! it kept. Detection runs at every controller update, so the time of
//! contact is known to within one controller period.

use crate::error::{Error, Result};
use crate::json::{nums, Obj};
use crate::model::frames::rotation_from_euler;
use crate::model::params::Params;
use crate::model::rotor::positions;
use crate::num::{fmax, fmin, MinMax};
use glam::{DMat3, DVec3};
use serde_json::{Map, Value};

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    /// Whether `p` lies inside or on the box.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Distance from `p` to the box (0 inside).
    pub fn distance_outside(&self, p: [f64; 3]) -> f64 {
        self.distance_outside_squared(p).sqrt()
    }

    /// The squared distance between two boxes (0 when they overlap).
    #[inline]
    pub fn gap_squared(&self, o: &Aabb) -> f64 {
        let d: [f64; 3] = std::array::from_fn(|i| {
            (o.min[i] - self.max[i])
                .fmax(self.min[i] - o.max[i])
                .fmax(0.0)
        });
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    }

    /// The square of [`Aabb::distance_outside`].
    #[inline]
    pub fn distance_outside_squared(&self, p: [f64; 3]) -> f64 {
        let d: [f64; 3] =
            std::array::from_fn(|i| (self.min[i] - p[i]).fmax(p[i] - self.max[i]).fmax(0.0));
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    }
}

/// A box standing in the room.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub name: String,
    pub bounds: Aabb,
}

/// What a point touched.
#[derive(Clone, Debug, PartialEq)]
pub enum Surface {
    Floor,
    Ceiling,
    /// A wall, by the axis (0 = x, 1 = y) and side (+1 or −1) it closes.
    Wall {
        axis: usize,
        side: i8,
    },
    /// An obstacle, by its index in [`Room::obstacles`] and its name.
    Obstacle {
        index: usize,
        name: String,
    },
}

impl std::fmt::Display for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Surface::Floor => f.write_str("the floor"),
            Surface::Ceiling => f.write_str("the ceiling"),
            Surface::Wall { axis, side } => {
                write!(
                    f,
                    "the wall at {}{}",
                    if *axis == 0 { 'x' } else { 'y' },
                    if *side > 0 { "+" } else { "-" }
                )
            }
            Surface::Obstacle { name, .. } => write!(f, "obstacle '{name}'"),
        }
    }
}

/// A contact of the body with the room.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// When (s since the start of the flight).
    pub t: f64,
    /// What was hit.
    pub surface: Surface,
    /// Which of the 26 body points (0-based).
    pub point: usize,
    /// Where that point was (m, inertial).
    pub position: [f64; 3],
}

impl std::fmt::Display for Contact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t = {:.3} s: body point {} hit {} at ({:.3}, {:.3}, {:.3}) m",
            self.t,
            self.point + 1,
            self.surface,
            self.position[0],
            self.position[1],
            self.position[2]
        )
    }
}

/// The least distance kept to the room's surfaces.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    /// Distance (m); 0 or less means contact.
    pub distance: f64,
    /// The nearest surface.
    pub surface: Surface,
    /// When (s).
    pub t: f64,
}

/// The room: its box and the obstacles in it.
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    pub bounds: Aabb,
    pub obstacles: Vec<Obstacle>,
}

impl Default for Room {
    fn default() -> Self {
        Room::vrml()
    }
}

impl Room {
    /// The VRML paper's room on the contract's ground: 5 × 5 × 2 m,
    /// x, y ∈ [−2.5, 2.5], z ∈ [0, 2], with three obstacles standing on the
    /// floor (the paper gives no sizes; these leave the centre free for
    /// `hover`, `step-xy` and `vrml-sequence` and a path around them for
    /// `room-tour`):
    /// - `crate`: x ∈ [0.9, 1.7], y ∈ [0.9, 1.7], 0.8 m high (can be flown over);
    /// - `pillar`: x ∈ [−1.4, −0.9], y ∈ [−1.4, −0.9], floor to ceiling (1.1 m
    ///   corridors to the walls at x = −2.5 and y = −2.5);
    /// - `shelf`: x ∈ [−1.9, −0.7], y ∈ [1.3, 1.9], 1.2 m high.
    pub fn vrml() -> Room {
        let ob = |name: &str, min: [f64; 3], max: [f64; 3]| Obstacle {
            name: name.into(),
            bounds: Aabb { min, max },
        };
        Room {
            bounds: Aabb {
                min: [-2.5, -2.5, 0.0],
                max: [2.5, 2.5, 2.0],
            },
            obstacles: vec![
                ob("crate", [0.9, 0.9, 0.0], [1.7, 1.7, 0.8]),
                ob("pillar", [-1.4, -1.4, 0.0], [-0.9, -0.9, 2.0]),
                ob("shelf", [-1.9, 1.3, 0.0], [-0.7, 1.9, 1.2]),
            ],
        }
    }

    /// An empty box room (no obstacles).
    pub fn empty(min: [f64; 3], max: [f64; 3]) -> Room {
        Room {
            bounds: Aabb { min, max },
            obstacles: vec![],
        }
    }

    /// Read `{"min": [..], "max": [..], "obstacles": [{"name":..,"min":..,"max":..}]}`
    /// (missing `min`/`max` keep the VRML room's; missing `obstacles` keep
    /// its obstacles).
    pub fn from_obj(o: &Obj) -> Result<Room> {
        o.only(&["min", "max", "obstacles"])?;
        let mut room = Room::vrml();
        if o.map.contains_key("min") {
            room.bounds.min = o.vec3_where("min", "finite", |_| true)?;
        }
        if o.map.contains_key("max") {
            room.bounds.max = o.vec3_where("max", "finite", |_| true)?;
        }
        for i in 0..3 {
            if room.bounds.max[i] <= room.bounds.min[i] {
                return Err(o.err("max", format!("must exceed 'min' on every axis (axis {i})")));
            }
        }
        if let Some(v) = o.map.get("obstacles") {
            let arr = v
                .as_array()
                .ok_or_else(|| o.err("obstacles", "expected an array of objects"))?;
            room.obstacles.clear();
            for (i, item) in arr.iter().enumerate() {
                let path = format!("{}[{i}]", o.key_path("obstacles"));
                let oo = Obj::new(item, o.source, &path)?;
                oo.only(&["name", "min", "max"])?;
                let min = oo.vec3_where("min", "finite", |_| true)?;
                let max = oo.vec3_where("max", "finite", |_| true)?;
                if (0..3).any(|j| max[j] <= min[j]) {
                    return Err(oo.err("max", "must exceed 'min' on every axis"));
                }
                let name = oo
                    .opt_str("name")?
                    .map_or(format!("obstacle {}", i + 1), str::to_string);
                room.obstacles.push(Obstacle {
                    name,
                    bounds: Aabb { min, max },
                });
            }
        }
        check_room(&room).map_err(|e| o.err("obstacles", e))?;
        Ok(room)
    }

    /// The room as JSON (the form [`Room::from_obj`] reads).
    pub fn to_value(&self) -> Value {
        let mut m = Map::new();
        m.insert("min".into(), nums(&self.bounds.min));
        m.insert("max".into(), nums(&self.bounds.max));
        let obs = self
            .obstacles
            .iter()
            .map(|o| {
                let mut om = Map::new();
                om.insert("name".into(), Value::String(o.name.clone()));
                om.insert("min".into(), nums(&o.bounds.min));
                om.insert("max".into(), nums(&o.bounds.max));
                Value::Object(om)
            })
            .collect();
        m.insert("obstacles".into(), Value::Array(obs));
        Value::Object(m)
    }

    /// What the point touches, if anything (walls, floor and ceiling first).
    pub fn surface_at(&self, p: [f64; 3]) -> Option<Surface> {
        let (lo, hi) = (self.bounds.min, self.bounds.max);
        if p[2] <= lo[2] {
            return Some(Surface::Floor);
        }
        if p[2] >= hi[2] {
            return Some(Surface::Ceiling);
        }
        for axis in 0..2 {
            if p[axis] <= lo[axis] {
                return Some(Surface::Wall { axis, side: -1 });
            }
            if p[axis] >= hi[axis] {
                return Some(Surface::Wall { axis, side: 1 });
            }
        }
        self.obstacles
            .iter()
            .enumerate()
            .find(|(_, o)| o.bounds.contains(p))
            .map(|(index, o)| Surface::Obstacle {
                index,
                name: o.name.clone(),
            })
    }

    /// The first of `points` in contact, with what it touches.
    pub fn contact(&self, points: &[[f64; 3]]) -> Option<(usize, Surface)> {
        points
            .iter()
            .enumerate()
            .find_map(|(i, &p)| self.surface_at(p).map(|s| (i, s)))
    }

    /// The least distance of the points to any surface, and that surface.
    /// (The obstacle's name is cloned once, for the answer: this runs at
    /// every controller update.)
    pub fn clearance(&self, points: &[[f64; 3]]) -> (f64, Surface) {
        let mut best = (f64::INFINITY, Surface::Floor);
        let mut best_obstacle: Option<usize> = None;
        let (lo, hi) = (self.bounds.min, self.bounds.max);
        for &p in points {
            let cands = [
                (p[2] - lo[2], Surface::Floor),
                (hi[2] - p[2], Surface::Ceiling),
                (p[0] - lo[0], Surface::Wall { axis: 0, side: -1 }),
                (hi[0] - p[0], Surface::Wall { axis: 0, side: 1 }),
                (p[1] - lo[1], Surface::Wall { axis: 1, side: -1 }),
                (hi[1] - p[1], Surface::Wall { axis: 1, side: 1 }),
            ];
            for (d, s) in cands {
                if d < best.0 {
                    best = (d, s);
                    best_obstacle = None;
                }
            }
            // An obstacle is at distance >= 0: it can only win while the
            // best is positive, and its square root is taken only when its
            // squared distance comes near the best's square (the margin is
            // far wider than rounding, so the answer is that of the plain
            // comparison).
            if best.0 <= 0.0 {
                continue;
            }
            for (index, o) in self.obstacles.iter().enumerate() {
                let d2 = o.bounds.distance_outside_squared(p);
                if d2 > best.0 * best.0 * (1.0 + 1e-9) {
                    continue;
                }
                let d = if o.bounds.contains(p) { 0.0 } else { d2.sqrt() };
                if d < best.0 {
                    best.0 = d;
                    best_obstacle = Some(index);
                }
            }
        }
        self.named(best, best_obstacle)
    }

    /// [`Room::clearance`] of the body at `centre` with rotation `r`, without
    /// carrying its 26 points to the world unless an obstacle comes near.
    ///
    /// The walls, the floor and the ceiling are planes: over the body's box
    /// the least of p_a + (R·r_b)_a is p_a − e_a with the box's extent along
    /// world axis a, e_a = Σ_j |R_aj|·h_j (a linear function on a box takes
    /// its extremes at corners, and the corners are among the 26 points), so
    /// their clearance is closed form. Every point lies in the world box
    /// centre ± e, so an obstacle is no nearer to any point than to that
    /// box: only an obstacle whose gap to it could beat the best so far is
    /// measured point by point. Equal to the point-wise answer up to
    /// rounding (tested).
    pub fn clearance_of(&self, body: &Body, centre: [f64; 3], r: &DMat3) -> (f64, Surface) {
        let (lo, hi) = (self.bounds.min, self.bounds.max);
        let h = DVec3::from_array(body.half);
        let rows = r.transpose();
        let e = [
            rows.x_axis.abs().dot(h),
            rows.y_axis.abs().dot(h),
            rows.z_axis.abs().dot(h),
        ];
        let cands = [
            (centre[2] - e[2] - lo[2], Surface::Floor),
            (hi[2] - centre[2] - e[2], Surface::Ceiling),
            (
                centre[0] - e[0] - lo[0],
                Surface::Wall { axis: 0, side: -1 },
            ),
            (hi[0] - centre[0] - e[0], Surface::Wall { axis: 0, side: 1 }),
            (
                centre[1] - e[1] - lo[1],
                Surface::Wall { axis: 1, side: -1 },
            ),
            (hi[1] - centre[1] - e[1], Surface::Wall { axis: 1, side: 1 }),
        ];
        let mut best = (f64::INFINITY, Surface::Floor);
        for (d, s) in cands {
            if d < best.0 {
                best = (d, s);
            }
        }
        if best.0 <= 0.0 {
            return best;
        }
        // The body lies in the world box centre ± e: its distance to an
        // obstacle bounds every point's from below.
        let mut best_obstacle = None;
        let mut points: Option<[[f64; 3]; 26]> = None;
        for (index, o) in self.obstacles.iter().enumerate() {
            let gap = Aabb {
                min: [centre[0] - e[0], centre[1] - e[1], centre[2] - e[2]],
                max: [centre[0] + e[0], centre[1] + e[1], centre[2] + e[2]],
            }
            .gap_squared(&o.bounds);
            let best2 = best.0 * best.0;
            if gap >= best2 {
                continue;
            }
            let pts = points.get_or_insert_with(|| body.world_points_of(centre, r));
            let d2 = pts
                .iter()
                .map(|&p| o.bounds.distance_outside_squared(p))
                .fold(f64::INFINITY, fmin);
            if d2 < best2 {
                best.0 = d2.sqrt();
                best_obstacle = Some(index);
            }
        }
        self.named(best, best_obstacle)
    }

    /// The answer of a clearance: the obstacle's name cloned once, when an
    /// obstacle is nearest.
    fn named(&self, best: (f64, Surface), obstacle: Option<usize>) -> (f64, Surface) {
        match obstacle {
            Some(index) => (
                best.0,
                Surface::Obstacle {
                    index,
                    name: self.obstacles[index].name.clone(),
                },
            ),
            None => best,
        }
    }
}

/// The vehicle's collision body: 26 points on a box in the body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Half sizes of the box (m).
    pub half: [f64; 3],
    /// The 26 points (body frame, m).
    pub points: [[f64; 3]; 26],
}

impl Body {
    /// The body box of a vehicle (see the module notes).
    pub fn for_vehicle(p: &Params) -> Body {
        let r = positions(p.layout, p.arm);
        let rp = p
            .effects
            .ground_effect
            .as_ref()
            .map_or(0.5 * p.arm, |g| g.r_p);
        let hx = r.iter().map(|ri| ri[0].abs()).fold(0.0, fmax) + rp;
        let hy = r.iter().map(|ri| ri[1].abs()).fold(0.0, fmax) + rp;
        let hz = (0.25 * p.arm).fmax(0.05);
        Body::from_half([hx, hy, hz])
    }

    /// The 26 points of a box with half sizes `half`.
    pub fn from_half(half: [f64; 3]) -> Body {
        let mut points = [[0.0; 3]; 26];
        let mut n = 0;
        for i in -1..=1 {
            for j in -1..=1 {
                for k in -1..=1 {
                    if i == 0 && j == 0 && k == 0 {
                        continue;
                    }
                    points[n] = [i as f64 * half[0], j as f64 * half[1], k as f64 * half[2]];
                    n += 1;
                }
            }
        }
        Body { half, points }
    }

    /// The points in the world for a trajectory row (x, y, z, …, roll,
    /// pitch, yaw, …).
    pub fn world_points(&self, row: &[f64; 12]) -> [[f64; 3]; 26] {
        let r = rotation_from_euler(row[6], row[7], row[8]);
        self.world_points_of([row[0], row[1], row[2]], &r)
    }

    /// The points in the world for the body at `centre` with rotation `r`:
    /// p + R·r_b.
    pub fn world_points_of(&self, centre: [f64; 3], r: &DMat3) -> [[f64; 3]; 26] {
        self.points.map(|b| {
            let w = *r * DVec3::from_array(b);
            [centre[0] + w.x, centre[1] + w.y, centre[2] + w.z]
        })
    }
}

/// Check a room: every obstacle inside it (a warning-free setup).
pub fn check_room(room: &Room) -> Result<()> {
    for o in &room.obstacles {
        for i in 0..3 {
            if o.bounds.max[i] < room.bounds.min[i] || o.bounds.min[i] > room.bounds.max[i] {
                return Err(Error::msg(format!(
                    "room: obstacle '{}' lies outside the room",
                    o.name
                )));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn row(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> [f64; 12] {
        [x, y, z, 0.0, 0.0, 0.0, roll, pitch, yaw, 0.0, 0.0, 0.0]
    }

    #[test]
    fn the_room_is_the_papers_on_the_contracts_ground() {
        let r = Room::vrml();
        assert_eq!(r.bounds.min, [-2.5, -2.5, 0.0]);
        assert_eq!(r.bounds.max, [2.5, 2.5, 2.0]);
        assert_eq!(r.obstacles.len(), 3);
        for o in &r.obstacles {
            assert_eq!(o.bounds.min[2], 0.0, "{} stands on the floor", o.name);
        }
        check_room(&r).unwrap();
        let back = Room::from_obj(&Obj::new(&r.to_value(), "room", "room").unwrap()).unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn body_has_26_distinct_points_on_its_box() {
        let b = Body::for_vehicle(&Params::preset("luukkonen-450").unwrap());
        assert!((b.half[0] - (0.225 + 0.1125)).abs() < 1e-12);
        for (i, p) in b.points.iter().enumerate() {
            assert!(
                (0..3).any(|k| (p[k].abs() - b.half[k]).abs() < 1e-15),
                "on the surface"
            );
            for q in &b.points[i + 1..] {
                assert_ne!(p, q);
            }
        }
    }

    #[test]
    fn contacts_with_floor_ceiling_walls_and_obstacles() {
        let room = Room::vrml();
        let body = Body::for_vehicle(&Params::preset("luukkonen-450").unwrap());
        let hit = |r: [f64; 12]| room.contact(&body.world_points(&r)).map(|(_, s)| s);
        assert_eq!(hit(row(0.0, 0.0, 1.0, 0.0, 0.0, 0.0)), None);
        assert_eq!(
            hit(row(0.0, 0.0, 0.04, 0.0, 0.0, 0.0)),
            Some(Surface::Floor)
        );
        assert_eq!(
            hit(row(0.0, 0.0, 1.96, 0.0, 0.0, 0.0)),
            Some(Surface::Ceiling)
        );
        assert_eq!(
            hit(row(2.2, 0.0, 1.0, 0.0, 0.0, 0.0)),
            Some(Surface::Wall { axis: 0, side: 1 })
        );
        assert_eq!(
            hit(row(0.0, -2.2, 1.0, 0.0, 0.0, 0.0)),
            Some(Surface::Wall { axis: 1, side: -1 })
        );
        // Yawed 45°, the box's corner reaches further: 0.3375·√2 = 0.477 m.
        assert_eq!(hit(row(2.1, 0.0, 1.0, 0.0, 0.0, 0.0)), None);
        assert!(hit(row(2.1, 0.0, 1.0, 0.0, 0.0, 0.785)).is_some());
        // Tilted: the arm dips.
        assert_eq!(hit(row(0.0, 0.0, 0.3, 0.0, 0.0, 0.0)), None);
        assert_eq!(hit(row(0.0, 0.0, 0.3, 1.2, 0.0, 0.0)), Some(Surface::Floor));
        // Over the crate (0.8 m high) and beside the pillar.
        assert_eq!(hit(row(1.3, 1.3, 1.0, 0.0, 0.0, 0.0)), None);
        match hit(row(1.3, 1.3, 0.8, 0.0, 0.0, 0.0)) {
            Some(Surface::Obstacle { name, .. }) => assert_eq!(name, "crate"),
            other => panic!("{other:?}"),
        }
        match hit(row(-1.2, -0.7, 1.0, 0.0, 0.0, 0.0)) {
            Some(Surface::Obstacle { name, .. }) => assert_eq!(name, "pillar"),
            other => panic!("{other:?}"),
        }
        // Clearance: near the wall at y = −2.5 the wall is nearest.
        let (d, s) = room.clearance(&body.world_points(&row(0.0, -2.0, 1.0, 0.0, 0.0, 0.0)));
        assert!((d - (0.5 - body.half[1])).abs() < 1e-12, "{d} {s:?}");
        assert_eq!(s, Surface::Wall { axis: 1, side: -1 });
        let (d, s) = room.clearance(&body.world_points(&row(-1.2, 0.0, 1.0, 0.0, 0.0, 0.0)));
        assert!((d - (0.9 - body.half[1])).abs() < 1e-12);
        assert!(matches!(s, Surface::Obstacle { .. }));
    }

    #[test]
    fn closed_form_clearance_is_that_of_the_26_points() {
        // Poses all over the room (and through its walls and obstacles),
        // every attitude: the same distance and, but for ties, surface.
        use rand::{Rng, SeedableRng};
        let room = Room::vrml();
        let body = Body::for_vehicle(&Params::preset("luukkonen-450").unwrap());
        let mut rng = crate::montecarlo::Draws::seed_from_u64(7);
        let (mut near_obstacle, mut contacts) = (0, 0);
        for _ in 0..20_000 {
            let r = row(
                rng.gen_range(-2.8..2.8),
                rng.gen_range(-2.8..2.8),
                rng.gen_range(-0.3..2.3),
                rng.gen_range(-3.2..3.2),
                rng.gen_range(-1.6..1.6),
                rng.gen_range(-3.2..3.2),
            );
            let rot = rotation_from_euler(r[6], r[7], r[8]);
            let pts = body.world_points(&r);
            let (d0, s0) = room.clearance(&pts);
            let (d1, s1) = room.clearance_of(&body, [r[0], r[1], r[2]], &rot);
            assert!((d0 - d1).abs() < 1e-12, "{r:?}: {d0} {d1}");
            if s0 != s1 {
                // Only a tie may name another surface: the named one is at
                // that distance for the points too.
                let dist_to = |s: &Surface| -> f64 {
                    match s {
                        Surface::Obstacle { index, .. } => pts
                            .iter()
                            .map(|&p| room.obstacles[*index].bounds.distance_outside(p))
                            .fold(f64::INFINITY, fmin),
                        _ => {
                            let mut one = room.clone();
                            one.obstacles.clear();
                            one.clearance(&pts).0
                        }
                    }
                };
                assert!((dist_to(&s1) - d0).abs() < 1e-12, "{r:?}: {s0:?} {s1:?}");
            }
            if matches!(s0, Surface::Obstacle { .. }) {
                near_obstacle += 1;
            }
            if room.contact(&pts).is_some() {
                contacts += 1;
                assert!(d1 <= 1e-9, "a contact has no clearance: {r:?} {d1}");
            } else {
                assert!(d1 > -1e-12, "no contact, positive clearance: {r:?} {d1}");
            }
        }
        assert!(
            near_obstacle > 1000 && contacts > 1000,
            "{near_obstacle} {contacts}"
        );
    }

    #[test]
    fn room_files_are_checked() {
        let bad = [
            (r#"{"min":[0,0,0],"max":[1,1,0]}"#, "key 'room.max'"),
            (
                r#"{"obstacles":[{"min":[0,0,0]}]}"#,
                "key 'room.obstacles[0].max'",
            ),
            (r#"{"obstacles":{}}"#, "key 'room.obstacles'"),
            (r#"{"walls":1}"#, "key 'room.walls'"),
            (
                r#"{"obstacles":[{"name":"far","min":[5,5,0],"max":[6,6,1]}]}"#,
                "key 'room.obstacles': room: obstacle 'far' lies outside the room",
            ),
        ];
        for (text, want) in bad {
            let v: Value = serde_json::from_str(text).unwrap();
            let e = Room::from_obj(&Obj::new(&v, "s.json", "room").unwrap())
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{e} / {want}");
        }
    }
}
