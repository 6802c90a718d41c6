//! The point-mass arena on MuJoCo (`assets/mjcf/point/point.xml`).

use super::sim::{ObjKind, Sim};
use crate::agent_physics::AgentPhysics;
use crate::point_mass::FORCE_GAIN;

/// The arena's MJCF, compiled into the binary.
pub const POINT_MJCF: &str = include_str!("../../../../assets/mjcf/point/point.xml");

/// MuJoCo steps per control period (0.01 s = 4 × 0.0025 s, as rapier's substeps).
const SUBSTEPS: usize = 4;

/// The agent on two slide joints; [`SUBSTEPS`] `mj_step`s per control period.
pub(crate) struct MujocoAgent {
    sim: Sim,
    x: usize,
    y: usize,
}

impl MujocoAgent {
    /// Compiles the arena; joint indices are resolved once, here.
    pub(crate) fn new() -> Result<Self, String> {
        let sim = Sim::from_xml_str(POINT_MJCF, "assets/mjcf/point/point.xml")
            .map_err(|e| e.to_string())?;
        let x = sim
            .id(ObjKind::Joint, "agent_x")
            .map_err(|e| e.to_string())?;
        let y = sim
            .id(ObjKind::Joint, "agent_y")
            .map_err(|e| e.to_string())?;
        Ok(Self { sim, x, y })
    }
}

impl AgentPhysics for MujocoAgent {
    fn reset(&mut self, start: [f32; 2]) -> Result<(), String> {
        self.sim.reset();
        // Slide joints: qpos index = joint index here (one dof each).
        self.sim.qpos_mut()[self.x] = f64::from(start[0]);
        self.sim.qpos_mut()[self.y] = f64::from(start[1]);
        self.sim.forward().map_err(|e| e.to_string())
    }

    fn set_force(&mut self, force: [f32; 2]) {
        let ctrl = [
            f64::from(force[0] / FORCE_GAIN),
            f64::from(force[1] / FORCE_GAIN),
        ];
        // Finite and of the right size: the env checked the action.
        let _ = self.sim.set_ctrl(&ctrl);
    }

    fn step(&mut self) -> Result<(), String> {
        for _ in 0..SUBSTEPS {
            self.sim.step().map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn position(&self) -> [f32; 2] {
        let q = self.sim.qpos();
        [q[self.x] as f32, q[self.y] as f32]
    }

    fn velocity(&self) -> [f32; 2] {
        let v = self.sim.qvel();
        [v[self.x] as f32, v[self.y] as f32]
    }
}
