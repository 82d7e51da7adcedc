//! Embedding the formulation crate: one robot, one obstacle, drive to a reference with the
//! MILP switching MPC and print each sample's mode and the solve report.

use smpc_formulations::prelude::*;

fn main() -> Result<()> {
    // the Robotarium's robot, modes, sample time and arena, with one obstacle
    let scene = Scene::robotarium(RobotParams::default(), vec![Circle::new(0.0, 0.02, 0.1)]);
    let reference = [Point::new(0.5, 0.0)];
    let mut poses = vec![Pose::new(-0.5, 0.0, 1.0)];
    let mut mpc = MilpController::new(MilpSettings::default())?;
    for k in 0..400 {
        let plan = mpc.plan(&Problem {
            agents: &[],
            scene: &scene,
            poses: &poses,
            references: &reference,
        })?;
        let mode = &scene.modes.modes[plan.mode(0)];
        if k % 20 == 0 {
            println!(
                "k={k:3} pose=({:.3}, {:.3}, {:.2}) mode={:<9} status={} objective={:?} build={:.3} ms solve={:.3} ms size={:?}",
                poses[0].x_m,
                poses[0].y_m,
                poses[0].theta_rad,
                mode.name,
                plan.report.status.as_str(),
                plan.report.objective.map(|o| (o * 1e3).round() / 1e3),
                plan.report.build_time_s * 1e3,
                plan.report.solve_time_s * 1e3,
                plan.report.size
            );
        }
        poses[0] = smpc_formulations::euler_step(
            &poses[0],
            &mode.wheels.to_unicycle(scene.robot.inter_wheel_m),
            scene.sample_time_s,
        );
    }
    Ok(())
}
