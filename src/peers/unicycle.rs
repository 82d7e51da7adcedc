//! A unicycle seen as a single integrator: the point a fixed distance ahead of its centre
//! moves with any velocity the robot is given, through v and omega (docs/peers.md, section 1).

use smpc_formulations::Problem;
use smpc_formulations::{euler_step, Pose, RobotParams, Unicycle, WheelSpeeds};
use smpc_formulations::{Plan, SolveReport};

/// A 2-vector (m or m/s).
pub type Vec2 = nalgebra::Vector2<f64>;

/// The point `distance_m` ahead of a robot's centre along its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// How far ahead of the centre the point is (m).
    pub distance_m: f64,
}

impl Projection {
    /// Where the point is for a robot at `pose`.
    pub fn point(&self, pose: &Pose) -> Vec2 {
        let (s, c) = pose.theta_rad.sin_cos();
        Vec2::new(
            pose.x_m + self.distance_m * c,
            pose.y_m + self.distance_m * s,
        )
    }

    /// The point's velocity when the robot at `pose` runs `u`.
    pub fn velocity(&self, pose: &Pose, u: &Unicycle) -> Vec2 {
        let (s, c) = pose.theta_rad.sin_cos();
        let w = self.distance_m * u.omega_radps;
        Vec2::new(u.v_mps * c - w * s, u.v_mps * s + w * c)
    }

    /// The v and omega that move the point of a robot at `pose` with velocity `dp`.
    pub fn unicycle(&self, pose: &Pose, dp: &Vec2) -> Unicycle {
        let (s, c) = pose.theta_rad.sin_cos();
        Unicycle {
            v_mps: c * dp.x + s * dp.y,
            omega_radps: (c * dp.y - s * dp.x) / self.distance_m,
        }
    }

    /// The largest point speed `robot`'s wheels follow in every direction of the point.
    pub fn top_speed_mps(&self, robot: &RobotParams) -> f64 {
        let lever = 0.5 * robot.inter_wheel_m / self.distance_m;
        robot.wheel_speed_max_mps / (1.0 + lever * lever).sqrt()
    }
}

/// The wheel speeds of `u`, both scaled down by one factor when the faster wheel would pass
/// `robot`'s limit (so the point keeps its direction of motion).
pub fn within_wheel_limits(u: &Unicycle, robot: &RobotParams) -> WheelSpeeds {
    let w = u.to_wheels(robot.inter_wheel_m);
    let fastest = w.right_mps.abs().max(w.left_mps.abs());
    if fastest > robot.wheel_speed_max_mps {
        w.scaled(robot.wheel_speed_max_mps / fastest)
    } else {
        w
    }
}

/// A peer's plan: every robot's point velocity as wheel speeds within their limit, the pose
/// one sample on, and the report `report` makes of the plan's cost (the distance of every
/// predicted position to its reference).
pub fn direct_plan(
    problem: &Problem<'_>,
    projection: &Projection,
    velocities: &[Vec2],
    report: impl FnOnce(f64) -> SolveReport,
) -> Plan {
    let robot = &problem.scene.robot;
    let mut wheels = Vec::with_capacity(velocities.len());
    let mut predicted = Vec::with_capacity(velocities.len());
    let mut cost = 0.0;
    for ((pose, dp), r) in problem.poses.iter().zip(velocities).zip(problem.references) {
        let w = within_wheel_limits(&projection.unicycle(pose, dp), robot);
        let next = euler_step(
            pose,
            &w.to_unicycle(robot.inter_wheel_m),
            problem.scene.sample_time_s,
        );
        cost += next.point().distance(r);
        wheels.push(w);
        predicted.push(vec![next]);
    }
    Plan {
        sequences: vec![Vec::new(); velocities.len()],
        predicted,
        report: report(cost),
        wheels: Some(wheels),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_point_moves_as_it_is_told_and_the_top_speed_fits_the_wheels() {
        let p = Projection { distance_m: 0.03 };
        let robot = RobotParams::default();
        let pose = Pose::new(0.2, -0.1, 0.7);
        let top = p.top_speed_mps(&robot);
        for k in 0..16 {
            let a = k as f64 * std::f64::consts::PI / 8.0;
            let dp = Vec2::new(a.cos(), a.sin()) * top;
            let u = p.unicycle(&pose, &dp);
            assert!((p.velocity(&pose, &u) - dp).norm() < 1e-12);
            let w = u.to_wheels(robot.inter_wheel_m);
            assert!(w.right_mps.abs().max(w.left_mps.abs()) <= robot.wheel_speed_max_mps + 1e-12);
            assert_eq!(within_wheel_limits(&u, &robot), w);
        }
        // the direction atan(d_iw / 2d) off the heading is the hardest: there, at the top
        // speed, one wheel is at its limit
        let lever = 0.5 * robot.inter_wheel_m / p.distance_m;
        let hardest = 0.7 + lever.atan();
        let dp = Vec2::new(hardest.cos(), hardest.sin()) * top;
        let w = p.unicycle(&pose, &dp).to_wheels(robot.inter_wheel_m);
        assert!((w.right_mps.abs().max(w.left_mps.abs()) - 0.2).abs() < 1e-9);
        let fast = p.unicycle(&pose, &(Vec2::new(0.0, 1.0)));
        let w = within_wheel_limits(&fast, &robot);
        assert!((w.right_mps.abs().max(w.left_mps.abs()) - 0.2).abs() < 1e-12);
        let ratio = w.right_mps / w.left_mps;
        let raw = fast.to_wheels(robot.inter_wheel_m);
        assert!((ratio - raw.right_mps / raw.left_mps).abs() < 1e-9);
    }
}
