"""Schemathesis hooks: the cross-field rules of `api/openapi.yaml` that JSON Schema cannot state.

The document states these rules in its descriptions (Arena, FleetSpec.robots, FleetSpec.tracks);
a generated body that breaks one of them is a request the contract itself calls invalid, so
the hooks bring each body that the generator means to be valid (the positive cases) within
them. Negative cases are left as generated. Loaded through SCHEMATHESIS_HOOKS by
scripts/api_contract.sh.
"""

import math

import schemathesis
from schemathesis import GenerationMode

ROBOT_DEFAULTS = {"radius_m": 0.055, "wheel_speed_max_mps": 0.2}
MAX_PATH_POINTS = 2000
MAX_SEQUENCES = 4096
PRESET_MODES = {"paper": 3, "extended": 6}
MILP_KINDS = {"pol", "milp", "fixed-facet"}
FLEET_BODIES = {"createFleet": lambda body: body, "solve": lambda body: body.get("fleet")}
MAX_AGENT_SPEED_MPS = 5.0
# a generated polygon is replaced by a square this wide about its first vertex
POLYGON_SIDE_M = 0.02


def _ordered(lower, upper):
    """A pair with upper strictly above lower (both finite numbers within the document's bounds)."""
    if upper > lower:
        return lower, upper
    if lower > upper:
        return upper, lower
    # equal: the next number above, or below at the top of the range
    above = math.nextafter(upper, math.inf)
    return (lower, above) if above <= 1e6 else (math.nextafter(lower, -math.inf), upper)


def _order_arena(arena):
    for low, high in (("x_min_m", "x_max_m"), ("y_min_m", "y_max_m")):
        a, b = arena.get(low), arena.get(high)
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            arena[low], arena[high] = _ordered(a, b)


def _unused(name, taken, stem):
    """`name`, or `stem-0`, `stem-1`, ... the first not in `taken`; then taken too."""
    n = 0
    while name in taken:
        name, n = f"{stem}-{n}", n + 1
    taken.add(name)
    return name


def _part(fleet, key):
    """The object `fleet[key]`, or an empty one when it is not given (its defaults hold)."""
    value = fleet.get(key)
    return value if isinstance(value, dict) else {}


def _grown_m(fleet):
    """How far beyond its radius an obstacle keeps a reference point: robot radius and inflation."""
    return _number(_part(fleet, "robot").get("radius_m"), ROBOT_DEFAULTS["radius_m"]) + _number(
        _part(fleet, "reference").get("inflation_m"), 0.0
    )


def _inside(point, obstacle, grown_m):
    """The point lies within the obstacle grown by `grown_m`."""
    dx = _number(point.get("x_m"), 0.0) - _number(obstacle.get("x_m"), 0.0)
    dy = _number(point.get("y_m"), 0.0) - _number(obstacle.get("y_m"), 0.0)
    return math.hypot(dx, dy) <= _number(obstacle.get("radius_m"), 0.0) + grown_m


def _unique_ids(robots):
    """Renames a repeated id to one not used yet (printable ASCII, as the document asks)."""
    seen = set()
    for i, robot in enumerate(robots):
        if isinstance(robot, dict) and isinstance(robot.get("id"), str):
            robot["id"] = _unused(robot["id"], seen, f"r{i}")
    return seen


def _tracks_name_fleet_robots(fleet, ids):
    """Each track names robots of the fleet, each id on one track at most."""
    taken = set()
    for track in fleet.get("tracks") or []:
        if isinstance(track, dict) and isinstance(track.get("robots"), list):
            kept = []
            for rid in track["robots"]:
                if rid in ids and rid not in taken:
                    kept.append(rid)
                    taken.add(rid)
            track["robots"] = kept


def _number(value, default):
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else default


def _modes_within_the_robot(fleet):
    """Mode 0 stop, every wheel speed within the robot's limit, each name once."""
    library = fleet.get("modes")
    if not isinstance(library, dict) or not isinstance(library.get("modes"), list):
        return
    limit = _number(
        _part(fleet, "robot").get("wheel_speed_max_mps"), ROBOT_DEFAULTS["wheel_speed_max_mps"]
    )
    names = set()
    for k, mode in enumerate(library["modes"]):
        if not isinstance(mode, dict):
            continue
        wheels = mode.get("wheels")
        if isinstance(wheels, dict):
            for side in ("right_mps", "left_mps"):
                speed = _number(wheels.get(side), 0.0)
                wheels[side] = 0.0 if k == 0 else max(-limit, min(limit, speed))
        if isinstance(mode.get("name"), str):
            mode["name"] = _unused(mode["name"], names, f"m{k}")


