//! The differential-drive robot, its speed conversions and the discrete model (7).

use crate::error::{check_between, check_coordinate, Error, Result};
use nalgebra::{Isometry2, Point2, UnitComplex, Vector2};
use serde::{Deserialize, Serialize};

/// Physical parameters of one robot. Defaults are the Robotarium defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParams {
    /// Body radius (m). Robotarium default 0.055.
    pub radius_m: f64,
    /// Distance between the wheels, d_iw (m). Robotarium default 0.105.
    pub inter_wheel_m: f64,
    /// Largest rim speed of either wheel (m/s). Robotarium default 0.2.
    pub wheel_speed_max_mps: f64,
    /// Wheel radius (m), used for wheel angular speeds. Robotarium default 0.016.
    pub wheel_radius_m: f64,
    /// The disc two robots must keep apart, when it is not the body (the Robotarium 2.1.0's
    /// collision disc ahead of the centre); `None`: the body circle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_footprint: Option<Footprint>,
}

/// A robot's collision disc for robot pairs: radius `radius_m`, centred `offset_m` ahead of
/// the robot's centre along its heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// How far ahead of the centre the disc's centre is (m).
    pub offset_m: f64,
    /// The disc's radius (m).
    pub radius_m: f64,
}

impl Footprint {
    /// Where the disc is centred for a robot at `pose`.
    pub fn centre(&self, pose: &Pose) -> Point {
        Point::new(
            pose.x_m + self.offset_m * pose.theta_rad.cos(),
            pose.y_m + self.offset_m * pose.theta_rad.sin(),
        )
    }
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            radius_m: 0.055,
            inter_wheel_m: 0.105,
            wheel_speed_max_mps: 0.2,
            wheel_radius_m: 0.016,
            pair_footprint: None,
        }
    }
}

/// The robots the Robotarium has had.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RobotPreset {
    /// The robot of the 2019 simulator snapshot on PyPI: wheel base 0.105 m (the default).
    #[default]
    Snapshot,
    /// The robot of the Robotarium's simulator 2.1.0: wheel base 0.11 m, body diameter
    /// 0.11 m, wheels capped at 0.2 m/s.
    #[serde(rename = "robotarium-2.1")]
    Robotarium21,
}

impl std::str::FromStr for RobotPreset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "snapshot" => Ok(Self::Snapshot),
            "robotarium-2.1" => Ok(Self::Robotarium21),
            other => Err(Error::invalid(
                "robot",
                format!("unknown robot `{other}` (expected snapshot or robotarium-2.1)"),
            )),
        }
    }
}

/// The shortest length a robot's radius, wheel base or wheel may have (m).
pub const LENGTH_MIN_M: f64 = 1e-3;
/// The longest length a robot's radius, wheel base or wheel may have (m).
pub const LENGTH_MAX_M: f64 = 10.0;
/// The lowest wheel speed limit a robot may have (m/s).
pub const WHEEL_SPEED_MIN_MPS: f64 = 1e-3;
/// The highest wheel speed limit a robot may have (m/s).
pub const WHEEL_SPEED_MAX_MPS: f64 = 20.0;

impl RobotParams {
    /// A preset robot. The 2.1 robot's wheel limit is 0.2 m/s less 1 mm/s: the simulator turns
    /// (v, omega) back into wheel speeds on its own, and a mode at the limit itself can round
    /// past it there. Its pair footprint is the simulator's collision disc: diameter 0.135 m,
    /// 0.025 m ahead of the centre.
    pub fn preset(preset: RobotPreset) -> Self {
        match preset {
            RobotPreset::Snapshot => Self::default(),
            RobotPreset::Robotarium21 => Self {
                radius_m: 0.055,
                inter_wheel_m: 0.11,
                wheel_speed_max_mps: 0.199,
                wheel_radius_m: 0.016,
                pair_footprint: Some(Footprint {
                    offset_m: 0.025,
                    radius_m: 0.0675,
                }),
            },
        }
    }

    /// Where the disc two robots keep apart is centred for a robot at `pose`.
    pub fn pair_centre(&self, pose: &Pose) -> Point {
        self.pair_footprint
            .map_or_else(|| pose.point(), |f| f.centre(pose))
    }

    /// The radius of the disc two robots keep apart (m).
    pub fn pair_radius_m(&self) -> f64 {
        self.pair_footprint.map_or(self.radius_m, |f| f.radius_m)
    }

    /// The radius of the circle round the centre that holds both the body and the pair
    /// disc, whatever the heading: the body's radius without a footprint.
    pub fn enclosing_radius_m(&self) -> f64 {
        self.pair_footprint.map_or(self.radius_m, |f| {
            self.radius_m.max(f.radius_m + f.offset_m.abs())
        })
    }

