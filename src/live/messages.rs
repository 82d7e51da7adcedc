//! A fleet's scene and step as Foxglove's standard messages: `SceneUpdate`s (what moves:
//! robots as discs with their headings, references, planned horizons, the moving agents;
//! what stays: obstacles, walls, paths), `FrameTransforms` (`map` to each robot),
//! `PosesInFrame`, `Log`, and the call's figures as a plottable message of its own.

use foxglove::messages::{
    line_primitive, ArrowPrimitive, Color, CylinderPrimitive, FrameTransform, FrameTransforms,
    LinePrimitive, Point3, Pose, PosesInFrame, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use smpc_api::live::{LiveFrame, LiveScene};
use smpc_formulations::Point;

/// The fixed frame everything is drawn in.
pub const MAP_FRAME: &str = "map";

/// Height of a robot's or an obstacle's drawn cylinder (m).
const BODY_HEIGHT_M: f64 = 0.05;

/// The colours of the robots, in the fleet's order (the page uses the same).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0xe6, 0x19, 0x4b),
    (0x3c, 0xb4, 0x4b),
    (0x43, 0x63, 0xd8),
    (0xf5, 0x82, 0x31),
    (0x91, 0x1e, 0xb4),
    (0x42, 0xd4, 0xf4),
    (0xf0, 0x32, 0xe6),
    (0x9a, 0x63, 0x24),
];

/// The call's figures at one sample, for Foxglove's plot panel.
#[derive(Debug, Clone, PartialEq, foxglove::Encode)]
pub struct CallStats {
    /// The sample index.
    pub sample: u64,
    /// J_k: the sum of the robots' distances to their references (m).
    pub cost_m: f64,
    /// The controller's time for the call (ms).
    pub call_ms: f64,
    /// 1 when the call ended with a plan of the controller's own, 0 for a fallback or a stop.
    pub solved: u32,
}

/// A timestamp `t_ns` nanoseconds after the Unix epoch.
pub fn timestamp(t_ns: u64) -> Timestamp {
    Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

fn color(i: usize, alpha: f64) -> Color {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    Color {
        r: f64::from(r) / 255.0,
        g: f64::from(g) / 255.0,
        b: f64::from(b) / 255.0,
        a: alpha,
    }
}

fn grey(level: f64, alpha: f64) -> Color {
    Color {
        r: level,
        g: level,
        b: level,
        a: alpha,
    }
}

fn heading(theta_rad: f64) -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: (theta_rad / 2.0).sin(),
        w: (theta_rad / 2.0).cos(),
    }
}

fn pose_at(x_m: f64, y_m: f64, z_m: f64, theta_rad: f64) -> Pose {
    Pose {
        position: Some(Vector3 {
            x: x_m,
            y: y_m,
            z: z_m,
        }),
        orientation: Some(heading(theta_rad)),
    }
}

fn disc(x_m: f64, y_m: f64, radius_m: f64, color: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(pose_at(x_m, y_m, BODY_HEIGHT_M / 2.0, 0.0)),
        size: Some(Vector3 {
            x: 2.0 * radius_m,
            y: 2.0 * radius_m,
            z: BODY_HEIGHT_M,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(color),
    }
}

fn line(
    points: &[Point],
    kind: line_primitive::Type,
    thickness: f64,
    color: Color,
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(pose_at(0.0, 0.0, 0.0, 0.0)),
        thickness,
        scale_invariant: false,
        points: points
            .iter()
            .map(|p| Point3 {
                x: p.x_m,
                y: p.y_m,
                z: 0.01,
            })
            .collect(),
        color: Some(color),
        ..Default::default()
    }
}

fn entity(id: String, stamp: Timestamp) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp),
        frame_id: MAP_FRAME.to_string(),
        id,
        ..Default::default()
    }
}