def _paths_clear_somewhere(fleet):
    """Drops the obstacles that cover the first point of a path (grown as the document says)."""
    paths = [fleet.get("path")] + [t.get("path") for t in fleet.get("tracks") or [] if isinstance(t, dict)]
    for path in paths:
        if isinstance(path, list) and path and isinstance(path[0], dict):
            _clear_of_obstacles(fleet, path[0])


def _clear_of_obstacles(fleet, first):
    obstacles = fleet.get("obstacles")
    if not isinstance(obstacles, list):
        return
    grown = _grown_m(fleet)
    fleet["obstacles"] = [o for o in obstacles if not (isinstance(o, dict) and _inside(first, o, grown))]


def _tracks_within_bounds(fleet):
    """At most one track per robot, all paths together at most 2000 points."""
    tracks = fleet.get("tracks")
    if not isinstance(tracks, list):
        return
    robots = fleet.get("robots") if isinstance(fleet.get("robots"), list) else []
    total = len(fleet.get("path") or [])
    kept = []
    for track in tracks[: len(robots)]:
        points = len(track.get("path") or []) if isinstance(track, dict) else 0
        if total + points <= MAX_PATH_POINTS:
            kept.append(track)
            total += points
    fleet["tracks"] = kept


def _modes_count(fleet):
    modes = fleet.get("modes", "extended")
    if isinstance(modes, dict) and isinstance(modes.get("modes"), list):
        return len(modes["modes"])
    return PRESET_MODES.get(modes, 6)


def _kept_points(fleet, path):
    """How many points of a path stay references (outside every grown obstacle)."""
    grown = _grown_m(fleet)
    obstacles = [o for o in fleet.get("obstacles") or [] if isinstance(o, dict)]
    return sum(
        1
        for p in path
        if isinstance(p, dict) and not any(_inside(p, o, grown) for o in obstacles)
    )


def _path_of_each_robot(fleet):
    paths = {}
    for track in fleet.get("tracks") or []:
        if isinstance(track, dict):
            for rid in track.get("robots") or []:
                paths[rid] = track.get("path") or []
    return [paths.get(r.get("id"), fleet.get("path") or []) for r in fleet.get("robots") or []]


def _indices_within_paths(holder, fleet):
    """ref_indices: one per robot, each below its path's kept points."""
    indices = holder.get("ref_indices")
    if not isinstance(indices, list):
        return
    paths = _path_of_each_robot(fleet)
    indices = (indices + [0] * len(paths))[: len(paths)]
    holder["ref_indices"] = [
        min(k, max(_kept_points(fleet, path) - 1, 0)) if isinstance(k, int) else 0
        for k, path in zip(indices, paths)
    ]


def _sequences_of_the_fleet(body, fleet):
    """last_trajectory: one sequence per robot, each mode an index into the fleet's modes."""
    sequences = body.get("last_trajectory")
    if not isinstance(sequences, list):
        return
    robots, modes = len(fleet.get("robots") or []), _modes_count(fleet)
    sequences = (sequences + [[] for _ in range(robots)])[:robots]
    body["last_trajectory"] = [
        [k % modes for k in s if isinstance(k, int)] if isinstance(s, list) else [] for s in sequences
    ]


def _top_speed(fleet):
    """The fastest forward speed of the fleet's modes (m/s)."""
    v = _number(_part(fleet, "robot").get("wheel_speed_max_mps"), ROBOT_DEFAULTS["wheel_speed_max_mps"])
    modes = fleet.get("modes", "extended")
    if modes == "paper":
        return 0.95 * v
    if isinstance(modes, dict):
        wheels = [m.get("wheels") for m in modes.get("modes") or [] if isinstance(m, dict)]
        return max(
            [abs(_number(w.get("right_mps"), 0) + _number(w.get("left_mps"), 0)) / 2 for w in wheels if isinstance(w, dict)],
            default=0.0,
        )
    return v


