//! What the formulation tests share.

use smpc_formulations::prelude::*;

/// The Robotarium robot with the `extended` modes in the default arena, with `obstacles`.
pub fn scene(obstacles: Vec<Circle>) -> Scene {
    let robot = RobotParams::default();
    Scene {
        robot,
        modes: ModeLibrary::preset(ModePreset::Extended, &robot),
        sample_time_s: 0.033,
        arena: Arena::default(),
        obstacles,
    }
}