/// The static part: obstacles (grey cylinders), walls (outlines), the paths (thin loops).
fn scene_entities(scene: &LiveScene, stamp: Timestamp) -> Vec<SceneEntity> {
    let mut obstacles = entity("obstacles".into(), stamp);
    obstacles.cylinders = scene
        .obstacles
        .iter()
        .map(|o| disc(o.x_m, o.y_m, o.radius_m, grey(0.35, 1.0)))
        .collect();
    obstacles.lines = scene
        .polygons
        .iter()
        .map(|g| {
            line(
                &g.vertices,
                line_primitive::Type::LineLoop,
                0.02,
                grey(0.2, 1.0),
            )
        })
        .collect();
    let mut paths = entity("paths".into(), stamp);
    paths.lines = scene
        .paths
        .iter()
        .map(|p| line(p, line_primitive::Type::LineLoop, 0.005, grey(0.6, 0.8)))
        .collect();
    vec![obstacles, paths]
}

/// One robot's entity: its disc, a heading arrow, its reference (a small sphere) and its
/// planned horizon (a line strip from where it is).
fn robot_entity(i: usize, frame: &LiveFrame, radius_m: f64, stamp: Timestamp) -> SceneEntity {
    let r = &frame.robots[i];
    let mut e = entity(format!("robot/{}", r.id), stamp);
    e.cylinders = vec![disc(r.x_m, r.y_m, radius_m, color(i, 1.0))];
    e.arrows = vec![ArrowPrimitive {
        pose: Some(pose_at(r.x_m, r.y_m, BODY_HEIGHT_M + 0.01, r.theta_rad)),
        shaft_length: 1.2 * radius_m,
        shaft_diameter: 0.2 * radius_m,
        head_length: 0.5 * radius_m,
        head_diameter: 0.5 * radius_m,
        color: Some(grey(0.0, 1.0)),
    }];
    e.spheres = vec![SpherePrimitive {
        pose: Some(pose_at(r.reference.x_m, r.reference.y_m, 0.02, 0.0)),
        size: Some(Vector3 {
            x: 0.04,
            y: 0.04,
            z: 0.04,
        }),
        color: Some(color(i, 0.6)),
    }];
    let mut horizon = vec![Point::new(r.x_m, r.y_m)];
    horizon.extend(&r.horizon);
    e.lines = vec![line(
        &horizon,
        line_primitive::Type::LineStrip,
        0.01,
        color(i, 0.9),
    )];
    e
}

/// What stays put: the obstacles, walls and paths of `scene`.
pub fn world_update(scene: &LiveScene, stamp: Timestamp) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities: scene_entities(scene, stamp),
    }
}

/// What moves at a step: every robot's entity, the moving agents'.
pub fn scene_update(scene: &LiveScene, frame: &LiveFrame, stamp: Timestamp) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = (0..frame.robots.len())
        .map(|i| robot_entity(i, frame, scene.robot_radius_m, stamp))
        .collect();
    let mut agents = entity("agents".into(), stamp);
    agents.cylinders = frame
        .agents
        .iter()
        .map(|a| {
            let amber = Color {
                r: 0.75,
                g: 0.5,
                b: 0.0,
                a: 0.8,
            };
            disc(a.x_m, a.y_m, a.radius_m, amber)
        })
        .collect();
    agents.lines = frame
        .agents
        .iter()
        .map(|a| {
            let ahead = Point::new(a.x_m + a.vx_mps, a.y_m + a.vy_mps);
            line(
                &[Point::new(a.x_m, a.y_m), ahead],
                line_primitive::Type::LineStrip,
                0.01,
                grey(0.3, 1.0),
            )
        })
        .collect();
    entities.push(agents);
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// `map` to each robot's own frame (`robot/<id>`), from its measured pose.
pub fn transforms(frame: &LiveFrame, stamp: Timestamp) -> FrameTransforms {
    FrameTransforms {
        transforms: frame
            .robots
            .iter()
            .map(|r| FrameTransform {
                timestamp: Some(stamp),
                parent_frame_id: MAP_FRAME.to_string(),
                child_frame_id: format!("robot/{}", r.id),
                translation: Some(Vector3 {
                    x: r.x_m,
                    y: r.y_m,
                    z: 0.0,
                }),
                rotation: Some(heading(r.theta_rad)),
            })
            .collect(),
    }
}

