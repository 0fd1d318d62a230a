//! The 3D scene under `world/`: a ship hull rolled by φ and pitched in proportion to x, and
//! the spring pendulum itself, on a water plane.
//!
//! The geometry is logged once, statically; what moves is logged per sample as transforms only
//! (a quaternion for the ship, a roll rotation for the pendulum arm, a stretch for the spring
//! and a translation for the bob), so the scene costs a few numbers per sample.
//!
//! Axes: right-handed, z up; the ship's bow points along +x, so roll is a rotation about x and
//! pitch a rotation about y. The pendulum swings about the same x axis, beside the ship, so its
//! angle and the ship's heel read the same way.

use crate::model::{State, PHI, X};
use nalgebra::UnitQuaternion;
use std::f32::consts::PI;

/// Entity paths of the scene (part of the recording's documented layout).
pub mod paths {
    /// Root of the 3D scene.
    pub const WORLD: &str = "world";
    /// The water plane (static).
    pub const WATER: &str = "world/water";
    /// The ship's frame: its transform carries roll and pitch.
    pub const SHIP: &str = "world/ship";
    /// The hull mesh, in the ship's frame (static).
    pub const HULL: &str = "world/ship/hull";
    /// The pendulum's pivot frame (static translation) and support (static lines).
    pub const PENDULUM: &str = "world/pendulum";
    /// The pendulum arm: rotated by the roll angle φ about the x axis.
    pub const ARM: &str = "world/pendulum/arm";
    /// The spring: a unit-length coil stretched along the arm to length 1 + x.
    pub const SPRING: &str = "world/pendulum/arm/spring";
    /// The bob: a sphere at distance 1 + x from the pivot.
    pub const BOB: &str = "world/pendulum/arm/bob";
}

/// Where the pendulum's pivot stands, beside the ship (model length units).
pub const PIVOT: [f32; 3] = [0.0, -2.0, 2.2];

/// How the model's state is shown in 3D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneScale {
    /// Ship pitch angle, in degrees, per unit of the pitch displacement x.
    pub pitch_deg_per_unit_x: f64,
}

impl Default for SceneScale {
    /// 30° of ship pitch per unit of x: the paper's amplitudes (|x| ≲ 0.3) give a visible but
    /// not absurd pitch of up to about 9°.
    fn default() -> Self {
        Self {
            pitch_deg_per_unit_x: 30.0,
        }
    }
}

/// The pose of everything that moves, for one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The ship's attitude as a unit quaternion `[x, y, z, w]`.
    pub ship: [f32; 4],
    /// The pendulum arm's rotation about x, in radians (= φ).
    pub arm_angle: f32,
    /// The spring length `1 + x`.
    pub spring_length: f32,
}

impl SceneScale {
    /// The pose for state `y`: the ship rolled by φ about x and pitched by
    /// `pitch_deg_per_unit_x · x` about y; the arm at angle φ; the spring `1 + x` long.
    pub fn pose(&self, y: &State) -> Pose {
        let pitch = (self.pitch_deg_per_unit_x * y[X]).to_radians();
        let q = UnitQuaternion::from_euler_angles(y[PHI], pitch, 0.0);
        let c = q.coords; // (i, j, k, w)
        Pose {
            ship: [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32],
            arm_angle: y[PHI] as f32,
            spring_length: (1.0 + y[X]) as f32,
        }
    }
}

/// A triangle mesh with per-vertex colours.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// One RGBA colour per vertex.
    pub colors: Vec<[u8; 4]>,
}

impl Mesh {
    fn vertex(&mut self, p: [f32; 3], color: [u8; 4]) -> u32 {
        self.positions.push(p);
        self.colors.push(color);
        (self.positions.len() - 1) as u32
    }

    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangles.push([a, b, c]);
        self.triangles.push([a, c, d]);
    }
}

const HULL_RED: [u8; 4] = [150, 40, 35, 255];
const TOPSIDE: [u8; 4] = [225, 225, 220, 255];
const DECK: [u8; 4] = [170, 150, 120, 255];
const BRIDGE: [u8; 4] = [240, 240, 240, 255];

