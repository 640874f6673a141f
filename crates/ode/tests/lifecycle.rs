//! The wrapper's promises: init is idempotent, a Sim with every kind of object
//! tears down completely, and a panic in the near callback is a Rust panic.
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use ode::{live_objects, Mass, Param, Sim, Solver, Surface, WorldConfig};

/// `live_objects` is process-wide, so every test of this binary takes turns.
static COUNTING: Mutex<()> = Mutex::new(());

const ID: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
const GROUND: Surface = Surface {
    mu: 1.0,
    soft_erp: 0.2,
    soft_cfm: 1e-5,
};

/// A box on a hinge to a ball, both with geoms, resting 5 mm into a plane (so
/// the pairs are candidates from the first call: ODE bounds an axis-aligned
/// plane's box at its surface): 1 plane, 2 bodies, 1 joint, 2 geoms, plus
/// world, space and group = 9 objects.
fn scene() -> Sim {
    let mut sim = Sim::new(&WorldConfig::default(), Solver::Quick).unwrap();
    sim.add_plane([0.0, 0.0, 1.0], 0.0);
    let a = sim.add_body([0.0, 0.0, 0.045], ID, &Mass::solid_box(1.0, 0.1, 0.1, 0.1));
    let b = sim.add_body([0.1, 0.0, 0.015], ID, &Mass::sphere(0.1, 0.02));
    sim.add_box([0.1, 0.1, 0.1], a, [0.0; 3]);
    sim.add_sphere(0.02, b, [0.0; 3]);
    let j = sim.add_hinge(b, Some(a), [0.05, 0.0, 0.03], [0.0, 1.0, 0.0]);
    sim.set_hinge_param(j, Param::FMax, 1.0);
    sim.enable_feedback(j);
    sim
}

#[test]
fn init_twice_then_build_and_drop_leaves_no_ode_object() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    ode::init().unwrap();
    ode::init().unwrap();
    let before = live_objects();
    {
        let mut sim = scene();
        assert_eq!(live_objects() - before, 9);
        for _ in 0..200 {
            sim.collide(|g1, g2| (sim_is_ground(g1) || sim_is_ground(g2)).then_some(GROUND));
            sim.step(0.001).unwrap();
        }
        // Contacts were made (the box lands), and feedback was written.
        assert!(!sim.contacts().is_empty());
    }
    assert_eq!(live_objects(), before);
}

/// The plane is the first geom of `scene`.
fn sim_is_ground(g: ode::Geom) -> bool {
    g.index() == 0
}

#[test]
fn panic_in_near_callback_is_a_rust_panic_and_the_sim_survives() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let before = live_objects();
    {
        let mut sim = scene();
        let caught = catch_unwind(AssertUnwindSafe(|| {
            sim.collide(|_, _| -> Option<Surface> { panic!("boom in callback") });
        }));
        let payload = caught.expect_err("the panic must come out of collide");
        assert_eq!(payload.downcast_ref::<&str>(), Some(&"boom in callback"));
        // Still usable afterwards.
        sim.collide(|g1, g2| (sim_is_ground(g1) || sim_is_ground(g2)).then_some(GROUND));
        sim.step(0.001).unwrap();
    }
    assert_eq!(live_objects(), before);
}

#[test]
fn a_dropped_box_comes_to_rest_on_the_plane() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let mut sim = Sim::new(&WorldConfig::default(), Solver::Quick).unwrap();
    sim.add_plane([0.0, 0.0, 1.0], 0.0);
    let b = sim.add_body([0.0, 0.0, 0.2], ID, &Mass::solid_box(1.0, 0.1, 0.1, 0.1));
    sim.add_box([0.1, 0.1, 0.1], b, [0.0; 3]);
    for _ in 0..2000 {
        sim.collide(|g1, g2| (g1.index() == 0 || g2.index() == 0).then_some(GROUND));
        sim.step(0.001).unwrap();
    }
    let z = sim.body_position(b)[2];
    // Resting height is half the side (0.05 m) minus the contact surface
    // layer (1 mm) and the CFM sag; 2 mm covers both.
    assert!((z - 0.05).abs() < 0.002, "z = {z}");
    assert_eq!(
        sim.contacts().len(),
        4,
        "a resting box touches with 4 corners"
    );
}

