#!/usr/bin/env python3
"""Drive the Robotarium Python simulator (version 2.1.0, or the 2019 snapshot on PyPI) from
`smpc serve`.

Every sample: get_poses() -> POST /v1/fleets/{id}/step -> set_velocities(v, omega) -> step().
At the end it prints every count the simulator keeps (2.1.0: robots_too_close,
robots_outside_boundaries, exceeded_actuator_limits; the snapshot: collision, boundary,
actuator) and the obstacle clearances it measured, and exits 1 when any of them is not 0.
When the fleet's replica is lost it creates the fleet again (see `Fleet`). Headless: no
figure, sim_in_real_time=False.

    python3 examples/robotarium_client.py --server http://127.0.0.1:8080 \
        --scenario ellipse.json --duration-s 200

`scripts/robotarium.sh` sets up the venv, starts the server and runs this.
"""

import argparse
import http.client
import json
import math
import os
import sys
import time
import urllib.parse

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import rps.robotarium as robotarium  # noqa: E402


# the error counts of simulator 2.1.0 and of the 2019 snapshot
ERROR_KEYS = ("robots_too_close", "robots_outside_boundaries", "exceeded_actuator_limits",
              "collision", "boundary", "actuator")


# >>> homing
# The simulator 2.1.0's initialisation leaves each robot within 0.05 m and 0.2 rad of its
# start (the 2019 snapshot puts it there); the rest of the way is driven here, to within
# these (m, rad), slowly, in at most HOME_STEPS steps (docs/decisions.md, "Homing"). This
# script is submitted alone, so the homing is written here; the plant bridge
# (scripts/robotarium_plant.py) runs this same block, which the smpc binary puts into it.
HOME_POSITION_M = 0.002
HOME_ROTATION_RAD = 0.01
HOME_STEPS = 900
HOME_SPEED_MPS = 0.05
HOME_TURN_RAD_S = 1.0


def wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def homing_command(x, goal, approaching):
    """v, omega (2 x n) that take poses `x` towards `goal`: a robot still `approaching` drives
    to its point (backwards when the point is behind it), then turns to its heading; a robot
    that drifts 2 HOME_POSITION_M off its point approaches again. Updates `approaching`."""
    d = goal[:2] - x[:2]
    dist = np.hypot(d[0], d[1])
    approaching |= dist > 2 * HOME_POSITION_M
    approaching &= dist > HOME_POSITION_M
    bearing = wrap(np.arctan2(d[1], d[0]) - x[2])
    backwards = np.abs(bearing) > np.pi / 2
    bearing = np.where(backwards, wrap(bearing - np.pi), bearing)
    v = np.where(backwards, -1.0, 1.0) * np.minimum(2.0 * dist * np.cos(bearing), HOME_SPEED_MPS)
    omega = np.where(approaching, 2.0 * bearing, 2.0 * wrap(goal[2] - x[2]))
    v = np.where(approaching, v, 0.0)
    return np.vstack([v, np.clip(omega, -HOME_TURN_RAD_S, HOME_TURN_RAD_S)])


def home(r, initial):
    """Drives the robots from where the simulator's initialisation left them to `initial`;
    returns the last poses read."""
    n = initial.shape[1]
    approaching = np.ones(n, dtype=bool)
    x = r.get_poses()
    for _ in range(HOME_STEPS):
        dist = np.hypot(*(initial[:2] - x[:2]))
        if np.all(dist <= HOME_POSITION_M) and np.all(np.abs(wrap(initial[2] - x[2])) <= HOME_ROTATION_RAD):
            break
        r.set_velocities(np.arange(n), homing_command(x, initial, approaching))
        r.step()
        x = r.get_poses()
    return x
# <<< homing


def simulator_version():
    # 2.1.0 has debug() and the collision footprint constants; the snapshot has neither
    if hasattr(robotarium.Robotarium, "debug"):
        return "2.1.0"
    return "snapshot (2019)"


def request(conn, method, path, body=None):
    payload = json.dumps(body) if body is not None else ""
    conn.request(method, path, body=payload, headers={"Content-Type": "application/json"})
    resp = conn.getresponse()
    data = resp.read()
    try:
        return resp.status, (json.loads(data) if data else None)
    except ValueError:  # a balancer's own page
        return resp.status, None


