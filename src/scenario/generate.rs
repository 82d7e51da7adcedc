//! The scenario generator: the paper's scene from a path and a seed (ChaCha, the same on
//! every machine), and tiles of it side by side for large fleets.

use super::{robot_id, Scenario, MAX_ROBOTS, ROBOTS_PER_TILE};
use crate::error::{Error, Result};
use crate::scenario::paths::{sample_path, PathKind};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use smpc_formulations::TrackSpec;
use smpc_formulations::{
    Arena, Circle, ModeLibrary, ModePreset, Point, Pose, ReferenceSettings, RobotParams,
};

/// Draws a placement may take before the generator gives up.
const TRIES: usize = 20_000;

/// Parameters of the scenario generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorSettings {
    /// Number of robots (paper: 5).
    pub robots: usize,
    /// Number of obstacles (paper: 6).
    pub obstacles: usize,
    /// Smallest obstacle radius (m).
    pub obstacle_radius_min_m: f64,
    /// Largest obstacle radius (m).
    pub obstacle_radius_max_m: f64,
    /// Free gap kept between two obstacles and between an obstacle and a wall (m), so that
    /// a robot fits through.
    pub obstacle_gap_m: f64,
    /// Distance between the path and the arena walls (m).
    pub path_margin_m: f64,
    /// Spacing of the reference points along the path (m).
    pub reference_spacing_m: f64,
    /// Clearance of a start from obstacles, walls and other robots (m).
    pub start_clearance_m: f64,
    /// Smallest distance between two starts' centres (m), when it is more than the robots'
    /// diameter and the clearance: the Robotarium's own initialisation cannot bring robots
    /// closer to their starts (its barrier keeps points 0.05 m ahead of them 0.25 m apart).
    pub start_spacing_m: f64,
    /// Mode preset written into the scenario.
    pub modes: ModePreset,
}

impl Default for GeneratorSettings {
    fn default() -> Self {
        Self {
            robots: 5,
            obstacles: 6,
            obstacle_radius_min_m: 0.08,
            obstacle_radius_max_m: 0.2,
            obstacle_gap_m: 0.25,
            path_margin_m: 0.2,
            reference_spacing_m: 0.2,
            start_clearance_m: 0.1,
            start_spacing_m: 0.3,
            modes: ModePreset::Extended,
        }
    }
}

impl Scenario {
    /// Generates the scenario for `path` and `seed`.
    pub fn generate(path: PathKind, seed: u64, settings: &GeneratorSettings) -> Result<Self> {
        let robot = RobotParams::default();
        let arena = Arena::default();
        Self::generate_in(path, seed, settings, robot, arena)
    }

    /// Generates in a given arena (larger arenas for scaling runs).
    pub fn generate_in(
        path: PathKind,
        seed: u64,
        settings: &GeneratorSettings,
        robot: RobotParams,
        arena: Arena,
    ) -> Result<Self> {
        let path_points = sample_path(
            path,
            &arena,
            settings.path_margin_m,
            settings.reference_spacing_m,
        )?;
        // one stream per path and seed, so paths with the same seed differ
        let mut rng = ChaCha8Rng::seed_from_u64(
            seed ^ (0x9E37_79B9_7F4A_7C15u64.wrapping_mul(path as u64 + 1)),
        );
        let obstacles = place_obstacles(&mut rng, settings, &arena, &path_points)?;
        let starts = place_starts(&mut rng, settings, &robot, &arena, &obstacles)?;
        let scenario = Self {
            path,
            seed,
            robot,
            modes: ModeLibrary::preset(settings.modes, &robot),
            sample_time_s: 0.033,
            arena,
            obstacles,
            polygons: Vec::new(),
            starts,
            path_points,
            reference: ReferenceSettings::default(),
            tracks: Vec::new(),
        };
        scenario.validate()?;
        Ok(scenario)
    }

