"""Validates a real request and response of every operation of api/openapi.yaml with openapi-core.

Against a live `smpc serve` with an API key: each operation's success, built from the
document's own request examples, and its error answers (401 without the key, 404 for an
unknown fleet, 422 for a bad field, 415 for a wrong content type, 400 for malformed JSON).
Each response's status must be the one expected, be declared for its operation, and match its
schema. Exits non-zero on the first mismatch.
    python api/contract/responses.py --url http://127.0.0.1:PORT --key KEY --spec api/openapi.yaml
"""

import argparse
import copy
import sys

import requests
import yaml
from openapi_core import OpenAPI
from openapi_core.contrib.requests import RequestsOpenAPIRequest, RequestsOpenAPIResponse


def example(spec, path, method="post"):
    body = spec["paths"][path][method]["requestBody"]["content"]["application/json"]
    return copy.deepcopy(body["example"])


class Checker:
    def __init__(self, url, key, spec_path):
        self.url, self.key = url.rstrip("/"), key
        self.openapi = OpenAPI.from_file_path(spec_path)
        self.checked = 0

    def call(self, expected, method, path, body=None, key=True, data=None, content_type=None):
        headers = {"Authorization": f"Bearer {self.key}"} if key else {}
        if content_type:
            headers["Content-Type"] = content_type
        request = requests.Request(method, self.url + path, json=body, data=data, headers=headers)
        prepared = request.prepare()
        response = requests.Session().send(prepared, timeout=30)
        where = f"{method} {path} -> {response.status_code}"
        if response.status_code != expected:
            sys.exit(f"api contract: {where}, expected {expected}: {response.text[:300]}")
        if 200 <= expected < 300:
            # a request the server takes must be one the document describes
            self.openapi.validate_request(RequestsOpenAPIRequest(prepared))
        try:
            self.openapi.validate_response(
                RequestsOpenAPIRequest(prepared), RequestsOpenAPIResponse(response)
            )
        except Exception as error:  # openapi-core raises one class per kind of mismatch
            sys.exit(f"api contract: {where} does not match the document: {error!r}")
        self.checked += 1
        return response


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--url", required=True)
    parser.add_argument("--key", required=True)
    parser.add_argument("--spec", default="api/openapi.yaml")
    args = parser.parse_args()
    with open(args.spec) as f:
        spec = yaml.safe_load(f)
    c = Checker(args.url, args.key, args.spec)

    c.call(200, "GET", "/", key=False)
    c.call(200, "GET", "/healthz", key=False)
    c.call(200, "GET", "/metrics", key=False)

    fleet = example(spec, "/v1/fleets")
    c.call(401, "POST", "/v1/fleets", body=fleet, key=False)
    c.call(415, "POST", "/v1/fleets", data=b"{}", content_type="text/plain")
    c.call(400, "POST", "/v1/fleets", data=b"{\"robots\": [", content_type="application/json")
    bad = copy.deepcopy(fleet)
    bad["arena"] = {"x_min_m": 1.0, "x_max_m": -1.0, "y_min_m": -1.0, "y_max_m": 1.0}
    refused = c.call(422, "POST", "/v1/fleets", body=bad).json()
    if refused["error"]["field"] != "arena.x_max_m":
        sys.exit(f"api contract: the bad arena named {refused['error']['field']!r}")
    created = c.call(201, "POST", "/v1/fleets", body=fleet).json()

    fleet_path = f"/v1/fleets/{created['id']}"
    c.call(200, "GET", fleet_path)
    c.call(401, "GET", fleet_path, key=False)
    c.call(404, "GET", "/v1/fleets/no-such-fleet")

    step = example(spec, "/v1/fleets/{id}/step")
    c.call(200, "POST", fleet_path + "/step", body=step)
    wrong = copy.deepcopy(step)
    wrong["robots"] = wrong["robots"][:1]
    c.call(422, "POST", fleet_path + "/step", body=wrong)
    c.call(404, "POST", "/v1/fleets/no-such-fleet/step", body=step)
    fast = copy.deepcopy(step)
    fast["agents"][0].update(vx_mps=4.0, vy_mps=4.0)
    refused = c.call(422, "POST", fleet_path + "/step", body=fast).json()
    if refused["error"]["field"] != "agents[0].vx_mps":
        sys.exit(f"api contract: the agent at 5.7 m/s named {refused['error']['field']!r}")

    obstacles = example(spec, "/v1/fleets/{id}/obstacles", "put")
    c.call(204, "PUT", fleet_path + "/obstacles", body=obstacles)
    c.call(404, "PUT", "/v1/fleets/no-such-fleet/obstacles", body=obstacles)
    clockwise = copy.deepcopy(obstacles)
    clockwise["polygons"][0]["vertices"].reverse()
    refused = c.call(422, "PUT", fleet_path + "/obstacles", body=clockwise).json()
    if refused["error"]["field"] != "polygons[0].vertices[1]":
        sys.exit(f"api contract: the clockwise polygon named {refused['error']['field']!r}")

    solve = example(spec, "/v1/solve")
    first = c.call(200, "POST", "/v1/solve", body=solve).json()
    # the next call hands back what the first returned
    solve.update(sample=1, ref_indices=first["ref_indices"], last_trajectory=first["last_trajectory"])
    c.call(200, "POST", "/v1/solve", body=solve)
    solve["ref_indices"] = [10**6 for _ in solve["ref_indices"]]
    c.call(422, "POST", "/v1/solve", body=solve)

    # the server of the contract ends a live stream after 1 s
    c.call(200, "GET", "/v1/live")
    c.call(401, "GET", "/v1/live", key=False)

    c.call(204, "DELETE", fleet_path)
    c.call(404, "DELETE", fleet_path)
    print(f"api contract: {c.checked} responses of 10 operations match api/openapi.yaml (openapi-core)")


if __name__ == "__main__":
    main()