/// Every robot's measured pose in `map`, in the fleet's order.
pub fn poses(frame: &LiveFrame, stamp: Timestamp) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(stamp),
        frame_id: MAP_FRAME.to_string(),
        poses: frame
            .robots
            .iter()
            .map(|r| pose_at(r.x_m, r.y_m, 0.0, r.theta_rad))
            .collect(),
    }
}

/// The call's figures.
pub fn call_stats(frame: &LiveFrame) -> CallStats {
    CallStats {
        sample: frame.sample,
        cost_m: frame.cost_m,
        call_ms: frame.call_ms,
        solved: u32::from(frame.solved),
    }
}

/// What a step says for the log panel: a missed deadline, a busy fleet, a fallback; none
/// for a plan on time.
pub fn log_line(frame: &LiveFrame) -> Option<(foxglove::messages::log::Level, String)> {
    use foxglove::messages::log::Level;
    if frame.deadline_missed {
        return Some((
            Level::Error,
            format!(
                "sample {}: deadline missed, every robot stops",
                frame.sample
            ),
        ));
    }
    if frame.busy {
        return Some((
            Level::Warning,
            format!(
                "sample {}: the previous step still solving, every robot stops",
                frame.sample
            ),
        ));
    }
    (!frame.solved).then(|| {
        (
            Level::Warning,
            format!("sample {}: {}", frame.sample, frame.status),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::log::Level;
    use smpc_api::live::LiveRobot;

    fn frame(status: &str, solved: bool, deadline_missed: bool) -> LiveFrame {
        LiveFrame {
            fleet: "f".into(),
            sample: 7,
            t_s: 0.231,
            status: status.into(),
            solved,
            deadline_missed,
            busy: false,
            call_ms: 1.5,
            cost_m: 0.4,
            robots: vec![LiveRobot {
                id: "r0".into(),
                x_m: 0.5,
                y_m: -0.25,
                theta_rad: std::f64::consts::FRAC_PI_2,
                mode: "forward".into(),
                reference: Point::new(1.0, 0.0),
                horizon: vec![Point::new(0.5, -0.2)],
            }],
            agents: Vec::new(),
        }
    }

    #[test]
    fn a_missed_deadline_and_a_fallback_are_logged_a_plan_on_time_is_not() {
        assert_eq!(log_line(&frame("optimal", true, false)), None);
        let (level, text) = log_line(&frame("fallback_stop", false, false)).expect("logged");
        assert_eq!(level, Level::Warning);
        assert!(text.contains("fallback_stop"), "{text}");
        let (level, text) = log_line(&frame("fallback_stop", false, true)).expect("logged");
        assert_eq!(level, Level::Error);
        assert!(text.contains("deadline missed"), "{text}");
        assert_eq!(call_stats(&frame("fallback_stop", false, true)).solved, 0);
    }

    #[test]
    fn a_robot_is_drawn_where_it_is_heading_as_it_heads() {
        let f = frame("optimal", true, false);
        let scene = LiveScene {
            fleet: "f".into(),
            version: 0,
            arena: smpc_formulations::Arena::default(),
            robot_radius_m: 0.055,
            obstacles: Vec::new(),
            polygons: Vec::new(),
            paths: Vec::new(),
        };
        let update = scene_update(&scene, &f, timestamp(0));
        let robot = &update.entities[0];
        assert_eq!(robot.id, "robot/r0");
        let pose = robot.arrows[0].pose.expect("pose");
        let q = pose.orientation.expect("orientation");
        // a quarter turn about z
        assert!((q.z - (0.5f64).sqrt()).abs() < 1e-12 && (q.w - (0.5f64).sqrt()).abs() < 1e-12);
        let p = robot.cylinders[0]
            .pose
            .expect("pose")
            .position
            .expect("position");
        assert_eq!((p.x, p.y), (0.5, -0.25));
        // the horizon starts where the robot is
        assert_eq!(robot.lines[0].points[0].x, 0.5);
        assert_eq!(robot.lines[0].points.len(), 2);
    }
}
