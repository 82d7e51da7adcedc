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

# the homing (HOME_*, wrap, homing_command, home): the smpc binary puts the block of
# examples/robotarium_client.py that it marks here, so that it is written once
# <homing>

KEYS_21 = ("robots_too_close", "robots_outside_boundaries", "exceeded_actuator_limits")
KEYS_SNAPSHOT = ("collision", "boundary", "actuator")


def send(obj):
    protocol.write(json.dumps(obj) + "\n")
    protocol.flush()


def poses(r):
    return {"poses": r.get_poses().T.tolist()}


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