    /// A fleet of `robots` in tiles of the paper's scene side by side: tile k is the scene
    /// of `path` and seed `seed + k` in an arena of the default size, with its own copy of
    /// the path, its obstacles and five robots (the last tile the rest), the tiles joined
    /// wall to wall in a near-square grid so that robots of neighbouring tiles meet at the
    /// seams.
    pub fn tiled(
        path: PathKind,
        seed: u64,
        robots: usize,
        settings: &GeneratorSettings,
    ) -> Result<Self> {
        if robots == 0 || robots > MAX_ROBOTS {
            return Err(Error::invalid(
                "robots",
                format!("1 to {MAX_ROBOTS} robots"),
            ));
        }
        let tiles = robots.div_ceil(ROBOTS_PER_TILE);
        let columns = (tiles as f64).sqrt().ceil() as usize;
        let a = Arena::default();
        let (w, h) = (a.x_max_m - a.x_min_m, a.y_max_m - a.y_min_m);
        let mut whole: Option<Scenario> = None;
        for k in 0..tiles {
            let (c, r) = ((k % columns) as f64, (k / columns) as f64);
            let arena = Arena {
                x_min_m: a.x_min_m + c * w,
                x_max_m: a.x_max_m + c * w,
                y_min_m: a.y_min_m + r * h,
                y_max_m: a.y_max_m + r * h,
            };
            let tile_settings = GeneratorSettings {
                robots: ROBOTS_PER_TILE.min(robots - k * ROBOTS_PER_TILE),
                ..settings.clone()
            };
            let tile = Self::generate_in(
                path,
                seed + k as u64,
                &tile_settings,
                RobotParams::default(),
                arena,
            )?;
            whole = Some(match whole {
                None => tile,
                Some(mut all) => {
                    let first = all.starts.len();
                    all.tracks.push(TrackSpec {
                        path: tile.path_points,
                        robots: (first..first + tile.starts.len()).map(robot_id).collect(),
                    });
                    all.starts.extend(tile.starts);
                    all.obstacles.extend(tile.obstacles);
                    all.arena = Arena {
                        x_min_m: all.arena.x_min_m.min(arena.x_min_m),
                        x_max_m: all.arena.x_max_m.max(arena.x_max_m),
                        y_min_m: all.arena.y_min_m.min(arena.y_min_m),
                        y_max_m: all.arena.y_max_m.max(arena.y_max_m),
                    };
                    all
                }
            });
        }
        let scenario = whole.ok_or_else(|| Error::invalid("robots", "at least one robot"))?;
        scenario.validate()?;
        Ok(scenario)
    }
}

/// The obstacles of a generated scene, drawn from `rng`: apart from each other by the gap,
/// each near the path so that it covers or crowds it.
fn place_obstacles(
    rng: &mut ChaCha8Rng,
    settings: &GeneratorSettings,
    arena: &Arena,
    path_points: &[Point],
) -> Result<Vec<Circle>> {
    let (r_lo, r_hi) = (
        settings.obstacle_radius_min_m,
        settings.obstacle_radius_max_m,
    );
    if !(r_lo > 0.0 && r_hi >= r_lo) {
        return Err(Error::invalid(
            "obstacle_radius_min_m",
            "needs 0 < min <= max",
        ));
    }
    let gap = settings.obstacle_gap_m;
    place(settings.obstacles, "obstacles", |obstacles: &[Circle]| {
        let rad = rng.gen_range(r_lo..=r_hi);
        let lo_x = arena.x_min_m + rad + gap;
        let hi_x = arena.x_max_m - rad - gap;
        let lo_y = arena.y_min_m + rad + gap;
        let hi_y = arena.y_max_m - rad - gap;
        if lo_x >= hi_x || lo_y >= hi_y {
            return Err(Error::invalid(
                "obstacle_radius_max_m",
                "obstacles do not fit in the arena",
            ));
        }
        let c = Circle::new(rng.gen_range(lo_x..hi_x), rng.gen_range(lo_y..hi_y), rad);
        let apart = obstacles
            .iter()
            .all(|o| o.centre().distance(&c.centre()) > o.radius_m + c.radius_m + gap);
        // every obstacle should matter: keep it near the path so it covers or crowds it
        let near_path = path_points
            .iter()
            .any(|p| p.distance(&c.centre()) < c.radius_m + 2.0 * gap);
        Ok((apart && near_path).then_some(c))
    })
}

/// The robots' starts of a generated scene, drawn from `rng` after the obstacles: clear of
/// them, of the walls and of each other.
fn place_starts(
    rng: &mut ChaCha8Rng,
    settings: &GeneratorSettings,
    robot: &RobotParams,
    arena: &Arena,
    obstacles: &[Circle],
) -> Result<Vec<Pose>> {
    let clear = settings.start_clearance_m;
    place(settings.robots, "robots", |starts: &[Pose]| {
        let m = robot.radius_m + clear;
        let p = Pose::new(
            rng.gen_range(arena.x_min_m + m..arena.x_max_m - m),
            rng.gen_range(arena.y_min_m + m..arena.y_max_m - m),
            rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
        );
        let ok_obs = obstacles
            .iter()
            .all(|o| p.point().distance(&o.centre()) > o.radius_m + robot.radius_m + clear);
        let spacing = (2.0 * robot.radius_m + clear).max(settings.start_spacing_m);
        let ok_rob = starts
            .iter()
            .all(|q| q.point().distance(&p.point()) > spacing);
        Ok((ok_obs && ok_rob).then_some(p))
    })
}

/// `count` things drawn one after the other by `draw`, which sees those kept so far and
/// answers the next one or `None` to draw again; at most [`TRIES`] draws (else an error
/// naming `field`).
pub(crate) fn place<T>(
    count: usize,
    field: &str,
    mut draw: impl FnMut(&[T]) -> Result<Option<T>>,
) -> Result<Vec<T>> {
    let mut kept = Vec::with_capacity(count);
    for _ in 0..TRIES {
        if kept.len() == count {
            break;
        }
        if let Some(t) = draw(&kept)? {
            kept.push(t);
        }
    }
    if kept.len() < count {
        return Err(Error::invalid(
            field,
            format!("could not place {count} {field}"),
        ));
    }
    Ok(kept)
}
