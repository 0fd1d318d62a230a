//! The colours the figures and the recordings share, as RGB bytes (so that the core, without
//! the drawing or the viewer stack, owns them): heat maps, the continuation's branches and the
//! attractors of basins and transients.

/// A value in `0..=1` on the viridis scale (its five anchor colours, linearly between): the
/// heat maps' colours. A value outside is clamped; a non-finite one is the scale's bottom.
pub fn heat(t: f64) -> [u8; 3] {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * 4.0;
    let k = (f.floor() as usize).min(3);
    let w = f - k as f64;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * w).round() as u8;
    [mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2)]
}

/// The colour of a branch of periodic orbits of period `period` (forcing periods).
pub fn period(period: u32) -> [u8; 3] {
    match period {
        1 => [20, 90, 200],
        2 => [210, 40, 40],
        4 => [30, 150, 60],
        8 => [150, 60, 180],
        _ => [90, 90, 90],
    }
}

/// The roll attractors' colours, in the order of their ids (a basin's, a transient study's).
pub const ROLL_ATTRACTORS: [[u8; 3]; 8] = [
    [25, 55, 140],
    [200, 30, 30],
    [30, 140, 60],
    [120, 50, 160],
    [0, 150, 170],
    [230, 120, 0],
    [140, 90, 50],
    [220, 90, 170],
];

/// The no-roll attractor's colour (yellow, as in the paper's basins).
pub const NO_ROLL: [u8; 3] = [255, 221, 0];

/// Capsize's colour.
pub const CAPSIZED: [u8; 3] = [0, 0, 0];

/// The colour of what settled on no attractor.
pub const UNSETTLED: [u8; 3] = [200, 200, 200];
