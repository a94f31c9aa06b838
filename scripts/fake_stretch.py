#!/usr/bin/python3
"""A fake Stretch: a ROS 1 node (rospy) that offers the skills of the robot behind apricot's
ROS 1 bridge peer and keeps its own world (the fridge of a case's scenario and the counter), plus
test controls: faults, a person who changes the fridge, holding a skill, what it was asked.

Under the node's namespace (default /fake_stretch) it serves the action put_away
(apricot_stretch/PutAway, actionlib: move, pick and place as one preemptible goal, its stage as
feedback; a cancelled goal ends PREEMPTED where it is: a picked object goes back to the counter,
nothing is placed), the services move, pick, place, get_world and control, and stop_the_robot
(std_srvs/Trigger, as the Stretch driver names its stop). Each stage takes --latency seconds;
stop_the_robot ends whatever is in motion at once (status ESTOPPED).

    /usr/bin/python3 scripts/fake_stretch.py [--ns /fake_stretch] [--case FILE[:ID]] [--scenario N]
        [--latency SECONDS] [--pose-noise METRES]

--pose-noise (or a script's "pose_noise") makes get_world report every pose off by up to that
many metres on each axis, drawn anew each time, as real perception is; a place may then overlap a
neighbour by that much (the object nudges it aside).

The types are ros/apricot_stretch's, built by catkin (scripts/ros-build.sh, into .cache/catkin_ws,
reused when it is up to date); std_srvs and actionlib come from Debian. Needs python3-rospy,
python3-actionlib, python3-std-srvs and catkin with ros-message-generation, libactionlib-msgs-dev
and libstd-msgs-dev, and a roscore (ROS_MASTER_URI, default http://localhost:11311). Geometry
follows apricot's world model: benchmark units scaled by the fridge's inner width
(assets/fridge3d.toml), an object's foot at the centre of its bottom face.
"""

import argparse
import json
import os
import random
import subprocess
import sys
import threading
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
COUNTER = "counter"
SLACK = 1e-3  # metres: a pose this close to a floor or an edge is on it
TOUCH = 1e-9  # overlaps smaller than this (metres) are touching
LOCATIONS = [
    "left side of top shelf", "right side of top shelf",
    "left side of middle shelf", "right side of middle shelf",
    "left side of bottom shelf", "right side of bottom shelf",
]


def built_types():
    """The Python messages of apricot_stretch as catkin built them (building them first when the
    workspace is missing or older than the sources): its srv and msg modules."""
    build = subprocess.run([os.path.join(HERE, "ros-build.sh")], stdout=subprocess.PIPE, text=True)
    if build.returncode != 0:
        sys.exit("fake_stretch: ros/apricot_stretch could not be built (scripts/ros-build.sh said why above)")
    sys.path.insert(0, build.stdout.strip())
    import apricot_stretch.msg as msg
    import apricot_stretch.srv as srv
    return srv, msg


def load_catalog():
    """Object name -> (width, height) in benchmark units, from assets/objects.tsv."""
    sizes = {}
    with open(os.path.join(ROOT, "assets", "objects.tsv")) as f:
        for line in f:
            cols = line.rstrip("\n").split("\t")
            if len(cols) >= 5 and not line.startswith("#"):
                try:
                    sizes[cols[0]] = (float(cols[3]), float(cols[4]))
                except ValueError:
                    pass  # the header
    return sizes


def load_scenario(spec, index):
    """(objects in the fridge as (name, location, x in units), objects on the counter)."""
    path, _, case_id = spec.partition(":") if ":" in spec else (spec, "", "")
    with open(path) as f:
        data = json.load(f)
    if isinstance(data, dict):
        case = data[case_id] if case_id else next(iter(data.values()))
    else:
        case = next(c for c in data if str(c.get("id")) == case_id) if case_id else data[0]
    scenario = case["scenarios"][index]
    placed = [(name, loc, xy[0]) for loc, items in scenario.get("initial_state", {}).items() for name, xy in items]
    return placed, list(scenario["objects_to_put_away"])


