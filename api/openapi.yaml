openapi: 3.1.0
info:
  title: smpc optimiser service
  version: 0.1.0
  description: >
    Switching MPC for a fleet of differential-drive robots. Create a fleet session, then at
    every sample post the measured poses and apply the modes that come back; or solve
    statelessly with everything in the body. Errors are JSON bodies naming the field. A server
    started with API keys needs `Authorization: Bearer KEY` on every /v1 route, and a session
    answers only to the key that created it (404 for any other). JSON routes need
    `Content-Type: application/json` (415 otherwise).
security:
  - bearer: []
paths:
  /:
    get:
      summary: The live page.
      description: >
        A page that asks for an API key and draws that key's fleets live (robots, references,
        planned horizons, obstacles, walls, moving agents, each fleet's status and call times)
        from `GET /v1/live`. It holds no data of its own.
      security: []
      responses:
        "200":
          description: The page.
          content:
            text/html: {schema: {type: string}}
  /healthz:
    get:
      summary: Liveness.
      security: []
      responses:
        "200":
          description: Up.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
  /metrics:
    get:
      security: []
      summary: Prometheus text metrics (requests by route and code, latency histogram, solve statuses, live sessions).
      responses:
        "200":
          description: Metrics.
          content:
            text/plain: {schema: {type: string}}
  /v1/fleets:
    post:
      operationId: createFleet
      summary: Create a fleet session.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/FleetSpec"}
            example:
              robots:
                - {id: r0, x_m: -1.0, y_m: -0.5, theta_rad: 0.0}
                - {id: r1, x_m: 1.0, y_m: 0.5, theta_rad: 3.14}
              path:
                - {x_m: -1.2, y_m: -0.7}
                - {x_m: 1.2, y_m: -0.7}
                - {x_m: 1.2, y_m: 0.7}
                - {x_m: -1.2, y_m: 0.7}
              obstacles:
                - {x_m: 0.0, y_m: 0.0, radius_m: 0.1}
              controller: {kind: milp}
      responses:
        "201":
          description: Created; the id and the effective settings.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/FleetCreated"}
          links:
            GetFleet:
              operationId: getFleet
              parameters: {id: "$response.body#/id"}
            StepFleet:
              operationId: stepFleet
              parameters: {id: "$response.body#/id"}
            DeleteFleet:
              operationId: deleteFleet
              parameters: {id: "$response.body#/id"}
            PutObstacles:
              operationId: putObstacles
              parameters: {id: "$response.body#/id"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "408": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "429": {$ref: "#/components/responses/Saturated"}
        "500": {$ref: "#/components/responses/Error"}
  /v1/fleets/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      operationId: getFleet
      summary: A session's state.
      responses:
        "200":
          description: The session.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/FleetStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Error"}
    delete:
      operationId: deleteFleet
      summary: End a session.
      responses:
        "204": {description: Deleted.}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/fleets/{id}/step:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    post:
      operationId: stepFleet
      summary: One sample; measured poses in, one command per robot out.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/StepRequest"}
            example:
              sample: 0
              robots:
                - {id: r0, x_m: -1.0, y_m: -0.5, theta_rad: 0.0}
                - {id: r1, x_m: 1.0, y_m: 0.5, theta_rad: 3.14}
              agents:
                - {id: person-7, x_m: 0.0, y_m: -0.5, vx_mps: -0.2, vy_mps: 0.0, radius_m: 0.1}
      responses:
        "200":
          description: Commands and the solve report.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StepResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Error"}
        "408": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Saturated"}
  /v1/fleets/{id}/obstacles:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    put:
      operationId: putObstacles
      summary: Replace the fleet's static obstacles while it runs (waits for a step in flight); the next step plans round the new ones.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/ObstaclesSpec"}
            example:
              obstacles:
                - {x_m: 0.0, y_m: 0.0, radius_m: 0.1}
              polygons:
                - vertices:
                    - {x_m: 0.5, y_m: -0.3}
                    - {x_m: 0.54, y_m: -0.3}
                    - {x_m: 0.54, y_m: 0.3}
                    - {x_m: 0.5, y_m: 0.3}
      responses:
        "204": {description: Replaced.}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Error"}
        "408": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
  /v1/live:
    get:
      operationId: watchLive
      summary: The caller's fleets live, as server-sent events.
      description: >
        A stream of server-sent events about the fleets of the caller's key only (all fleets on
        a server without keys), as each of them is stepped, opened by the comment line
        `: smpc live`: `event: scene` (data: a LiveScene,
        sent before a fleet's first frame and again when its obstacles are replaced), `event:
        frame` (data: a LiveFrame, one per step, all-stop replies included) and `event: gone`
        (data: `{"fleet": id}`, the fleet deleted). A viewer that falls behind skips ahead.
        The stream ends after the server's `live_stream_max_s` (600 s unless set); at most
        `max_live_streams` are open in all and `max_live_streams_per_key` per key (429
        beyond).
      responses:
        "200":
          description: The event stream.
          content:
            text/event-stream: {schema: {description: "Server-sent events (text), as described above."}}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "429": {$ref: "#/components/responses/Saturated"}
        "500": {$ref: "#/components/responses/Error"}
  /v1/solve:
    post:
      operationId: solve
      summary: Stateless solve; reference indices and the last trajectory are handed back for the next call.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/SolveRequest"}
            example:
              sample: 0
              fleet:
                  robots:
                    - {id: r0, x_m: -1.0, y_m: -0.5, theta_rad: 0.0}
                    - {id: r1, x_m: 1.0, y_m: 0.5, theta_rad: 3.14}
                  path:
                    - {x_m: -1.2, y_m: -0.7}
                    - {x_m: 1.2, y_m: -0.7}
                    - {x_m: 1.2, y_m: 0.7}
                    - {x_m: -1.2, y_m: 0.7}
                  obstacles:
                    - {x_m: 0.0, y_m: 0.0, radius_m: 0.1}
                  controller: {kind: milp}
      responses:
        "200":
          description: Commands, report, state for the next call.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SolveResponse"}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "408": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "500": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Saturated"}
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer, description: "One of the keys in the server's --api-key-file."}
  responses:
    Unauthorized:
      description: No valid `Authorization` Bearer key (only on a server with API keys).
      headers:
        WWW-Authenticate: {schema: {type: string}}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Error:
      description: The request cannot be used; the body names the field and the problem.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Saturated:
      description: Every solver slot is busy (503), or the live-session or live-stream limit is reached (429); retry after the Retry-After header's seconds.
      headers:
        Retry-After: {schema: {type: integer}}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
  schemas:
    Error:
      type: object
      additionalProperties: false
      required: [error]
      properties:
        error:
          type: object
          additionalProperties: false
          required: [code, problem]
          properties:
            code: {type: string, enum: [malformed_json, invalid_field, body_too_large, not_found, saturated, unauthorized, unsupported_media_type, too_many_sessions, too_many_streams, body_timeout, internal]}
            field: {type: [string, "null"]}
            problem: {type: string}
    LiveScene:
      type: object
      additionalProperties: false
      description: "The data of a `scene` event of `GET /v1/live`: what stays put between steps."
      required: [fleet, version, arena, robot_radius_m, obstacles, polygons, paths]
      properties:
        fleet: {type: string, description: "The fleet's id."}
        version: {type: integer, minimum: 0, description: "Raised when the fleet's obstacles are replaced."}
        arena: {$ref: "#/components/schemas/Arena"}
        robot_radius_m: {type: number}
        obstacles: {type: array, items: {$ref: "#/components/schemas/Circle"}}
        polygons: {type: array, items: {$ref: "#/components/schemas/Polygon"}}
        paths: {type: array, items: {type: array, items: {$ref: "#/components/schemas/Point"}}, description: "Every reference path's kept points, the main path first."}
    LiveFrame:
      type: object
      additionalProperties: false
      description: "The data of a `frame` event of `GET /v1/live`: one step of a fleet."
      required: [fleet, sample, t_s, status, solved, deadline_missed, busy, call_ms, cost_m, robots, agents]
      properties:
        fleet: {type: string}
        sample: {type: integer, minimum: 0}
        t_s: {type: number, description: "sample x T (s)."}
        status: {type: string, description: "How the call ended, as in SolveReport.status."}
        solved: {type: boolean, description: "A plan of the controller's own, on time (not a fallback or a stop)."}
        deadline_missed: {type: boolean}
        busy: {type: boolean}
        call_ms: {type: number, description: "The controller's time for the call (ms)."}
        cost_m: {type: number, description: "J_k: the sum of the robots' distances to their references (m)."}
        robots: {type: array, items: {$ref: "#/components/schemas/LiveRobot"}}
        agents: {type: array, items: {$ref: "#/components/schemas/MovingAgent"}}
    LiveRobot:
      type: object
      additionalProperties: false
      required: [id, x_m, y_m, theta_rad, mode, reference, horizon]
      properties:
        id: {type: string}
        x_m: {type: number, description: "As measured in the step's request."}
        y_m: {type: number}
        theta_rad: {type: number}
        mode: {type: string, description: "The mode applied now."}
        reference: {$ref: "#/components/schemas/Point"}
        horizon: {type: array, items: {$ref: "#/components/schemas/Point"}, description: "The positions the plan predicts."}
    Health:
      type: object
      additionalProperties: false
      required: [status, sessions]
      properties:
        status: {type: string}
        sessions: {type: integer}
    Point:
      type: object
      additionalProperties: false
      required: [x_m, y_m]
      properties:
        x_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_m: {type: number, minimum: -1000000, maximum: 1000000}
    Pose:
      type: object
      additionalProperties: false
      required: [x_m, y_m, theta_rad]
      properties:
        x_m: {type: number}
        y_m: {type: number}
        theta_rad: {type: number}
    Circle:
      type: object
      additionalProperties: false
      required: [x_m, y_m, radius_m]
      properties:
        x_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_m: {type: number, minimum: -1000000, maximum: 1000000}
        radius_m: {type: number, exclusiveMinimum: 0, maximum: 1000000}
    Polygon:
      type: object
      description: "A convex polygonal obstacle (a wall is a thin rectangle): its vertices counter-clockwise, no vertex repeated, no three in a line (422 naming polygons[j].vertices[k] at the first vertex where the sides do not turn left)."
      additionalProperties: false
      required: [vertices]
      properties:
        vertices: {type: array, minItems: 3, maxItems: 64, items: {$ref: "#/components/schemas/Point"}}
    MovingAgent:
      type: object
      description: "A person, cart or other fleet's robot as measured this sample: not controlled, predicted at constant velocity, its disc grown by the fleet's agent_growth_mps per second of look-ahead (in the enumerated formulation's prices by settings.agent_price_growth_mps). Its speed (the length of the velocity) at most 5 m/s (422 naming agents[k].vx_mps otherwise)."
      additionalProperties: false
      required: [x_m, y_m, vx_mps, vy_mps, radius_m]
      properties:
        id: {type: string, maxLength: 64, default: "", description: "The caller's name for it, at most 64 characters (Unicode code points, as maxLength counts them); it may differ from one step to the next."}
        x_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_m: {type: number, minimum: -1000000, maximum: 1000000}
        vx_mps: {type: number, minimum: -5, maximum: 5}
        vy_mps: {type: number, minimum: -5, maximum: 5}
        radius_m: {type: number, minimum: 0.001, maximum: 2}
    ObstaclesSpec:
      type: object
      description: "The fleet's static obstacles, replacing the ones it has (either list may be empty); checked as at creation, and the controller must still fit the scene (422 naming controller.proximity_radius_m otherwise). The reference paths keep the points they kept; the stall rule sees the new obstacles."
      additionalProperties: false
      properties:
        obstacles: {type: array, maxItems: 240, items: {$ref: "#/components/schemas/Circle"}}
        polygons: {type: array, maxItems: 64, items: {$ref: "#/components/schemas/Polygon"}}
    RobotPose:
      type: object
      additionalProperties: false
      required: [id, x_m, y_m, theta_rad]
      properties:
        id: {type: string, minLength: 1, maxLength: 64, pattern: "^[!-~]+$", description: "Printable ASCII, no spaces (the server's --max-id-chars, default 64)."}
        x_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_m: {type: number, minimum: -1000000, maximum: 1000000}
        theta_rad: {type: number, minimum: -1000000, maximum: 1000000}
    RobotParams:
      type: object
      additionalProperties: false
      properties:
        radius_m: {type: number, minimum: 0.001, maximum: 10, default: 0.055}
        inter_wheel_m: {type: number, minimum: 0.001, maximum: 10, default: 0.105}
        wheel_speed_max_mps: {type: number, minimum: 0.001, maximum: 20, default: 0.2}
        wheel_radius_m: {type: number, minimum: 0.001, maximum: 10, default: 0.016}
        pair_footprint:
          type: object
          description: "The disc two robots keep apart when it is not the body: the Robotarium 2.1.0's is {offset_m: 0.025, radius_m: 0.0675}"
          required: [offset_m, radius_m]
          additionalProperties: false
          properties:
            offset_m: {type: number, minimum: -1000000, maximum: 1000000}
            radius_m: {type: number, minimum: 0.001, maximum: 10}
    Arena:
      type: object
      description: "The arena's box; x_max_m above x_min_m and y_max_m above y_min_m (422 naming arena.x_max_m or arena.y_max_m otherwise)."
      additionalProperties: false
      required: [x_min_m, x_max_m, y_min_m, y_max_m]
      properties:
        x_min_m: {type: number, minimum: -1000000, maximum: 1000000}
        x_max_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_min_m: {type: number, minimum: -1000000, maximum: 1000000}
        y_max_m: {type: number, minimum: -1000000, maximum: 1000000}
    ModeLibrary:
      type: object
      description: "Mode 0 is stop (both wheels 0); every wheel speed at most the robot's wheel_speed_max_mps in magnitude; each name once (422 naming modes.modes[k] otherwise)."
      additionalProperties: false
      required: [modes]
      properties:
        modes:
          type: array
          minItems: 2
          maxItems: 12
          items:
            type: object
            required: [name, wheels]
            additionalProperties: false
            properties:
              name: {type: string, minLength: 1, maxLength: 32, pattern: "^[!-~]+$", description: "Printable ASCII (the server's --max-mode-name-chars, default 32)."}
              wheels:
                type: object
                required: [right_mps, left_mps]
                additionalProperties: false
                properties:
                  right_mps: {type: number}
                  left_mps: {type: number}
    ReferenceSettings:
      type: object
      additionalProperties: false
      properties:
        epsilon_m: {type: number, exclusiveMinimum: 0, default: 0.1}
        inflation_m: {type: number, minimum: 0, default: 0}
        stall_samples: {type: integer, minimum: 0, maximum: 4294967295, default: 90}
        stall_progress_m: {type: number, minimum: 0, default: 0.005}
    ControllerSpec:
      description: "The controller and any of its settings (the rest take their defaults); each kind takes its own settings only (422 naming the key otherwise). pol: the paper's method as published (use modes `paper` for its two modes); milp: ours; fixed-facet: ours with the paper's one facet per robot pair; dvz: the paper's DVZ baseline; greedy: a one-step baseline."
      oneOf:
        - {$ref: "#/components/schemas/PolSpec"}
        - {$ref: "#/components/schemas/MilpSpec"}
        - {$ref: "#/components/schemas/DvzSpec"}
        - {$ref: "#/components/schemas/GreedySpec"}
      discriminator:
        propertyName: kind
        mapping:
          pol: "#/components/schemas/PolSpec"
          milp: "#/components/schemas/MilpSpec"
          fixed-facet: "#/components/schemas/MilpSpec"
          dvz: "#/components/schemas/DvzSpec"
          greedy: "#/components/schemas/GreedySpec"
    PolSpec:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind: {const: pol}
        horizon: {type: integer, minimum: 1, maximum: 30, default: 5}
        n_pol: {type: integer, minimum: 3, maximum: 64, default: 8}
        proximity_radius_m: {type: number, exclusiveMinimum: 0, default: 0.5, description: "r_prx of (15); must cover what two robots can close within the horizon plus the widest obstacle (422 otherwise)"}
        solver: {type: string, enum: [highs], default: highs, description: "HiGHS, the backend of the default build; a server built with the cargo features `microlp` or `cbc` takes those names too."}
        threads: {type: integer, minimum: 1, maximum: 1, default: 1, description: "HiGHS threads per solve: the service runs every solve on one (422 otherwise)."}
        group_threads: {type: integer, minimum: 0, maximum: 1, default: 0, description: "The service solves every call on one thread (422 for more)."}
        solver_log: {type: boolean, enum: [false], default: false, description: "Refused over HTTP (422): the solver's log would go to the server's console."}
        time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 0.03, default: 0.008, description: "At most the server's request deadline: 0.03 s, the default of `smpc serve --request-deadline-s`, the bound this document states; a server started with another deadline takes up to that (422 beyond)."}
        mip_rel_gap: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.02}
        stop_in_sequences: {type: boolean, default: false, description: "false: the paper's two modes, all-stop the fallback of Remark 3.1; true: stop a third mode"}
        cost_from_now: {type: boolean, default: true, description: "true: cost (16) over t = k .. k+N-1 as the paper sums it; false: over k+1 .. k+N"}
        exact_arcs: {type: boolean, default: false, description: "true: exact arcs; false: forward Euler (7)"}
    MilpSpec:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind: {type: string, enum: [milp, fixed-facet]}
        horizon: {type: integer, minimum: 1, maximum: 30, default: 5}
        n_pol: {type: integer, minimum: 3, maximum: 64, default: 8}
        proximity_radius_m: {type: number, exclusiveMinimum: 0, default: 0.5, description: "r_prx of (15); must cover what two robots can close within the horizon plus the widest obstacle (422 otherwise)"}
        margin_m: {type: [number, "null"], minimum: 0, description: "null: T v_max"}
        move_blocks: {type: array, items: {type: integer, minimum: 1}, description: "Block lengths adding up to the horizon (422 otherwise); empty: [1, 1, N - 2]"}
        terminal_distance_scale: {type: [number, "null"], minimum: 0, description: "null: 0.5 with the enumerated formulation, 0 with the linearised one"}
        terminal_heading_scale: {type: number, minimum: 0, default: 1}
        solver: {type: string, enum: [highs], default: highs, description: "HiGHS, the backend of the default build; a server built with the cargo features `microlp` or `cbc` takes those names too."}
        threads: {type: integer, minimum: 1, maximum: 1, default: 1, description: "HiGHS threads per solve: the service runs every solve on one (422 otherwise)."}
        group_threads: {type: integer, minimum: 0, maximum: 1, default: 0, description: "The service solves every call on one thread (422 for more)."}
        solver_log: {type: boolean, enum: [false], default: false, description: "Refused over HTTP (422): the solver's log would go to the server's console."}
        time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 0.03, default: 0.008, description: "At most the server's request deadline: 0.03 s, the default of `smpc serve --request-deadline-s`, the bound this document states; a server started with another deadline takes up to that (422 beyond)."}
        presolve: {type: boolean, default: false}
        mip_rel_gap: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.02}
        mip_start: {type: boolean, default: true}
        formulation: {$ref: "#/components/schemas/Formulation"}
        agent_lookahead_s: {type: number, minimum: 0, maximum: 10, default: 1.5, description: "How far along a moving agent's predicted path a robot keeps clear at every step (s)"}
        agent_cost_per_m: {type: number, minimum: 0, maximum: 10000, default: 10, description: "Cost per metre a robot falls short of an agent's path where standing still cannot keep it clear"}
        agent_escape_s: {type: number, minimum: 0, maximum: 10, default: 3, description: "How far ahead a robot at the end of a plan looks at its two ways on, standing there or driving straight on, against the moving agents (s; the enumerated formulation)"}
        agent_escape_cost_per_m: {type: number, minimum: 0, maximum: 10000, default: 1500, description: "Cost per metre by which the better of those two ways falls short of the agents (the enumerated formulation; 0: not priced)"}
        agent_price_growth_mps: {type: number, minimum: 0, maximum: 5, default: 0.02, description: "How fast a moving agent's disc grows per second of look-ahead in the enumerated formulation's prices (its path, the way round and the ways on; m/s); the steps a robot must keep clear grow by the scene's agent_growth_mps"}
        jam_after_s: {type: number, minimum: 0, maximum: 60, default: 1, description: "How long two robots must have stood within jam_radius_m of each other, away from their references, before the later one (in the fleet's order) backs away (s; 0: no jam rule). Kept by a fleet's controller between steps; POST /v1/solve hands back the plan only, so its calls do not see a jam."}
        jam_back_off_s: {type: number, minimum: 0, maximum: 60, default: 0.66, description: "How long a robot in a jam backs away for (s of moving; turning on the spot towards its back-off point adds up to half a turn)."}
        jam_radius_m: {type: number, minimum: 0, maximum: 5, default: 0.3, description: "How near two standing robots are a jam, and how far from where it stands the later one's back-off point lies (m)."}
    DvzSpec:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind: {const: dvz}
        horizon: {type: integer, minimum: 1, maximum: 30, default: 5}
        n_beam: {type: integer, minimum: 4, maximum: 360, default: 16}
        zone_radius_m: {type: number, exclusiveMinimum: 0, default: 0.05, description: "r_vz, the depth of the virtual zone beyond the body"}
        intrusion_weight: {type: number, minimum: 0, default: 1}
        terminal_heading_scale: {type: number, minimum: 0, default: 1}
        terminal_distance_scale: {type: number, minimum: 0, default: 0.5}
        move_blocks: {type: array, items: {type: integer, minimum: 1}, description: "Block lengths adding up to the horizon (422 otherwise); empty: [1, 1, N - 2]"}
        one_switch_sequences: {type: boolean, default: true}
        stop_in_sequences: {type: boolean, default: true}
        cost_from_now: {type: boolean, default: false}
        exact_arcs: {type: boolean, default: false}
        max_rounds: {type: integer, minimum: 1, maximum: 1000, default: 10}
        time_limit_s: {type: number, exclusiveMinimum: 0, maximum: 0.03, default: 0.008, description: "At most the server's request deadline: 0.03 s, the default of `smpc serve --request-deadline-s`, the bound this document states; a server started with another deadline takes up to that (422 beyond)."}
    GreedySpec:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind: {const: greedy}
        margin_m: {type: [number, "null"], minimum: 0, description: "null: T v_max"}
        heading_weight_m_per_rad: {type: number, minimum: 0, default: 0.02}
    Formulation:
      description: The MILP formulation and the settings only it reads (milp and fixed-facet).
      oneOf:
        - type: object
          required: [kind]
          additionalProperties: false
          properties:
            kind: {const: enumerated}
            candidates_per_robot: {type: integer, minimum: 1, maximum: 4096, default: 16}
            pair_rows: {type: string, enum: [conflicts, facets], default: conflicts}
            bound_shortcut: {type: boolean, default: true}
            exact_circles: {type: boolean, default: true}
            one_switch_sequences: {type: boolean, default: true}
            tie_break: {type: boolean, default: true, description: "Acting now beats waiting, stopping beats moving for nothing"}
            scan_nodes: {type: integer, minimum: 0, default: 0, description: "Candidates an exact branch-and-bound scan may try before HiGHS takes over from its best point (stopped by the call's deadline too); 0: HiGHS alone"}
            polish: {type: boolean, default: true, description: "After every solve, each robot in turn takes its cheapest candidate that clashes with no other robot's choice, until none improves"}
            stop_in_sequences: {type: boolean, default: true, description: "Stop is a mode the sequences may use; false: only sequences that never stop, all-stop the fallback (the paper's m = 2)"}
            cost_from_now: {type: boolean, default: false, description: "Cost (16) over t = k .. k+N-1 as the paper sums it; false: over the predicted p_{k+1} .. p_{k+N}"}
            exact_arcs: {type: boolean, default: false, description: "Predict every step by its exact arc instead of forward Euler (7)"}
        - type: object
          required: [kind]
          additionalProperties: false
          properties:
            kind: {const: linearised}
            n_cost: {type: integer, minimum: 3, maximum: 64, default: 16}
            relinearisations: {type: integer, minimum: 0, maximum: 10, default: 3}
            exact_products: {type: boolean, default: true, description: "The speed-heading product exactly (product columns, big-M rows)"}
            max_assignments: {type: integer, minimum: 0, maximum: 4096, default: 4096, description: "Search a model's assignments (exactly) before HiGHS when a robot has at most this many (modes^blocks); 0: HiGHS alone"}
            heading_deadband_steps: {type: number, minimum: 0, maximum: 10, default: 1.5, description: "A terminal heading within this many turning steps (the fastest mode's turn in one sample) of the way's bearing costs nothing; 0: exact"}
            tie_break: {type: boolean, default: true, description: "The enumerated formulation's tie-break on the mode binaries (act now rather than wait; stop rather than move for nothing)"}
    FleetSpec:
      type: object
      required: [path, robots]
      additionalProperties: false
      properties:
        robot: {$ref: "#/components/schemas/RobotParams"}
        modes:
          oneOf:
            - {type: string, enum: [paper, extended, agile]}
            - {$ref: "#/components/schemas/ModeLibrary"}
        sample_time_s: {type: number, minimum: 0.001, maximum: 10, default: 0.033}
        arena: {$ref: "#/components/schemas/Arena"}
        obstacles: {type: array, maxItems: 240, items: {$ref: "#/components/schemas/Circle"}}
        polygons: {type: array, maxItems: 64, items: {$ref: "#/components/schemas/Polygon"}}
        agent_growth_mps: {type: number, minimum: 0, maximum: 5, default: 0.1, description: "How fast a moving agent's predicted disc grows with the look-ahead (m/s)"}
        path: {type: array, minItems: 2, maxItems: 2000, items: {$ref: "#/components/schemas/Point"}, description: "The reference path; at least one point farther from every obstacle's centre than its radius plus the robot's radius plus reference.inflation_m, and from every polygon than the robot's radius plus reference.inflation_m (422 naming path otherwise)."}
        reference: {$ref: "#/components/schemas/ReferenceSettings"}
        controller: {$ref: "#/components/schemas/ControllerSpec"}
        robots: {type: array, minItems: 1, maxItems: 200, items: {$ref: "#/components/schemas/RobotPose"}, description: "Each id once (422 naming robots[i].id for a repeated one); the starts apart from each other and from the obstacles."}
        ref_indices: {type: array, items: {type: integer, minimum: 0}, description: "Reference indices to start from instead of the nearest point (9), one per robot, each below the kept points of its own path (422 naming ref_indices or ref_indices[i] otherwise): a fleet created again after its replica was lost goes on where it was"}
        tracks:
          type: array
          description: "Further reference paths, each with the ids of the robots that follow it (the others follow `path`); at most one track per robot, all paths together at most 2000 points (422 naming tracks or tracks[t].path otherwise)"
          items:
            type: object
            required: [path, robots]
            additionalProperties: false
            properties:
              path: {type: array, minItems: 1, maxItems: 2000, items: {$ref: "#/components/schemas/Point"}, description: "The track's closed reference path, in order; a path of one point is a goal (the robots drive there and stay)"}
              robots: {type: array, items: {type: string}, description: "Robot ids, each on one track at most"}
    Effective:
      type: object
      additionalProperties: false
      required: [robot, modes, sample_time_s, arena, reference, controller, path_points_kept, robots]
      properties:
        robot: {$ref: "#/components/schemas/RobotParams"}
        modes: {$ref: "#/components/schemas/ModeLibrary"}
        sample_time_s: {type: number}
        arena: {$ref: "#/components/schemas/Arena"}
        reference: {$ref: "#/components/schemas/ReferenceSettings"}
        controller: {$ref: "#/components/schemas/ControllerSpec"}
        path_points_kept: {type: integer}
        robots: {type: array, items: {type: string}}
    FleetCreated:
      type: object
      additionalProperties: false
      required: [id, effective]
      properties:
        id: {type: string}
        effective: {$ref: "#/components/schemas/Effective"}
    FleetStatus:
      type: object
      additionalProperties: false
      required: [id, effective, steps, ref_indices, references_reached, idle_s]
      properties:
        id: {type: string}
        effective: {$ref: "#/components/schemas/Effective"}
        steps: {type: integer}
        ref_indices: {type: array, items: {type: integer}}
        references_reached: {type: array, items: {type: integer}}
        idle_s: {type: number}
    StepRequest:
      type: object
      required: [sample, robots]
      additionalProperties: false
      properties:
        sample: {type: integer, minimum: 0, maximum: 9007199254740991, description: "The sample's number k (at most 2^53 - 1, the largest integer a JSON number holds exactly)"}
        robots: {type: array, items: {$ref: "#/components/schemas/RobotPose"}, description: "Every robot of the fleet once, matched by id in any order (422 naming robots or robots[i].id otherwise)."}
        agents: {type: array, maxItems: 64, items: {$ref: "#/components/schemas/MovingAgent"}, description: "The moving agents measured this sample (people, carts); none when absent."}
    RobotCommand:
      type: object
      additionalProperties: false
      required: [id, mode, mode_name, right_mps, left_mps, v_mps, omega_radps, right_radps, left_radps, ref_index, reference, predicted]
      properties:
        id: {type: string}
        mode: {type: integer}
        mode_name: {type: string}
        right_mps: {type: number}
        left_mps: {type: number}
        v_mps: {type: number}
        omega_radps: {type: number}
        right_radps: {type: number}
        left_radps: {type: number}
        ref_index: {type: integer}
        reference: {$ref: "#/components/schemas/Point"}
        predicted: {type: array, items: {$ref: "#/components/schemas/Pose"}}
    SolveReport:
      type: object
      additionalProperties: false
      required: [status, predicted_cost, build_time_s, solve_time_s, total_time_s, solves, size, groups]
      properties:
        status: {type: string, enum: [optimal, time_limited, relinearised, fallback_previous, fallback_stop, infeasible_start, searched]}
        solver_status: {type: [string, "null"]}
        objective: {type: [number, "null"]}
        gap: {type: [number, "null"]}
        predicted_cost: {type: number}
        build_time_s: {type: number}
        solve_time_s: {type: number}
        total_time_s: {type: number}
        solves: {type: integer}
        size:
          type: object
          additionalProperties: false
          required: [binaries, facet_binaries, continuous, rows]
          properties:
            binaries: {type: integer}
            facet_binaries: {type: integer}
            continuous: {type: integer}
            rows: {type: integer}
        groups: {type: integer}
    StepResponse:
      type: object
      additionalProperties: false
      required: [sample, robots, report, deadline_missed]
      properties:
        sample: {type: integer}
        robots: {type: array, items: {$ref: "#/components/schemas/RobotCommand"}}
        report: {$ref: "#/components/schemas/SolveReport"}
        deadline_missed: {type: boolean, description: "The plan was not ready by the request deadline (counted from the request's arrival): every robot is told to stop."}
        busy: {type: boolean, description: "The fleet's previous step was still solving: every robot is told to stop at once (not a missed deadline)."}
    SolveRequest:
      type: object
      required: [fleet]
      additionalProperties: false
      properties:
        fleet: {$ref: "#/components/schemas/FleetSpec"}
        sample: {type: integer, minimum: 0, maximum: 9007199254740991}
        ref_indices: {type: [array, "null"], items: {type: integer, minimum: 0}, description: "As handed back by the previous call: one per robot, each below its path's kept points (422 naming ref_indices or ref_indices[i] otherwise)."}
        last_trajectory: {type: [array, "null"], items: {type: array, items: {type: integer, minimum: 0}}, description: "As handed back by the previous call: one mode sequence per robot over the horizon, each mode an index into the fleet's modes (422 naming last_trajectory otherwise)."}
        agents: {type: array, maxItems: 64, items: {$ref: "#/components/schemas/MovingAgent"}, description: "The moving agents measured this sample."}
    SolveResponse:
      type: object
      additionalProperties: false
      required: [sample, robots, report, deadline_missed, ref_indices, last_trajectory]
      properties:
        sample: {type: integer}
        robots: {type: array, items: {$ref: "#/components/schemas/RobotCommand"}}
        report: {$ref: "#/components/schemas/SolveReport"}
        deadline_missed: {type: boolean}
        busy: {type: boolean}
        ref_indices: {type: array, items: {type: integer}}
        last_trajectory: {type: [array, "null"], items: {type: array, items: {type: integer}}}