def _blocks_within(controller, horizon, modes):
    """move_blocks: lengths adding up to the horizon, at most 4096 sequences per robot."""
    blocks = controller.get("move_blocks")
    if not isinstance(blocks, list) or not blocks:
        return
    kept, total = [], 0
    for b in blocks:
        if isinstance(b, int) and total + b < horizon:
            kept.append(b)
            total += b
    kept.append(horizon - total)
    while len(kept) > 1 and modes ** len(kept) > MAX_SEQUENCES:
        kept[-2:] = [kept[-2] + kept[-1]]
    controller["move_blocks"] = kept


def _proximity_covering(controller, fleet):
    """r_prx at least what two robots can close within the horizon plus the widest obstacle."""
    r = _number(_part(fleet, "robot").get("radius_m"), ROBOT_DEFAULTS["radius_m"])
    period = _number(fleet.get("sample_time_s"), 0.033)
    v = _top_speed(fleet)
    horizon = _number(controller.get("horizon"), 5)
    n_pol = _number(controller.get("n_pol"), 8)
    margin = 0.0 if controller.get("kind") == "pol" else controller.get("margin_m")
    margin = _number(margin, period * v)
    widest = max([r] + [_number(o.get("radius_m"), 0) for o in fleet.get("obstacles") or [] if isinstance(o, dict)])
    if margin > 1e6:
        # a margin past any arena would ask for a radius past any number
        controller["margin_m"] = margin = 0.0
    needed = (r + widest + margin) / math.cos(math.pi / max(n_pol, 3)) + 3.0 * horizon * period * v
    if _number(controller.get("proximity_radius_m"), 0.5) < needed:
        controller["proximity_radius_m"] = needed * (1 + 1e-9) + 1e-12
    return controller


def _controller_fits_the_scene(fleet):
    controller = fleet.get("controller")
    if controller is None:
        # the default controller (milp) has to cover the scene too
        covered = _proximity_covering({"kind": "milp"}, fleet)
        if covered.get("proximity_radius_m", 0.5) > 0.5:
            fleet["controller"] = covered
        return
    if not isinstance(controller, dict):
        return
    kind = controller.get("kind")
    formulation = controller.get("formulation")
    linearised = isinstance(formulation, dict) and formulation.get("kind") == "linearised"
    # the enumerated search (dvz, and milp unless linearised) holds at most 4096 sequences
    modes = 1 if linearised else _modes_count(fleet)
    _blocks_within(controller, _number(controller.get("horizon"), 5), modes)
    if kind in MILP_KINDS:
        _proximity_covering(controller, fleet)


def _square_at(polygon):
    """The counter-clockwise square of POLYGON_SIDE_M about the polygon's first vertex."""
    vertices = polygon.get("vertices") if isinstance(polygon, dict) else None
    first = vertices[0] if isinstance(vertices, list) and vertices and isinstance(vertices[0], dict) else {}
    h = POLYGON_SIDE_M / 2
    x = max(-1e6 + h, min(1e6 - h, _number(first.get("x_m"), 0.0)))
    y = max(-1e6 + h, min(1e6 - h, _number(first.get("y_m"), 0.0)))
    return {"vertices": [
        {"x_m": x - h, "y_m": y - h}, {"x_m": x + h, "y_m": y - h},
        {"x_m": x + h, "y_m": y + h}, {"x_m": x - h, "y_m": y + h},
    ]}


def _convex_polygons(holder, clear_of=(), grown_m=0.0):
    """Every polygon a small square (convex, counter-clockwise, as the document asks), none
    within `grown_m` (and its own size) of a point of `clear_of` (the paths' points)."""
    polygons = holder.get("polygons")
    if not isinstance(polygons, list):
        return
    kept = []
    for polygon in polygons:
        square = _square_at(polygon)
        corner = square["vertices"][0]
        cx, cy = corner["x_m"] + POLYGON_SIDE_M / 2, corner["y_m"] + POLYGON_SIDE_M / 2
        near = any(
            math.hypot(_number(p.get("x_m"), 0.0) - cx, _number(p.get("y_m"), 0.0) - cy) <= grown_m + POLYGON_SIDE_M
            for p in clear_of
            if isinstance(p, dict)
        )
        if not near:
            kept.append(square)
    holder["polygons"] = kept


