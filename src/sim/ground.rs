//! The ground of a world in the model's ODE world: a plane, a slope, steps
//! or rough ground (a heightfield), added before any other geom.

use ode::{OdeError, Sim};

use crate::world::{Ground, World, ROUGH_HALF_SIZE_M, ROUGH_SAMPLE_M};

/// Adds the world's ground to `sim`, before any other geom, and returns how
/// many geoms it took.
pub(super) fn add_ground(sim: &mut Sim, world: &World) -> Result<usize, OdeError> {
    match world.ground {
        Ground::Flat => {
            sim.add_plane([0.0, 0.0, 1.0], 0.0);
        }
        Ground::Slope {
            angle_deg,
            direction_deg,
        } => {
            let (a, d) = (angle_deg.to_radians(), direction_deg.to_radians());
            let n = [-a.sin() * d.cos(), -a.sin() * d.sin(), a.cos()];
            sim.add_plane(n, 0.0);
        }
        Ground::Steps {
            height_m,
            depth_m,
            start_m,
            count,
            direction_deg,
        } => {
            sim.add_plane([0.0, 0.0, 1.0], 0.0);
            let d = direction_deg.to_radians();
            let (c, s) = (d.cos(), d.sin());
            let rot = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
            for k in 0..count {
                // The last step is a landing 2 m deep; all are 2 m wide.
                let len = if k + 1 == count { 2.0 } else { depth_m };
                let top = height_m * f64::from(k + 1);
                let u = start_m + depth_m * f64::from(k) + len / 2.0;
                sim.add_static_box([len, 2.0, top], [u * c, u * s, top / 2.0], rot);
            }
        }
        Ground::Rough { amplitude_m, .. } => {
            let n = (2.0 * ROUGH_HALF_SIZE_M / ROUGH_SAMPLE_M).round() as usize + 1;
            let x0 = -ROUGH_HALF_SIZE_M;
            let mut heights = Vec::with_capacity(n * n);
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = (
                        x0 + ROUGH_SAMPLE_M * i as f64,
                        x0 + ROUGH_SAMPLE_M * j as f64,
                    );
                    heights.push(world.height(x, y));
                }
            }
            sim.add_heightfield([x0, x0], [ROUGH_SAMPLE_M; 2], [n, n], &heights, 0.05)?;
            // Beyond the heightfield, a floor below its lowest point.
            sim.add_plane([0.0, 0.0, 1.0], -amplitude_m);
        }
    }
    Ok(sim.geom_count())
}