    /// Checks every field; `prefix` is prepended to field names in errors.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let field = |name: &str| format!("{prefix}{name}");
        let length =
            |name: &str, value: f64| check_between(&field(name), value, LENGTH_MIN_M, LENGTH_MAX_M);
        if let Some(f) = self.pair_footprint {
            check_coordinate(&field("pair_footprint.offset_m"), f.offset_m)?;
            length("pair_footprint.radius_m", f.radius_m)?;
        }
        length("radius_m", self.radius_m)?;
        length("inter_wheel_m", self.inter_wheel_m)?;
        check_between(
            &field("wheel_speed_max_mps"),
            self.wheel_speed_max_mps,
            WHEEL_SPEED_MIN_MPS,
            WHEEL_SPEED_MAX_MPS,
        )?;
        length("wheel_radius_m", self.wheel_radius_m)?;
        Ok(())
    }
}

/// A planar point (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// x (m).
    pub x_m: f64,
    /// y (m).
    pub y_m: f64,
}

impl Point {
    /// A point from its coordinates.
    pub const fn new(x_m: f64, y_m: f64) -> Self {
        Self { x_m, y_m }
    }
    /// Euclidean distance to `other`.
    pub fn distance(&self, other: &Point) -> f64 {
        let (dx, dy) = (self.x_m - other.x_m, self.y_m - other.y_m);
        (dx * dx + dy * dy).sqrt()
    }
    /// Checks both coordinates are finite.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_coordinate(&format!("{prefix}x_m"), self.x_m)?;
        check_coordinate(&format!("{prefix}y_m"), self.y_m)
    }
    /// The point as a nalgebra point.
    pub fn to_point2(&self) -> Point2<f64> {
        Point2::new(self.x_m, self.y_m)
    }
}

impl From<Point2<f64>> for Point {
    fn from(p: Point2<f64>) -> Self {
        Point::new(p.x, p.y)
    }
}

/// `p - q`: the vector from `q` to `p`.
impl std::ops::Sub for Point {
    type Output = Vector2<f64>;
    fn sub(self, q: Point) -> Vector2<f64> {
        Vector2::new(self.x_m - q.x_m, self.y_m - q.y_m)
    }
}

/// A robot pose: position and heading.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x (m).
    pub x_m: f64,
    /// y (m).
    pub y_m: f64,
    /// Heading, counter-clockwise from the x axis (rad).
    pub theta_rad: f64,
}

impl Pose {
    /// A pose from its components.
    pub const fn new(x_m: f64, y_m: f64, theta_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            theta_rad,
        }
    }
    /// The position part.
    pub fn point(&self) -> Point {
        Point::new(self.x_m, self.y_m)
    }
    /// Checks all components are finite.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_coordinate(&format!("{prefix}x_m"), self.x_m)?;
        check_coordinate(&format!("{prefix}y_m"), self.y_m)?;
        check_coordinate(&format!("{prefix}theta_rad"), self.theta_rad)
    }
    /// The heading as a rotation.
    pub fn heading(&self) -> UnitComplex<f64> {
        UnitComplex::new(self.theta_rad)
    }
    /// The pose as a rigid motion of the plane (the robot frame in the world frame).
    pub fn isometry(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x_m, self.y_m), self.theta_rad)
    }
}

/// Wheel rim speeds (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpeeds {
    /// Right wheel rim speed v_r (m/s).
    pub right_mps: f64,
    /// Left wheel rim speed v_l (m/s).
    pub left_mps: f64,
}

/// Unicycle speeds, what Robotarium's `set_velocities` takes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unicycle {
    /// Forward speed v (m/s).
    pub v_mps: f64,
    /// Turn rate omega, counter-clockwise positive (rad/s).
    pub omega_radps: f64,
}

/// Wheel angular speeds (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelAngularSpeeds {
    /// Right wheel (rad/s).
    pub right_radps: f64,
    /// Left wheel (rad/s).
    pub left_radps: f64,
}

impl WheelSpeeds {
    /// A pair of rim speeds.
    pub const fn new(right_mps: f64, left_mps: f64) -> Self {
        Self {
            right_mps,
            left_mps,
        }
    }
    /// v = (v_r + v_l)/2, omega = (v_r - v_l)/d_iw, as in (1)-(2).
    pub fn to_unicycle(&self, inter_wheel_m: f64) -> Unicycle {
        Unicycle {
            v_mps: 0.5 * (self.right_mps + self.left_mps),
            omega_radps: (self.right_mps - self.left_mps) / inter_wheel_m,
        }
    }
    /// Rim speed divided by wheel radius.
    pub fn to_angular(&self, wheel_radius_m: f64) -> WheelAngularSpeeds {
        WheelAngularSpeeds {
            right_radps: self.right_mps / wheel_radius_m,
            left_radps: self.left_mps / wheel_radius_m,
        }
    }
    /// Each wheel clipped to +/- `max_mps` separately, as the Robotarium simulator does
    /// (this can change the direction of the command).
    pub fn saturated(&self, max_mps: f64) -> Self {
        Self {
            right_mps: self.right_mps.clamp(-max_mps, max_mps),
            left_mps: self.left_mps.clamp(-max_mps, max_mps),
        }
    }
    /// These rim speeds scaled by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self::new(self.right_mps * factor, self.left_mps * factor)
    }
}

