//! A planar arena on rapier3d: bodies move in the z = 0 plane, no gravity,
//! rotations locked, surrounded by four thick walls.
//!
//! The point tasks are 2-D; rapier3d (the user's chosen engine) simulates
//! them with the z translation and all rotations locked. "Floor friction"
//! is modelled as viscous linear damping, which is what a point mass on a
//! low-friction table amounts to at these speeds.

use rapier3d::prelude::*;

/// The shape of a body in the arena.
#[derive(Debug, Clone, Copy)]
pub(crate) enum DiscShape {
    /// A sphere of this radius (its section in the plane is a disc).
    Ball {
        /// Radius in metres.
        radius: f32,
    },
    /// An upright cylinder (axis along z).
    Cylinder {
        /// Radius in metres.
        radius: f32,
    },
}

/// A body to add to the arena.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DiscSpec {
    pub shape: DiscShape,
    pub position: [f32; 2],
    pub mass: f32,
    /// Viscous damping coefficient over mass, in 1/s (rapier's linear damping).
    pub damping: f32,
}

/// The arena and its bodies. Rebuilt at every reset, so an episode never
/// depends on solver state left by the previous one (bit-reproducible resets).
pub(crate) struct PlanarWorld {
    world: PhysicsWorld,
}

impl PlanarWorld {
    /// An empty arena [-half, half]² stepping with period `dt`.
    pub fn new(dt: f32, half: f32) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt;
        // Thick walls (0.5 m) so nothing tunnels through them in one step.
        let t = 0.5;
        for (x, y, hx, hy) in [
            (half + t, 0.0, t, half + 2.0 * t),
            (-half - t, 0.0, t, half + 2.0 * t),
            (0.0, half + t, half + 2.0 * t, t),
            (0.0, -half - t, half + 2.0 * t, t),
        ] {
            world.insert_collider(
                ColliderBuilder::cuboid(hx, hy, 0.5)
                    .translation(Vector::new(x, y, 0.0))
                    .friction(0.0)
                    .restitution(0.0),
                None,
            );
        }
        Self { world }
    }

    /// Adds a dynamic body confined to the plane.
    pub fn add(&mut self, spec: DiscSpec) -> RigidBodyHandle {
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(spec.position[0], spec.position[1], 0.0))
            .enabled_translations(true, true, false)
            .lock_rotations()
            .linear_damping(spec.damping)
            .can_sleep(false)
            .ccd_enabled(true);
        let collider = match spec.shape {
            DiscShape::Ball { radius } => ColliderBuilder::ball(radius),
            DiscShape::Cylinder { radius } => ColliderBuilder::cylinder(0.05, radius)
                // rapier's cylinders stand along y; turn the axis onto z.
                .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0)),
        }
        .mass(spec.mass)
        .friction(0.0)
        .restitution(0.0);
        self.world.insert(body, collider).0
    }

    /// Sets the force on `h` for the coming step (replacing the previous one).
    pub fn set_force(&mut self, h: RigidBodyHandle, force: [f32; 2]) {
        if let Some(b) = self.world.bodies.get_mut(h) {
            b.reset_forces(true);
            b.add_force(Vector::new(force[0], force[1], 0.0), true);
        }
    }

    /// Advances one period.
    pub fn step(&mut self) {
        self.world.step();
    }

    /// Position of `h` in the plane.
    pub fn position(&self, h: RigidBodyHandle) -> [f32; 2] {
        self.world
            .bodies
            .get(h)
            .map_or([f32::NAN; 2], |b| [b.translation().x, b.translation().y])
    }

    /// Velocity of `h` in the plane.
    pub fn velocity(&self, h: RigidBodyHandle) -> [f32; 2] {
        self.world
            .bodies
            .get(h)
            .map_or([f32::NAN; 2], |b| [b.linvel().x, b.linvel().y])
    }
}
