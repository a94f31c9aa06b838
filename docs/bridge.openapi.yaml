openapi: 3.1.0
info:
  title: apricot robot bridge
  version: "1"
  description: >
    Protocol v1 between apricot (the planner and the operator console) and a robot that puts
    groceries in a fridge. Every endpoint but health needs `Authorization: Bearer <token>`
    (the token is APRICOT_BRIDGE_TOKEN); errors are RFC 9457 problem details whose `type` ends in
    the problem's name. The `/v1/sim/...` endpoints exist only on the simulator. See docs/bridge.md.
servers:
  - url: http://127.0.0.1:8765
security:
  - bearer: []
paths:
  /v1/health:
    get:
      summary: The bridge is up, whether its robot answers, whether the e-stop is latched and the robot's link (no token needed).
      security: []
      responses:
        "200":
          description: Up.
          content:
            application/json:
              schema:
                type: object
                required: [status, protocol, robot, estopped]
                properties:
                  status: {const: ok}
                  protocol: {const: "1"}
                  robot: {type: string, description: "ok, or unavailable: why (the robot was asked what it sees, within 2 s)"}
                  estopped: {type: [boolean, "null"]}
                  link:
                    type: object
                    description: >-
                      Only for a robot behind a connection that can break (the ROS 1 peer): up, or
                      down while the peer connects again at each call (tries counts the failed tries
                      since it went down; summary says what the last one said).
                    required: [state, summary, tries]
                    properties:
                      state: {enum: [up, down]}
                      summary: {type: string}
                      tries: {type: integer, minimum: 0}
  /v1/capabilities:
    get:
      summary: The robot's skills and the fridge model with its frame.
      responses:
        "200":
          description: What the robot can do, and where.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Capabilities"}
        "401": {$ref: "#/components/responses/Problem"}
  /v1/world:
    get:
      summary: What the robot sees now, with its revision (also the ETag).
      parameters:
        - name: If-None-Match
          in: header
          schema: {type: string}
          description: An ETag from an earlier answer; 304 when the world has not changed since.
      responses:
        "200":
          description: The world.
          headers:
            ETag:
              schema: {type: string}
              description: The revision, quoted.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/World"}
        "304":
          description: The world is still the one the ETag names.
        "401": {$ref: "#/components/responses/Problem"}
        "502": {$ref: "#/components/responses/Problem"}
  /v1/plans:
    get:
      summary: The plans the bridge knows (kept across restarts with --state-dir), in the order accepted.
      parameters:
        - name: state
          in: query
          schema: {enum: [queued, running, succeeded, failed, cancelled, aborted]}
          description: Only the plans in this state (running - the plan under way, if any).
      responses:
        "200":
          description: The plans.
          content:
            application/json:
              schema: {type: array, items: {$ref: "#/components/schemas/PlanStatus"}}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
    post:
      summary: Run a plan made for a world revision (idempotent by the client's id).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/PlanRequest"}
      responses:
        "202":
          description: Accepted; it runs now. `Location` names it.
          headers:
            Location: {schema: {type: string}}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanStatus"}
        "200":
          description: A plan with this id and these actions exists already (kept, or evicted beyond the last 256 finished plans, whose content is remembered as a digest); it is returned as it is and not run again.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanStatus"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "405": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "409":
          description: >
            `stale-world` (the world's revision is not the plan's; `current_revision` says which it is),
            `plan-conflict` (another plan runs; `running_plan` names it), `plan-id-taken` (the id
            names a different plan) or `estopped`.
          content:
            application/problem+json:
              schema: {$ref: "#/components/schemas/Problem"}
  /v1/plans/{id}:
    get:
      summary: A plan's state and each action's.
      parameters:
        - $ref: "#/components/parameters/PlanId"
      responses:
        "200":
          description: The plan.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanStatus"}
        "401": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/plans/{id}/events:
    get:
      summary: The plan's events as server-sent events; the stream ends after plan_finished.
      description: >
        Each event has `id` (counting the plan's events from 1), `event` (its kind) and `data`
        (the Event as JSON). `Last-Event-ID: n` resumes with event n + 1: none lost, none repeated.
        Comments are sent every 2 s while nothing happens.
      parameters:
        - $ref: "#/components/parameters/PlanId"
        - name: Last-Event-ID
          in: header
          schema: {type: string, pattern: "^[0-9]+$"}
      responses:
        "200":
          description: The stream.
          content:
            text/event-stream:
              schema: {type: string}
              x-event-data: {$ref: "#/components/schemas/Event"}
        "204":
          description: The plan has finished and every event after Last-Event-ID was had (an EventSource stops reconnecting).
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/plans/{id}/cancel:
    post:
      summary: Cancel the plan before its next action (the running action completes).
      parameters:
        - $ref: "#/components/parameters/PlanId"
      responses:
        "200":
          description: The plan as it is now (a finished plan is left as it is).
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PlanStatus"}
        "401": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/estop:
    get:
      summary: Whether the emergency stop is latched (it stays latched across restarts with --state-dir).
      responses:
        "200":
          description: The latch.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Estop"}
        "401": {$ref: "#/components/responses/Problem"}
    post:
      summary: >
        Emergency stop, at once: latches, preempts the action in motion (it ends action_failed with
        reason estopped, never action_succeeded; the plan ends cancelled with reason estop) and
        halts the robot; answers after the halt reached the robot (502 robot-unavailable if it
        could not, the stop still latched). New plans get 409 estopped until reset. A convenience
        beside the robot's hardware stop, not a safety function.
      responses:
        "200":
          description: Stopped.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Estop"}
        "401": {$ref: "#/components/responses/Problem"}
        "502": {$ref: "#/components/responses/Problem"}
  /v1/estop/reset:
    post:
      summary: Release the emergency stop.
      responses:
        "200":
          description: Released.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Estop"}
        "401": {$ref: "#/components/responses/Problem"}
  /v1/sim/script:
    post:
      summary: (Simulator only) add faults and scripted disturbances.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Script"}
      responses:
        "204": {description: Added.}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
  /v1/sim/disturb:
    post:
      summary: (Simulator only) a person adds or takes out objects now.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Disturbance"}
      responses:
        "200":
          description: Done; `problems` says what could not be (no room, not there).
          content:
            application/json:
              schema:
                type: object
                required: [problems]
                properties:
                  problems: {type: array, items: {type: string}}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
  /v1/sim/hold:
    post:
      summary: (Simulator only) hold every action at its start, or let them go.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [hold]
              additionalProperties: false
              properties:
                hold: {type: boolean}
      responses:
        "204": {description: Done.}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    PlanId:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: "^[A-Za-z0-9._-]{1,128}$"}
  responses:
    Problem:
      description: A problem (RFC 9457).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type:
          type: string
          description: >
            urn:apricot:bridge:problem:NAME, NAME one of unauthorized, not-found, bad-request,
            stale-world, plan-conflict, plan-id-taken, estopped, robot-unavailable, too-large (413: a body
            over 128 KiB or a plan of more than 256 actions), not-json (415), method-not-allowed (405,
            with an Allow header and `allow`), invalid-plan (422: an action names an object the robot
            does not see, a place the fridge does not have, or a pose off its place's floor; with
            `action_index`), timeout (504: the bridge did not answer within 30 s; an event stream's answer
            starts at once). Unknown fields in a plan are refused (400). The scheme `Bearer` is matched
            without regard to case.
        title: {type: string}
        status: {type: integer}
        detail: {type: string, description: What went wrong, naming the field or endpoint.}
        planned_revision: {type: integer, description: stale-world only.}
        current_revision: {type: integer, description: stale-world only.}
        running_plan: {type: string, description: plan-conflict only.}
        plan_id: {type: string, description: plan-id-taken only.}
    Pose:
      type: object
      description: An object's foot (the centre of its bottom face) in the fridge frame, in metres.
      required: [x, y, z]
      properties:
        x: {type: number}
        y: {type: number}
        z: {type: number}
    WorldObject:
      type: object
      required: [name, location]
      properties:
        name: {type: string, examples: [whole milk]}
        location: {type: string, description: "A half-shelf (e.g. left side of top shelf) or counter."}
        pose: {oneOf: [{$ref: "#/components/schemas/Pose"}, {type: "null"}]}
    World:
      type: object
      required: [revision, objects]
      properties:
        revision: {type: integer, description: Grows whenever what the robot sees changes.}
        objects: {type: array, items: {$ref: "#/components/schemas/WorldObject"}}
    PlanAction:
      type: object
      required: [kind, object, location, pose]
      properties:
        kind: {const: pick_and_place}
        object: {type: string}
        location: {type: string}
        pose: {$ref: "#/components/schemas/Pose"}
    PlanRequest:
      type: object
      required: [id, world_revision, actions]
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9._-]{1,128}$", description: The client's own; the same id again is the same plan.}
        world_revision: {type: integer}
        actions: {type: array, minItems: 1, items: {$ref: "#/components/schemas/PlanAction"}}
    ActionStatus:
      type: object
      required: [object, location, state]
      properties:
        object: {type: string}
        location: {type: string}
        state: {enum: [pending, running, succeeded, failed, not_run]}
        reason: {type: string, description: Why it failed (see Event.reason).}
    PlanStatus:
      type: object
      required: [id, state, world_revision, actions]
      properties:
        id: {type: string}
        state: {enum: [queued, running, succeeded, failed, cancelled, aborted]}
        world_revision: {type: integer}
        actions: {type: array, items: {$ref: "#/components/schemas/ActionStatus"}}
        reason: {enum: [cancelled, estop, world-changed, action-failed, robot-error, bridge-restarted]}
    Event:
      type: object
      required: [id, plan, event]
      description: >
        action_started / action_succeeded (action, object); action_failed (action, object, reason,
        message; reason one of not-on-counter, no-room, grasp-failed, dropped, unknown-object,
        bad-location, bad-pose, estopped, robot-error); world_changed (world_revision, changes, by_robot:
        false when someone else changed the world, which ends the plan as cancelled with reason
        world-changed unless it was the last action); plan_finished (state, reason).
      properties:
        id: {type: integer}
        plan: {type: string}
        event: {enum: [action_started, action_succeeded, action_failed, world_changed, plan_finished]}
        action: {type: integer}
        object: {type: string}
        reason: {type: string}
        message: {type: string}
        world_revision: {type: integer}
        changes: {type: array, items: {type: string}}
        by_robot: {type: boolean}
        state: {enum: [succeeded, failed, cancelled, aborted]}
    HalfShelf:
      type: object
      required: [location, min, max]
      properties:
        location: {type: string}
        min: {$ref: "#/components/schemas/Pose"}
        max: {$ref: "#/components/schemas/Pose"}
    Capabilities:
      type: object
      required: [protocol, robot, skills, actions, fridge]
      properties:
        protocol: {const: "1"}
        robot: {enum: [sim, ros1]}
        skills: {type: array, items: {type: string}}
        actions: {type: array, items: {const: pick_and_place}}
        pose_tolerance:
          type: number
          description: >
            Metres, on each axis: two poses of one object this close are the same place (the
            world's revision does not change, an action counts as done, no person moved it).
            Default 0.03 (bridge serve --pose-tolerance); absent from an older bridge, take 0.03.
        fridge:
          type: object
          required: [frame, units, axes, width, depth, half_shelves]
          properties:
            frame: {type: string}
            units: {const: m}
            axes: {type: string}
            width: {type: number}
            depth: {type: number}
            half_shelves: {type: array, items: {$ref: "#/components/schemas/HalfShelf"}}
    Estop:
      type: object
      required: [estopped]
      properties:
        estopped: {type: boolean}
    Fault:
      type: object
      required: [kind, object]
      additionalProperties: false
      properties:
        kind: {enum: [grasp_failure, drop]}
        object: {type: string}
    Put:
      type: object
      required: [object, location]
      additionalProperties: false
      properties:
        object: {type: string}
        location: {type: string}
    Disturbance:
      type: object
      additionalProperties: false
      properties:
        after_actions: {type: integer, description: In a script, after how many of the robot's successful actions.}
        add: {type: array, items: {$ref: "#/components/schemas/Put"}}
        remove: {type: array, items: {type: string}}
    Script:
      type: object
      additionalProperties: false
      properties:
        faults: {type: array, items: {$ref: "#/components/schemas/Fault"}}
        disturbances: {type: array, items: {$ref: "#/components/schemas/Disturbance"}}