#[test]
fn hinge_motor_drives_the_angle_and_reports_rate() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let mut sim = Sim::new(
        &WorldConfig {
            gravity: [0.0; 3],
            ..WorldConfig::default()
        },
        Solver::Quick,
    )
    .unwrap();
    let b = sim.add_body([0.1, 0.0, 0.0], ID, &Mass::solid_box(0.1, 0.2, 0.02, 0.02));
    let j = sim.add_hinge(b, None, [0.0; 3], [0.0, 0.0, 1.0]);
    sim.set_hinge_param(j, Param::FMax, 10.0);
    sim.set_hinge_param(j, Param::Vel, 1.0);
    for _ in 0..500 {
        sim.step(0.001).unwrap();
    }
    // 1 rad/s for 0.5 s with an unsaturated motor: 0.5 rad, within the ODE
    // CFM softness of a few milliradians.
    assert!(
        (sim.hinge_angle(j) - 0.5).abs() < 5e-3,
        "{}",
        sim.hinge_angle(j)
    );
    assert!((sim.hinge_rate(j) - 1.0).abs() < 1e-3);
}

/// A falling, tumbling box on a hinge chain: enough contacts and constraints
/// for QuickStep's random reordering to matter.
fn tumble(sim: &mut Sim) -> [f64; 3] {
    let base = sim.add_body([0.0, 0.0, 0.2], ID, &Mass::solid_box(1.0, 0.1, 0.1, 0.1));
    sim.add_box([0.1, 0.1, 0.1], base, [0.0; 3]);
    let arm = sim.add_body([0.1, 0.0, 0.25], ID, &Mass::solid_box(0.2, 0.1, 0.02, 0.02));
    sim.add_box([0.1, 0.02, 0.02], arm, [0.0; 3]);
    sim.add_hinge(arm, Some(base), [0.05, 0.0, 0.25], [0.0, 1.0, 0.0]);
    for _ in 0..800 {
        sim.collide(|a, b| (a.index() == 0 || b.index() == 0).then_some(GROUND));
        sim.step(0.001).unwrap();
    }
    sim.body_position(arm)
}

fn fresh() -> Sim {
    let mut sim = Sim::new(&WorldConfig::default(), Solver::Quick).unwrap();
    sim.add_plane([0.0, 0.0, 1.0], 0.0);
    sim
}

/// Regression: QuickStep's random generator has one global seed, so a
/// second run in the same process, or a run beside another thread's, used
/// to differ from the first.
#[test]
fn same_scene_gives_the_same_result_bit_for_bit_whatever_else_runs() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let first = tumble(&mut fresh());
    // Another simulation consumes random numbers in between.
    let _ = tumble(&mut fresh());
    assert_eq!(tumble(&mut fresh()), first);
    // And two at once on two threads.
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| tumble(&mut fresh()));
        let b = s.spawn(|| tumble(&mut fresh()));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, first);
    assert_eq!(b, first);
}

/// Exact steps take no lock (dWorldStep draws no random numbers): two
/// exact simulations stepping at once on two threads, beside a quick one
/// that consumes random numbers, each give the result of one alone.
#[test]
fn exact_steps_on_threads_at_once_give_the_result_of_one_alone() {
    let _turn = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let exact = || {
        let mut sim = Sim::new(&WorldConfig::default(), Solver::Exact).unwrap();
        sim.add_plane([0.0, 0.0, 1.0], 0.0);
        tumble(&mut sim)
    };
    let alone = exact();
    let (a, b, _) = std::thread::scope(|s| {
        let a = s.spawn(exact);
        let b = s.spawn(exact);
        let q = s.spawn(|| tumble(&mut fresh()));
        (a.join().unwrap(), b.join().unwrap(), q.join().unwrap())
    });
    assert_eq!(a, alone);
    assert_eq!(b, alone);
}