class World:
    def __init__(self, fridge, sizes, placed, counter):
        self.lock = threading.Lock()
        self.scale = fridge["width"]
        self.depth = fridge["depth"]
        self.shelves = fridge["shelves"]
        self.sizes = sizes
        self.objects = {}  # name -> (location, x, y, z) of its foot; counter: (COUNTER, 0, 0, 0)
        for name, loc, x in placed:
            w, _ = self.size(name)
            self.objects[name] = (loc, (x + w / 2) * self.scale, self.floor(loc), self.depth / 2)
        for name in counter:
            self.objects[name] = (COUNTER, 0.0, 0.0, 0.0)
        self.holding = None
        self.noise = 0.0  # metres: how far off get_world's poses may be
        self.rng = random.Random(0x5EED)
        self.faults = []
        self.disturbances = []
        self.done = 0
        # Holding skills at their start, and the robot's stops: both wake every waiting skill.
        self.motion = threading.Condition()
        self.held = False
        self.halts = 0
        self.seen = []  # what the robot was asked and how each goal ended, in order
        self.seen_lock = threading.Lock()

    def wait(self, seconds, interrupted):
        """Waits while held, then `seconds`; False if `interrupted()` came true meanwhile (the
        robot was stopped, or its goal cancelled): the stage in motion must end."""
        with self.motion:
            self.motion.wait_for(lambda: not self.held or interrupted())
            if seconds > 0 and not interrupted():
                self.motion.wait_for(interrupted, timeout=seconds)
            return not interrupted()

    def stopped_after(self, halts):
        """Whether the robot was stopped since its count of stops was `halts`."""
        return lambda: self.halts != halts

    def hold(self, on):
        with self.motion:
            self.held = on
            self.motion.notify_all()

    def wake(self):
        """Every waiting stage looks again whether it must end."""
        with self.motion:
            self.motion.notify_all()

    def halt(self):
        self.note("stop")
        with self.motion:
            self.halts += 1
            self.motion.notify_all()

    def note(self, what):
        """Keeps `what` happened (the control service's "seen" tells the tests, in order)."""
        with self.seen_lock:
            self.seen.append(what)

    def size(self, name):
        w, h = self.sizes.get(name, (0.1, 0.1))
        return w, h

    def shelf(self, loc):
        return loc.rsplit(" ", 2)[-2]

    def floor(self, loc):
        return self.shelves[self.shelf(loc)]["floor"]

    def span(self, loc):
        left = loc.startswith("left")
        half = self.scale / 2
        return (0.0, half) if left else (half, self.scale)

    def fits(self, name, loc, x):
        """Why `name` cannot stand with its foot at x on `loc`, or None."""
        w, h = (v * self.scale for v in self.size(name))
        lo, hi = self.span(loc)
        if x - w / 2 < lo - SLACK or x + w / 2 > hi + SLACK:
            return "it sticks out of the %s" % loc
        if h > self.shelves[self.shelf(loc)]["clearance"] + SLACK:
            return "it is taller than the %s shelf" % self.shelf(loc)
        nudge = min(self.noise, w / 4)  # a plan from noisy poses may overlap by the noise
        for other, (l, ox, _, _) in self.objects.items():
            if other == name or l != loc:
                continue
            ow = self.size(other)[0] * self.scale
            if x - w / 2 + nudge < ox + ow / 2 - TOUCH and ox - ow / 2 < x + w / 2 - nudge - TOUCH:
                return "it would hit %s" % other
        return None

    def flush(self, name, loc):
        """The leftmost x where `name` fits on `loc`, or None."""
        w = self.size(name)[0] * self.scale
        lo, hi = self.span(loc)
        edges = [lo] + sorted(ox + self.size(o)[0] * self.scale / 2 for o, (l, ox, _, _) in self.objects.items() if l == loc)
        for left in edges:
            if left + w <= hi + TOUCH and self.fits(name, loc, left + w / 2) is None:
                return left + w / 2
        return None

    def disturb(self, d):
        problems = []
        for name in d.get("remove", []):
            if self.objects.get(name, (COUNTER,))[0] == COUNTER:
                problems.append("%s is not in the fridge" % name)
            else:
                del self.objects[name]
        for put in d.get("add", []):
            x = self.flush(put["object"], put["location"])
            if x is None:
                problems.append("%s on the %s: no room" % (put["object"], put["location"]))
            else:
                self.objects[put["object"]] = (put["location"], x, self.floor(put["location"]), self.depth / 2)
        return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="/fake_stretch")
    parser.add_argument("--case", default=os.path.join(ROOT, "assets", "benchmark-seed1.json"))
    parser.add_argument("--scenario", type=int, default=0)
    parser.add_argument("--latency", type=float, default=0.0, help="seconds each skill takes")
    parser.add_argument("--pose-noise", type=float, default=0.0, help="metres get_world's poses may be off")
    args, _ = parser.parse_known_args()

    srv, msg = built_types()
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalID
    import std_srvs.srv as std_srv

    with open(os.path.join(ROOT, "assets", "fridge3d.toml"), "rb") as f:
        fridge = tomllib.load(f)
    placed, counter = load_scenario(args.case, args.scenario)
    world = World(fridge, load_catalog(), placed, counter)
    world.noise = args.pose_noise
    codes = srv.MoveResponse
    stopped = (codes.ESTOPPED, "the robot was stopped (stop_the_robot)")

    # The three stages, each (status, message); the services and the action share them.
    # `interrupted()` says whether the stage must end (a stop, or the goal cancelled).
    def move(location, interrupted):
        if not world.wait(args.latency, interrupted):
            return stopped
        if location not in LOCATIONS:
            return codes.BAD_LOCATION, "'%s' is not a half-shelf" % location
        return codes.OK, ""

    def pick(obj, interrupted):
        if not world.wait(args.latency, interrupted):
            return stopped
        with world.lock:
            if obj not in world.sizes:
                return codes.UNKNOWN_OBJECT, "no object called '%s'" % obj
            if world.objects.get(obj, ("",))[0] != COUNTER:
                return codes.NOT_ON_COUNTER, "%s is not on the counter" % obj
            for i, fault in enumerate(world.faults):
                if fault["object"] == obj and fault["kind"] == "grasp_failure":
                    del world.faults[i]
                    return codes.GRASP_FAILED, "the gripper closed on nothing: %s is still on the counter" % obj
            world.holding = obj
            return codes.OK, ""

    def place(req, interrupted):
        if not world.wait(args.latency, interrupted):
            with world.lock:
                world.holding = None  # the halted arm lets go over the counter
            return stopped
        with world.lock:
            if world.holding != req.object:
                return codes.NOT_HOLDING, "the gripper does not hold %s" % req.object
            world.holding = None
            for i, fault in enumerate(world.faults):
                if fault["object"] == req.object and fault["kind"] == "drop":
                    del world.faults[i]
                    return codes.DROPPED, "%s slipped from the gripper and is back on the counter" % req.object
            if req.location not in LOCATIONS:
                return codes.BAD_LOCATION, "'%s' is not a half-shelf" % req.location
            floor = world.floor(req.location)
            lo, hi = world.span(req.location)
            if abs(req.y - floor) > SLACK or not (lo - SLACK <= req.x <= hi + SLACK) or not (-SLACK <= req.z <= world.depth + SLACK):
                return codes.BAD_POSE, "%s: x = %.3f m, y = %.3f m, z = %.3f m is not on the %s's floor" % (
                    req.object, req.x, req.y, req.z, req.location)
            why = world.fits(req.object, req.location, req.x)
            if why is not None:
                return codes.NO_ROOM, "%s on the %s: %s" % (req.object, req.location, why)
            world.objects[req.object] = (req.location, req.x, req.y, req.z)
            world.done += 1
            for d in [d for d in world.disturbances if d.get("after_actions", 0) == world.done]:
                world.disturbances.remove(d)
                for problem in world.disturb(d):
                    rospy.logwarn("simulated person: %s", problem)
            return codes.OK, ""

    def service(cls, stage):
        """A skill as a service: the stage, ended by a stop of the robot."""
        def call(req):
            status, message = stage(req, world.stopped_after(world.halts))
            return cls(status=status, message=message)
        return call

    def get_world(_req):
        with world.lock:
            items = sorted(world.objects.items())

            def seen(v, i):
                exact = v[i]
                return exact if v[0] == COUNTER else exact + world.rng.uniform(-world.noise, world.noise)
            return srv.GetWorldResponse(
                names=[n for n, _ in items], locations=[v[0] for _, v in items],
                x=[seen(v, 1) for _, v in items], y=[seen(v, 2) for _, v in items], z=[seen(v, 3) for _, v in items])

    def control(req):
        answer = srv.ControlResponse
        try:
            arg = json.loads(req.argument) if req.argument else None
            with world.lock:
                if req.command == "script":
                    world.faults.extend(arg.get("faults", []))
                    world.disturbances.extend(arg.get("disturbances", []))
                    if arg.get("pose_noise") is not None:
                        world.noise = float(arg["pose_noise"])
                    return answer(status=codes.OK)
                if req.command == "disturb":
                    return answer(status=codes.OK, message=json.dumps(world.disturb(arg)))
            if req.command == "hold":
                world.hold(bool(arg))
                return answer(status=codes.OK)
            if req.command == "seen":
                with world.seen_lock:
                    return answer(status=codes.OK, message=json.dumps(world.seen))
            return answer(status=codes.BAD_LOCATION, message="unknown command '%s'" % req.command)
        except (ValueError, KeyError, TypeError, AttributeError) as e:
            return answer(status=codes.BAD_LOCATION, message="%s: %s" % (req.command, e))

    ns = args.ns.rstrip("/")
    rospy.init_node(ns.strip("/").replace("/", "_") or "fake_stretch", anonymous=False, disable_signals=False)

    # put_away: the three stages as one goal, its stage as feedback; a cancel (or a stop) ends it
    # where it is.
    server = None

    def put_away(goal):
        halts = world.halts
        cancelled = server.is_preempt_requested
        interrupted = lambda: world.halts != halts or cancelled()  # noqa: E731
        world.note("goal %s %s" % (server.current_goal.get_goal_id().id, goal.object))
        stages = [("move", lambda: move(goal.location, interrupted)),
                  ("pick", lambda: pick(goal.object, interrupted)),
                  ("place", lambda: place(goal, interrupted))]
        for stage, run in stages:
            server.publish_feedback(msg.PutAwayFeedback(stage=stage))
            status, message = run() if not interrupted() else stopped
            if status == codes.OK and stage != "place" and interrupted():
                status, message = stopped
            if status != codes.OK:
                with world.lock:
                    world.holding = None  # whatever was picked goes back to the counter
                result = msg.PutAwayResult(status=status, message=message, stage=stage)
                if cancelled():
                    world.note("preempted %s at %s" % (goal.object, stage))
                    result.message = "cancelled during %s" % stage
                    result.status = codes.ESTOPPED
                    server.set_preempted(result, result.message)
                else:
                    world.note("aborted %s at %s: %d" % (goal.object, stage, status))
                    server.set_aborted(result, message)
                return
        world.note("succeeded %s" % goal.object)
        server.set_succeeded(msg.PutAwayResult(status=codes.OK, message="", stage=""))

    server = actionlib.SimpleActionServer(ns + "/put_away", msg.PutAwayAction, execute_cb=put_away, auto_start=False)

    server.register_preempt_callback(world.wake)
    server.start()
    # Every cancel that reaches the action's topic, whatever the goal's state by then.
    rospy.Subscriber(ns + "/put_away/cancel", GoalID, lambda c: world.note("cancel %s" % c.id))
    rospy.Service(ns + "/move", srv.Move, service(srv.MoveResponse, lambda req, i: move(req.location, i)))
    rospy.Service(ns + "/pick", srv.Pick, service(srv.PickResponse, lambda req, i: pick(req.object, i)))
    rospy.Service(ns + "/place", srv.Place, service(srv.PlaceResponse, place))
    rospy.Service(ns + "/get_world", srv.GetWorld, get_world)
    rospy.Service(ns + "/control", srv.Control, control)

    def stop_the_robot(_req):
        world.halt()
        return std_srv.TriggerResponse(success=True, message="stopped")

    rospy.Service(ns + "/stop_the_robot", std_srv.Trigger, stop_the_robot)
    print("fake_stretch: ready under %s" % ns, flush=True)
    rospy.spin()


if __name__ == "__main__":
    main()
