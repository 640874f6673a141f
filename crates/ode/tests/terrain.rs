//! Static terrain: a heightfield lies where its samples say (world x and y,
//! heights along z), a static box holds what lands on it, and both are
//! freed with their Sim.
use ode::{live_objects, Mass, Sim, Solver, Surface, WorldConfig};

const ID: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
const SOFT: Surface = Surface {
    mu: 1.0,
    soft_erp: 0.2,
    soft_cfm: 1e-5,
};
const R: f64 = 0.02;

/// `live_objects` is process-wide, so the tests of this binary take turns.
static COUNTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Drops a 0.1 kg ball of radius R from `from` and returns where it rests
/// after 1 s.
fn rest(sim: &mut Sim, from: [f64; 3]) -> [f64; 3] {
    let b = sim.add_body(from, ID, &Mass::sphere(0.1, R));
    sim.add_sphere(R, b, [0.0; 3]);
    for _ in 0..1000 {
        sim.collide(|g1, g2| (sim_static(g1) != sim_static(g2)).then_some(SOFT));
        sim.step(0.001).unwrap();
    }
    sim.body_position(b)
}

/// The static geoms are made first in these tests (indices 0 and 1).
fn sim_static(g: ode::Geom) -> bool {
    g.index() < 2
}

/// Four quadrants of different heights (2 cm where x > 0, plus 5 cm where
/// y > 0), sampled every 1 cm over 0.4 × 0.4 m from (−0.2, −0.2): a ball
/// dropped in each quadrant's middle rests on that quadrant's height, which
/// tells world x from y and their signs apart. 2 mm is the contact's give
/// under a 0.1 kg ball at this softness, with room.
#[test]
fn a_heightfield_is_where_its_samples_say() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let before = live_objects();
    {
        let mut sim = Sim::new(&WorldConfig::default(), Solver::Exact).unwrap();
        let n = 41;
        let mut h = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (-0.2 + 0.01 * i as f64, -0.2 + 0.01 * j as f64);
                h.push(0.02 * f64::from(u8::from(x > 0.0)) + 0.05 * f64::from(u8::from(y > 0.0)));
            }
        }
        sim.add_heightfield([-0.2, -0.2], [0.01, 0.01], [n, n], &h, 0.05)
            .unwrap();
        sim.add_plane([0.0, 0.0, 1.0], -1.0); // a floor far below: never reached
        for (x, y, want) in [
            (0.1, 0.1, 0.07),
            (-0.1, 0.1, 0.05),
            (0.1, -0.1, 0.02),
            (-0.1, -0.1, 0.0),
        ] {
            let p = rest(&mut sim, [x, y, 0.15]);
            assert!((p[2] - (want + R)).abs() < 0.002, "at ({x}, {y}): {p:?}");
            assert!(
                (p[0] - x).abs() < 0.002 && (p[1] - y).abs() < 0.002,
                "{p:?}"
            );
        }
        assert!(sim
            .add_heightfield([0.0, 0.0], [0.01, 0.01], [1, 5], &[0.0; 5], 0.05)
            .is_err());
    }
    assert_eq!(live_objects(), before, "the heightfield's data was freed");
}

/// A static box, turned 90° about z, holds a ball on its top face.
#[test]
fn a_static_box_holds_a_ball_on_its_top() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let mut sim = Sim::new(&WorldConfig::default(), Solver::Exact).unwrap();
    let turned = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    sim.add_static_box([0.4, 0.1, 0.03], [0.0, 0.0, 0.015], turned);
    sim.add_plane([0.0, 0.0, 1.0], 0.0);
    // Turned, the box is 0.1 m along x and 0.4 m along y: (0, 0.15) is on it.
    let on = rest(&mut sim, [0.0, 0.15, 0.1]);
    assert!((on[2] - (0.03 + R)).abs() < 0.002, "{on:?}");
}