impl Unicycle {
    /// v_{r,l} = v +/- omega d_iw / 2.
    pub fn to_wheels(&self, inter_wheel_m: f64) -> WheelSpeeds {
        let half = 0.5 * self.omega_radps * inter_wheel_m;
        WheelSpeeds::new(self.v_mps + half, self.v_mps - half)
    }
}

impl WheelAngularSpeeds {
    /// Angular speed times wheel radius.
    pub fn to_rim(&self, wheel_radius_m: f64) -> WheelSpeeds {
        WheelSpeeds::new(
            self.right_radps * wheel_radius_m,
            self.left_radps * wheel_radius_m,
        )
    }
}

/// One forward-Euler step of the discrete model (7):
/// theta' = theta + T omega, p' = p + T v [cos theta, sin theta].
pub fn euler_step(pose: &Pose, speeds: &Unicycle, sample_time_s: f64) -> Pose {
    Pose {
        x_m: pose.x_m + sample_time_s * speeds.v_mps * pose.theta_rad.cos(),
        y_m: pose.y_m + sample_time_s * speeds.v_mps * pose.theta_rad.sin(),
        theta_rad: pose.theta_rad + sample_time_s * speeds.omega_radps,
    }
}

/// The exact solution of the continuous kinematics (2)-(3) over `dt_s` with constant speeds:
/// a circular arc (a straight segment when omega is 0). Below a turn of 1e-9 rad the arc is
/// taken as its chord, in the mid heading (the arc formula would lose its precision there);
/// whether exactly 1e-9 rad counts as straight changes nothing measurable (an equivalent
/// mutant of `<` to `<=`).
pub fn exact_step(pose: &Pose, speeds: &Unicycle, dt_s: f64) -> Pose {
    let w = speeds.omega_radps;
    let th = pose.theta_rad;
    let th1 = th + w * dt_s;
    let (dx, dy) = if (w * dt_s).abs() < 1e-9 {
        let c = speeds.v_mps * dt_s;
        (
            c * (th + 0.5 * w * dt_s).cos(),
            c * (th + 0.5 * w * dt_s).sin(),
        )
    } else {
        let r = speeds.v_mps / w;
        (r * (th1.sin() - th.sin()), -r * (th1.cos() - th.cos()))
    };
    Pose::new(pose.x_m + dx, pose.y_m + dy, th1)
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(theta_rad: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = theta_rad.rem_euclid(two_pi);
    if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_straight_steps_are_the_chord_in_the_mid_heading() {
        // turns below 1e-9 rad: the chord of length v dt (its sinc factor is 1 - 1e-19)
        for (w, dt) in [(9e-10, 1.0), (-9e-10, 1.0), (9e-8, 0.01), (0.0, 0.5)] {
            let start = Pose::new(0.1, 0.2, 0.3);
            let u = Unicycle {
                v_mps: 0.2,
                omega_radps: w,
            };
            let got = exact_step(&start, &u, dt);
            let mid = 0.3 + 0.5 * w * dt;
            let (x, y) = (0.1 + 0.2 * dt * mid.cos(), 0.2 + 0.2 * dt * mid.sin());
            assert!((got.x_m - x).abs() < 1e-14, "w {w}: x {} vs {x}", got.x_m);
            assert!((got.y_m - y).abs() < 1e-14, "w {w}: y {} vs {y}", got.y_m);
            assert!((got.theta_rad - (0.3 + w * dt)).abs() < 1e-15);
        }
    }

    #[test]
    fn conversions_round_trip() {
        let d = 0.105;
        let w = WheelSpeeds::new(0.2, -0.05);
        let u = w.to_unicycle(d);
        assert!((u.v_mps - 0.075).abs() < 1e-12);
        assert!((u.omega_radps - 0.25 / d).abs() < 1e-12);
        let back = u.to_wheels(d);
        assert!((back.right_mps - w.right_mps).abs() < 1e-12);
        assert!((back.left_mps - w.left_mps).abs() < 1e-12);
        let ang = w.to_angular(0.016);
        assert!((ang.right_radps - 12.5).abs() < 1e-9);
        let rim = ang.to_rim(0.016);
        assert!((rim.left_mps - w.left_mps).abs() < 1e-12);
    }

    #[test]
    fn exact_step_matches_fine_euler() {
        let p = Pose::new(0.1, -0.2, 0.7);
        let u = Unicycle {
            v_mps: 0.19,
            omega_radps: -1.3,
        };
        let exact = exact_step(&p, &u, 0.5);
        let mut q = p;
        for _ in 0..100_000 {
            q = euler_step(&q, &u, 0.5 / 100_000.0);
        }
        assert!((exact.x_m - q.x_m).abs() < 1e-5 && (exact.y_m - q.y_m).abs() < 1e-5);
        assert!((exact.theta_rad - q.theta_rad).abs() < 1e-9);
    }

    #[test]
    fn saturation_clips_each_wheel() {
        let w = WheelSpeeds::new(0.3, -0.25).saturated(0.2);
        assert_eq!(w, WheelSpeeds::new(0.2, -0.2));
    }

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = wrap_angle(k as f64 * 0.9);
            assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI + 1e-12);
        }
    }
}