/// A ship hull 2 units long (bow at +x), 0.6 wide, drawing 0.25 below the waterline with a
/// freeboard of 0.15, plus a deckhouse aft so that bow and stern are told apart.
pub fn hull_mesh() -> Mesh {
    const STATIONS: usize = 24;
    const RIBS: usize = 10; // points on each half of a cross-section, keel to waterline
    let (half_length, half_beam, draught, freeboard) = (1.0f32, 0.3f32, 0.25f32, 0.15f32);
    let mut mesh = Mesh::default();
    // Each station: a U-shaped section below the waterline and a vertical topside above it.
    let mut sections: Vec<Vec<u32>> = Vec::with_capacity(STATIONS + 1);
    for i in 0..=STATIONS {
        let s = -1.0 + 2.0 * i as f32 / STATIONS as f32; // stern −1 … bow +1
        let x = s * half_length;
        // Fine bow, fuller stern with a transom.
        let beam = if s > 0.0 {
            half_beam * (1.0 - s.powf(2.2)).max(0.0).sqrt()
        } else {
            half_beam * (1.0 - 0.35 * s.powi(4))
        }
        .max(0.002);
        let depth = draught * (1.0 - 0.25 * s.powi(8));
        let mut ring = Vec::with_capacity(2 * RIBS + 3);
        ring.push(mesh.vertex([x, -beam, freeboard], TOPSIDE));
        for r in 0..=2 * RIBS {
            let theta = PI * r as f32 / (2 * RIBS) as f32; // port waterline → keel → starboard
            let y = -beam * theta.cos();
            let z = -depth * theta.sin().powf(0.6);
            let color = if z > -0.02 { TOPSIDE } else { HULL_RED };
            ring.push(mesh.vertex([x, y, z], color));
        }
        ring.push(mesh.vertex([x, beam, freeboard], TOPSIDE));
        sections.push(ring);
    }
    for pair in sections.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        for j in 0..a.len() - 1 {
            mesh.quad(a[j], b[j], b[j + 1], a[j + 1]);
        }
    }
    // Transom: close the stern section with a fan from its centre.
    let stern = &sections[0];
    let centre = mesh.vertex([-half_length, 0.0, 0.0], HULL_RED);
    for j in 0..stern.len() - 1 {
        mesh.triangles.push([centre, stern[j + 1], stern[j]]);
    }
    // Deck: a strip across the top edges of consecutive stations.
    for pair in sections.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (ap, as_) = (
            mesh.positions[a[0] as usize],
            mesh.positions[*a.last().unwrap() as usize],
        );
        let (bp, bs) = (
            mesh.positions[b[0] as usize],
            mesh.positions[*b.last().unwrap() as usize],
        );
        let v = [
            mesh.vertex(ap, DECK),
            mesh.vertex(bp, DECK),
            mesh.vertex(bs, DECK),
            mesh.vertex(as_, DECK),
        ];
        mesh.quad(v[0], v[3], v[2], v[1]);
    }
    add_box(
        &mut mesh,
        [-0.75, -0.18, freeboard],
        [-0.35, 0.18, freeboard + 0.22],
        BRIDGE,
    );
    mesh
}

fn add_box(mesh: &mut Mesh, lo: [f32; 3], hi: [f32; 3], color: [u8; 4]) {
    let corner = |i: u32| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    // Each face gets its own four vertices so that flat shading stays crisp.
    const FACES: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // bottom
        [4, 5, 7, 6], // top
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
    ];
    for face in FACES {
        let v = face.map(|i| mesh.vertex(corner(i), color));
        mesh.quad(v[0], v[1], v[2], v[3]);
    }
}

/// A square water plane at z = 0, `half_size` units from its centre to each side.
pub fn water_mesh(half_size: f32) -> Mesh {
    let mut mesh = Mesh::default();
    let color = [40, 110, 170, 150];
    let h = half_size;
    let v = [[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]].map(|p| mesh.vertex(p, color));
    mesh.quad(v[0], v[1], v[2], v[3]);
    mesh
}

/// A helical coil of unit length hanging from the origin along −z: `turns` turns of radius
/// `radius`, with short straight leads at both ends. Stretched along z, it is the spring.
pub fn coil(turns: u32, radius: f32) -> Vec<[f32; 3]> {
    const LEAD: f32 = 0.08;
    const POINTS_PER_TURN: u32 = 16;
    let n = turns * POINTS_PER_TURN;
    let mut points = vec![[0.0, 0.0, 0.0]];
    for i in 0..=n {
        let s = i as f32 / n as f32;
        let angle = 2.0 * PI * turns as f32 * s;
        let z = -(LEAD + (1.0 - 2.0 * LEAD) * s);
        points.push([radius * angle.sin(), radius * angle.cos(), z]);
    }
    points.push([0.0, 0.0, -1.0]);
    points
}

/// The pendulum's support: a small gantry whose top crossbar carries the pivot at the origin
/// of the pendulum frame.
pub fn support_lines() -> Vec<Vec<[f32; 3]>> {
    let top = 0.0f32;
    let floor = -PIVOT[2];
    vec![
        vec![
            [0.0, -0.5, floor],
            [0.0, -0.5, top],
            [0.0, 0.5, top],
            [0.0, 0.5, floor],
        ],
        vec![[-0.15, 0.0, top], [0.15, 0.0, top]],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn pose_rolls_and_pitches() {
        let scale = SceneScale::default();
        let pose = scale.pose(&State::new(0.0, 0.0, 0.3, 0.0));
        // A pure roll of 0.3 rad about x.
        let expected = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
        let q = expected.coords;
        for i in 0..4 {
            assert!((pose.ship[i] - q[i] as f32).abs() < 1e-6);
        }
        assert_eq!(pose.arm_angle, 0.3);
        let pitched = scale.pose(&State::new(0.2, 0.0, 0.0, 0.0));
        let pitch = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            pitched.ship[3] as f64,
            pitched.ship[0] as f64,
            pitched.ship[1] as f64,
            pitched.ship[2] as f64,
        ));
        assert!((pitch.angle() - 6f64.to_radians()).abs() < 1e-6);
        assert!((pitched.spring_length - 1.2).abs() < 1e-6);
    }

    #[test]
    fn hull_mesh_is_well_formed() {
        let mesh = hull_mesh();
        assert_eq!(mesh.positions.len(), mesh.colors.len());
        let n = mesh.positions.len() as u32;
        assert!(mesh.triangles.iter().flatten().all(|&i| i < n));
        let (lo, hi) = mesh
            .positions
            .iter()
            .fold((f32::MAX, f32::MIN), |(lo, hi), p| {
                (lo.min(p[0]), hi.max(p[0]))
            });
        assert!((lo + 1.0).abs() < 1e-6 && (hi - 1.0).abs() < 1e-6);
    }

    #[test]
    fn coil_spans_unit_length() {
        let c = coil(10, 0.05);
        assert_eq!(c.first(), Some(&[0.0, 0.0, 0.0]));
        assert_eq!(c.last(), Some(&[0.0, 0.0, -1.0]));
    }
}