def _fleet_points(fleet):
    paths = [fleet.get("path")] + [t.get("path") for t in fleet.get("tracks") or [] if isinstance(t, dict)]
    return [p for path in paths if isinstance(path, list) for p in path]


def _agents_within_speed(body):
    """Every agent's speed (the length of its velocity) at most 5 m/s."""
    for agent in body.get("agents") or []:
        if not isinstance(agent, dict):
            continue
        vx, vy = _number(agent.get("vx_mps"), 0.0), _number(agent.get("vy_mps"), 0.0)
        speed = math.hypot(vx, vy)
        if speed > MAX_AGENT_SPEED_MPS:
            scale = 0.99 * MAX_AGENT_SPEED_MPS / speed
            agent["vx_mps"], agent["vy_mps"] = vx * scale, vy * scale


def _obstacles_the_fleet_fits(body, radius_m):
    """New circles no wider than the fleet's robot: its proximity radius covered the widest of
    its robot and its obstacles at creation, so the controller still fits the scene."""
    for o in body.get("obstacles") or []:
        if isinstance(o, dict) and _number(o.get("radius_m"), 0.0) > radius_m:
            o["radius_m"] = radius_m


def _positive(case):
    return case.meta is not None and case.meta.generation.mode == GenerationMode.POSITIVE


def _operation_id(context):
    return context.operation.definition.raw.get("operationId") if context.operation else None


@schemathesis.hook
def map_case(context, case):
    if not _positive(case):
        return case
    if isinstance(case.body, dict) and _operation_id(context) in ("stepFleet", "solve"):
        _agents_within_speed(case.body)
    if isinstance(case.body, dict) and _operation_id(context) == "putObstacles":
        _convex_polygons(case.body)
    fleet_of = FLEET_BODIES.get(_operation_id(context))
    if fleet_of is None or not isinstance(case.body, dict):
        return case
    fleet = fleet_of(case.body)
    if not isinstance(fleet, dict):
        return case
    if isinstance(fleet.get("arena"), dict):
        _order_arena(fleet["arena"])
    ids = _unique_ids(fleet["robots"]) if isinstance(fleet.get("robots"), list) else set()
    _tracks_within_bounds(fleet)
    _tracks_name_fleet_robots(fleet, ids)
    _modes_within_the_robot(fleet)
    _paths_clear_somewhere(fleet)
    _convex_polygons(fleet, _fleet_points(fleet), _grown_m(fleet))
    _controller_fits_the_scene(fleet)
    _indices_within_paths(fleet, fleet)
    if fleet is not case.body:
        _indices_within_paths(case.body, fleet)
        _sequences_of_the_fleet(case.body, fleet)
    return case


# the robot ids and robot radius of every fleet created, by fleet id: a step names the robots
# of its fleet, new obstacles fit its controller
CREATED = {}


@schemathesis.hook
def after_call(context, case, response):
    if _operation_id(context) == "createFleet" and response.status_code == 201:
        robots = case.body.get("robots") if isinstance(case.body, dict) else None
        radius = _number(_part(case.body, "robot").get("radius_m"), ROBOT_DEFAULTS["radius_m"])
        CREATED[response.json()["id"]] = ([r["id"] for r in robots or []], radius)


@schemathesis.hook
def before_call(context, case, kwargs):
    """A positive step of a fleet created here carries every robot of that fleet once; its
    new obstacles fit the fleet's controller."""
    if not _positive(case) or not isinstance(case.body, dict):
        return
    created = CREATED.get((case.path_parameters or {}).get("id"))
    if _operation_id(context) == "putObstacles" and created is not None:
        _obstacles_the_fleet_fits(case.body, created[1])
    if _operation_id(context) != "stepFleet" or created is None:
        return
    ids = created[0]
    if not isinstance(case.body.get("robots"), list):
        return
    generated = [r for r in case.body["robots"] if isinstance(r, dict)]
    pose = {"x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0}
    case.body["robots"] = [
        dict(generated[k] if k < len(generated) else pose, id=rid) for k, rid in enumerate(ids)
    ]
