"""The Robotarium Python simulator (2.1.0, or the 2019 snapshot) as the plant of `smpc`'s
closed loop (`smpc compare --plant robotarium`): JSON lines on stdin and stdout.

    in:  {"initial": [[x...], [y...], [theta...]], "seed": n}   out: {"poses": [[x, y, theta], ...]}
    in:  {"v": [...], "omega": [...]}                out: {"poses": [...]}   (one step)
    in:  {"end": true}                               out: {"simulator": ..., "errors": {...}}

get_poses() and step() alternate as the simulator asks. Whatever the simulator prints goes
to stderr, so stdout carries the protocol only. Headless, not in real time."""
import json
import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
protocol = os.fdopen(os.dup(1), "w")
sys.stdout = sys.stderr

import numpy as np  # noqa: E402
import rps.robotarium as robotarium  # noqa: E402

# The simulator 2.1.0's initialisation leaves each robot within 0.05 m and 0.2 rad of its
# start (the 2019 snapshot puts it there); the bridge drives the rest of the way, to within
# these (m, rad), slowly, in at most HOME_STEPS steps (docs/decisions.md, "Homing").
HOME_POSITION_M = 0.002
HOME_ROTATION_RAD = 0.01
HOME_STEPS = 900
HOME_SPEED_MPS = 0.05
HOME_TURN_RAD_S = 1.0


KEYS_21 = ("robots_too_close", "robots_outside_boundaries", "exceeded_actuator_limits")
KEYS_SNAPSHOT = ("collision", "boundary", "actuator")


def send(obj):
    protocol.write(json.dumps(obj) + "\n")
    protocol.flush()


def poses(r):
    return {"poses": r.get_poses().T.tolist()}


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


def main():
    init = json.loads(sys.stdin.readline())
    initial = np.array(init["initial"], dtype=float)
    # the simulator draws its way to the starts and its noise from numpy's generator
    if init.get("seed") is not None:
        np.random.seed(int(init["seed"]) % 2**32)
    n = initial.shape[1]
    r = robotarium.Robotarium(number_of_robots=n, show_figure=False,
                              initial_conditions=initial, sim_in_real_time=False)
    send({"poses": home(r, initial).T.tolist()})
    for line in sys.stdin:
        msg = json.loads(line)
        if msg.get("end"):
            break
        r.set_velocities(np.arange(n), np.array([msg["v"], msg["omega"]], dtype=float))
        r.step()
        send(poses(r))
    # simulator 2.1.0 reports with debug(); the 2019 snapshot with call_at_scripts_end()
    report = getattr(r, "debug", None) or getattr(r, "call_at_scripts_end")
    report()
    version = "2.1.0" if hasattr(robotarium.Robotarium, "debug") else "snapshot (2019)"
    # every count the version keeps, 0 when it counted none
    keys = KEYS_21 if version == "2.1.0" else KEYS_SNAPSHOT
    counts = {k: 0 for k in keys}
    counts.update({k: int(v) for k, v in r._errors.items() if not k.endswith("_string")})
    send({"simulator": version, "errors": counts})


if __name__ == "__main__":
    main()
