//! The point-mass arenas on MuJoCo (`crates/onedemo-envs/assets/mjcf/point/point.xml`, and
//! `crates/onedemo-envs/assets/mjcf/cylinder/cylinder.xml` with the cylinder added).

use super::sim::Sim;
use crate::error::{BuildError, PhysicsError};
use crate::scene::{AgentPhysics, FORCE_GAIN, Scene};

/// The point arena's MJCF, compiled into the binary.
pub const POINT_MJCF: &str = include_str!("../../assets/mjcf/point/point.xml");
/// The cylinder arena's MJCF (the point arena plus a cylinder).
pub const CYLINDER_MJCF: &str = include_str!("../../assets/mjcf/cylinder/cylinder.xml");

/// MuJoCo steps per control period (0.01 s = 4 × 0.0025 s, as rapier's substeps).
const SUBSTEPS: usize = 4;

/// Bodies on two slide joints each (`<name>_x`, `<name>_y`), the agent
/// first and actuated; [`SUBSTEPS`] `mj_step`s per control period.
pub(crate) struct PlanarSim {
    sim: Sim,
    /// (qpos, qvel) index of each body's x joint; y follows it.
    bodies: Vec<(usize, usize)>,
}

impl PlanarSim {
    /// Compiles the scene's arena; joint indices are resolved once, here.
    pub(crate) fn new(scene: Scene) -> Result<Self, BuildError> {
        let (xml, origin, names): (&str, &str, &[&str]) = match scene {
            Scene::Point => (
                POINT_MJCF,
                "crates/onedemo-envs/assets/mjcf/point/point.xml",
                &["agent"],
            ),
            Scene::Cylinder => (
                CYLINDER_MJCF,
                "crates/onedemo-envs/assets/mjcf/cylinder/cylinder.xml",
                &["agent", "cylinder"],
            ),
        };
        let sim = Sim::from_xml_str(xml, origin)?;
        let mut bodies = vec![];
        for n in names {
            let address = |axis: &str| sim.joint_address(&format!("{n}_{axis}"));
            let (qx, vx) = address("x")?;
            if address("y")? != (qx + 1, vx + 1) {
                return Err(BuildError::Model {
                    model: origin.into(),
                    what: format!("{n}_y must follow {n}_x"),
                });
            }
            bodies.push((qx, vx));
        }
        Ok(Self { sim, bodies })
    }
}

impl AgentPhysics for PlanarSim {
    fn reset(&mut self, starts: &[[f32; 2]]) -> Result<(), PhysicsError> {
        if starts.len() != self.bodies.len() {
            return Err(PhysicsError::Starts {
                found: starts.len(),
                expected: self.bodies.len(),
            });
        }
        self.sim.reset();
        for (&(q, _), s) in self.bodies.iter().zip(starts) {
            self.sim.qpos_mut()[q] = f64::from(s[0]);
            self.sim.qpos_mut()[q + 1] = f64::from(s[1]);
        }
        Ok(self.sim.forward()?)
    }

    fn set_force(&mut self, force: [f32; 2]) {
        let ctrl = [
            f64::from(force[0] / FORCE_GAIN),
            f64::from(force[1] / FORCE_GAIN),
        ];
        // Finite and of the right size: the env checked the action.
        let _ = self.sim.set_ctrl(&ctrl);
    }

    fn step(&mut self) -> Result<(), PhysicsError> {
        for _ in 0..SUBSTEPS {
            self.sim.step()?;
        }
        Ok(())
    }

    fn position(&self, k: usize) -> [f32; 2] {
        let q = self.sim.qpos();
        self.bodies
            .get(k)
            .map_or([f32::NAN; 2], |&(i, _)| [q[i] as f32, q[i + 1] as f32])
    }

    fn velocity(&self, k: usize) -> [f32; 2] {
        let v = self.sim.qvel();
        self.bodies
            .get(k)
            .map_or([f32::NAN; 2], |&(_, i)| [v[i] as f32, v[i + 1] as f32])
    }
}