class Fleet:
    """The fleet's session, created again (where it was: the reference indices of the last
    reply) when the replica that held it is lost: a lost connection, 404, or a balancer's
    502-504. Meanwhile every robot is told to stop."""

    def __init__(self, url, spec):
        self.url, self.spec = url, spec
        self.conn, self.id, self.ref_indices = None, None, None
        self.recreated = self.stopped = 0

    def connect(self):
        self.conn = http.client.HTTPConnection(self.url.hostname, self.url.port, timeout=0.25)

    def create(self, poses):
        spec = dict(self.spec, robots=poses)
        if self.ref_indices is not None:
            spec["ref_indices"] = self.ref_indices
        status, created = request(self.conn, "POST", "/v1/fleets", spec)
        if status != 201:
            raise ConnectionError(f"creating the fleet: {status} {created}")
        self.id = created["id"]

    def step(self, k, poses):
        """(status, reply), or (None, None) when no replica answers: stop."""
        for attempt in range(2):
            try:
                if self.conn is None:
                    self.connect()
                if self.id is None:
                    self.create(poses)
                    self.recreated += attempt > 0 or k > 0
                status, reply = request(self.conn, "POST", f"/v1/fleets/{self.id}/step",
                                        {"sample": k, "robots": poses})
                busy = status == 503 and isinstance(reply, dict) \
                    and reply.get("error", {}).get("code") == "saturated"
                if status in (404, 502, 503, 504) and not busy:
                    raise ConnectionError(f"{status}")
                if status == 200:
                    self.ref_indices = [c["ref_index"] for c in reply["robots"]]
                return status, reply
            except (OSError, ConnectionError, http.client.HTTPException):
                self.conn, self.id = None, None
        self.stopped += 1
        return None, None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", default="http://127.0.0.1:8080")
    ap.add_argument("--scenario", required=True, help="a scenario JSON from `smpc scenario`")
    ap.add_argument("--duration-s", type=float, default=200.0)
    ap.add_argument("--controller", default="milp")
    args = ap.parse_args()

    with open(args.scenario) as f:
        sc = json.load(f)
    n = len(sc["starts"])
    url = urllib.parse.urlparse(args.server)

    ids = [f"r{i}" for i in range(n)]
    spec = {
        "robot": sc["robot"],
        "modes": sc["modes"],
        "sample_time_s": sc["sample_time_s"],
        "arena": sc["arena"],
        "obstacles": sc["obstacles"],
        "path": sc["path_points"],
        "reference": sc["reference"],
        "controller": {"kind": args.controller},
        "robots": [
            {"id": ids[i], "x_m": p["x_m"], "y_m": p["y_m"], "theta_rad": p["theta_rad"]}
            for i, p in enumerate(sc["starts"])
        ],
    }
    fleet = Fleet(url, spec)
    try:
        fleet.connect()
        fleet.create(spec["robots"])
    except (OSError, ConnectionError, http.client.HTTPException) as e:
        print(f"creating the fleet failed: {e}", file=sys.stderr)
        return 2

    initial = np.array([[p["x_m"] for p in sc["starts"]],
                        [p["y_m"] for p in sc["starts"]],
                        [p["theta_rad"] for p in sc["starts"]]])
    # the simulator draws its way to the starts and its noise from numpy's generator: seeded
    # with the scenario's seed, a run repeats (some unseeded draws never reach the starts)
    np.random.seed(int(sc.get("seed", 0)) % 2**32)
    r = robotarium.Robotarium(number_of_robots=n, show_figure=False,
                              initial_conditions=initial, sim_in_real_time=False)
    x = home(r, initial)
    samples = int(round(args.duration_s / sc["sample_time_s"]))
    radius = sc["robot"]["radius_m"]
    min_obstacle = math.inf
    obstacle_contacts = 0
    round_trips = []
    cost = 0.0
    refused = missed = answered = 0
    t_start = time.time()
    for k in range(samples):
        if k > 0:
            x = r.get_poses()
        for i in range(n):
            for o in sc["obstacles"]:
                c = math.hypot(x[0, i] - o["x_m"], x[1, i] - o["y_m"]) - radius - o["radius_m"]
                min_obstacle = min(min_obstacle, c)
                obstacle_contacts += c < 0
        poses = [
            {"id": ids[i], "x_m": float(x[0, i]), "y_m": float(x[1, i]), "theta_rad": float(x[2, i])}
            for i in range(n)]
        t0 = time.perf_counter()
        status, reply = fleet.step(k, poses)
        round_trips.append(time.perf_counter() - t0)
        if status is None:
            # no replica answers: the safe command is stop, and the fleet is made again later
            v = np.zeros((2, n))
        elif status == 503:
            # the service is busy: the safe command is stop
            refused += 1
            v = np.zeros((2, n))
        elif status != 200:
            print(f"sample {k}: {status} {reply}", file=sys.stderr)
            return 2
        else:
            missed += bool(reply["deadline_missed"])
            v = np.array([[c["v_mps"] for c in reply["robots"]], [c["omega_radps"] for c in reply["robots"]]])
            cost += sum(math.hypot(x[0, i] - c["reference"]["x_m"], x[1, i] - c["reference"]["y_m"])
                        for i, c in enumerate(reply["robots"]))
            answered += 1
        r.set_velocities(np.arange(n), v)
        r.step()
        if k % 600 == 0:
            print(f"t = {k * sc['sample_time_s']:6.1f} s  J_k = {cost / max(answered, 1):.3f} (mean so far)", flush=True)
    if fleet.conn is not None and fleet.id is not None:
        request(fleet.conn, "DELETE", f"/v1/fleets/{fleet.id}")
    # simulator 2.1.0 reports with debug(); the 2019 snapshot with call_at_scripts_end()
    report = getattr(r, "debug", None) or getattr(r, "call_at_scripts_end")
    report()
    counts = {k: v for k, v in r._errors.items() if not k.endswith("_string")}
    # every count both versions know, 0 when not reported
    errors = {k: int(counts.get(k, 0)) for k in ERROR_KEYS}
    errors.update({k: int(v) for k, v in counts.items() if k not in errors})
    rt = sorted(round_trips)
    summary = {
        "samples": samples,
        "mean_cost": cost / max(answered, 1),
        "refused_503": refused,
        "fleet_created_again": fleet.recreated,
        "stopped_no_replica": fleet.stopped,
        "deadline_missed": missed,
        "simulator": simulator_version(),
        "simulator_errors": errors,
        "obstacle_contact_samples": obstacle_contacts,
        "min_obstacle_clearance_m": min_obstacle,
        "round_trip_p50_ms": 1e3 * rt[len(rt) // 2] if rt else 0.0,
        "round_trip_p99_ms": 1e3 * rt[min(len(rt) - 1, int(0.99 * len(rt)))] if rt else 0.0,
        "wall_s": time.time() - t_start,
    }
    print(json.dumps(summary))
    # any error the simulator counts (2.1.0: pairs too close, robots outside, wheels over
    # their limit; the snapshot: collision, boundary, actuator), and any obstacle contact
    bad = sum(errors.values()) + obstacle_contacts
    if bad:
        print(f"errors: {errors}, obstacle contact samples {obstacle_contacts}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
