//! Proximity groups: robots linked, directly or through others, by being closer than r_prx.
//! Robots in different groups share no row, so each group is its own MILP, with a scene of
//! only the obstacles that can matter to it (`docs/formulation.md`, section 11).

use super::prepared::Prepared;
use crate::agents::MovingAgent;
use crate::model::{Point, Pose};
use crate::problem::{Problem, Scene};
use crate::spatial::Grid;

/// Groups of robots linked, directly or through others, by being closer than `radius_m`;
/// each group's members ascending, the groups in the order of their first member.
/// `grid` buckets `positions`.
pub(crate) fn proximity_groups(positions: &[Point], grid: &Grid, radius_m: f64) -> Vec<Vec<usize>> {
    let n = positions.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in grid.near(&positions[i], radius_m) {
            if j > i && positions[i].distance(&positions[j]) < radius_m {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut index_of_root = vec![usize::MAX; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[index_of_root[r]].push(i);
    }
    groups
}

/// One proximity group as a problem of its own.
#[derive(Debug, Clone)]
pub(crate) struct Group {
    /// The group's robots, as indices into the fleet.
    pub members: Vec<usize>,
    /// The scene with only the obstacles within r_prx of a member or in a member's way to
    /// its reference.
    pub scene: Scene,
    pub poses: Vec<Pose>,
    pub references: Vec<Point>,
    /// Robots of other groups in some member's way to its reference (the cost-to-go goes
    /// round them).
    pub others: Vec<Point>,
    /// The moving agents (every one: the rows keep only those a member can meet).
    pub agents: Vec<MovingAgent>,
}

impl Group {
    /// The group's problem.
    pub fn problem(&self) -> Problem<'_> {
        Problem {
            agents: &self.agents,
            scene: &self.scene,
            poses: &self.poses,
            references: &self.references,
        }
    }
}

/// The fleet of `problem` cut into its proximity groups. `robot_way_round_m`: the radius of
/// the way round another robot before the cost-to-go grows it, when the cost-to-go goes round
/// robots (the enumerated formulation); `None` lists no `others`.
pub(crate) fn split(
    problem: &Problem<'_>,
    prepared: &Prepared,
    robot_way_round_m: Option<f64>,
) -> Vec<Group> {
    let now: Vec<Point> = problem.poses.iter().map(Pose::point).collect();
    let r_prx = prepared.settings().proximity_radius_m;
    let robots = Grid::new(&now, r_prx);
    let mut group_of = vec![0usize; now.len()];
    let groups = proximity_groups(&now, &robots, r_prx);
    for (g, members) in groups.iter().enumerate() {
        for &i in members {
            group_of[i] = g;
        }
    }
    groups
        .into_iter()
        .enumerate()
        .map(|(g, members)| {
            let obstacles = local_obstacles(problem, prepared, &now, &members);
            let others = robot_way_round_m.map_or_else(Vec::new, |radius_m| {
                robots_in_the_way(problem, prepared, &robots, &members, radius_m, |j| {
                    group_of[j] != g
                })
            });
            Group {
                scene: Scene {
                    obstacles: obstacles
                        .iter()
                        .map(|&k| problem.scene.obstacles[k])
                        .collect(),
                    ..problem.scene.clone()
                },
                poses: members.iter().map(|&i| problem.poses[i]).collect(),
                references: members.iter().map(|&i| problem.references[i]).collect(),
                others: others.iter().map(|&j| now[j]).collect(),
                agents: problem.agents.to_vec(),
                members,
            }
        })
        .collect()
}

/// The indices (ascending) of the obstacles within r_prx of a member, or that may be in a
/// member's way to its reference.
fn local_obstacles(
    problem: &Problem<'_>,
    prepared: &Prepared,
    now: &[Point],
    members: &[usize],
) -> Vec<usize> {
    let obstacles = &problem.scene.obstacles;
    let r_prx = prepared.settings().proximity_radius_m;
    let (rounding, reach) = (prepared.rounding(problem.scene), prepared.reach_m);
    let widest = rounding.blocker(
        &crate::geometry::Circle::new(0.0, 0.0, prepared.widest_obstacle_m),
        false,
    );
    let pad = (widest.radius_m + reach).max(r_prx + prepared.widest_obstacle_m);
    let mut kept: Vec<usize> = Vec::new();
    for &i in members {
        let (p, rf) = (now[i], problem.references[i]);
        kept.extend(
            prepared
                .obstacle_grid
                .near_segment(&p, &rf, pad)
                .filter(|&k| {
                    let o = &obstacles[k];
                    p.distance(&o.centre()) < r_prx + o.radius_m
                        || rounding.blocker(o, false).may_block(&p, &rf, reach)
                }),
        );
    }
    kept.sort_unstable();
    kept.dedup();
    kept
}

/// The indices (ascending) of the robots accepted by `outside` that may be in a member's
/// way to its reference, each a circle of `way_round_m` grown as the cost-to-go grows it.
fn robots_in_the_way(
    problem: &Problem<'_>,
    prepared: &Prepared,
    robots: &Grid,
    members: &[usize],
    way_round_m: f64,
    outside: impl Fn(usize) -> bool,
) -> Vec<usize> {
    let (rounding, reach) = (prepared.rounding(problem.scene), prepared.reach_m);
    let circle = |p: &Pose| crate::geometry::Circle::new(p.x_m, p.y_m, way_round_m);
    let radius = rounding
        .blocker(&crate::geometry::Circle::new(0.0, 0.0, way_round_m), true)
        .radius_m;
    let mut kept: Vec<usize> = Vec::new();
    for &i in members {
        let (p, rf) = (problem.poses[i].point(), problem.references[i]);
        kept.extend(robots.near_segment(&p, &rf, radius + reach).filter(|&j| {
            outside(j)
                && rounding
                    .blocker(&circle(&problem.poses[j]), true)
                    .may_block(&p, &rf, reach)
        }));
    }
    kept.sort_unstable();
    kept.dedup();
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_the_linked_robots_however_they_are_bucketed() {
        // a chain 0-1-2 (each link 0.4 m), a pair 3-4 far away, and 5 alone
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(0.4, 0.0),
            Point::new(0.8, 0.0),
            Point::new(5.0, 5.0),
            Point::new(5.0, 5.3),
            Point::new(-4.0, 2.0),
        ];
        let groups = |radius_m: f64| proximity_groups(&pts, &Grid::new(&pts, radius_m), radius_m);
        assert_eq!(groups(0.5), vec![vec![0, 1, 2], vec![3, 4], vec![5]]);
        assert_eq!(groups(0.29).len(), 6);
    }
}
