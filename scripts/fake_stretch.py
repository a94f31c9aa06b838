#!/usr/bin/python3
"""A fake Stretch: a ROS 1 node (rospy) that offers the skills of the robot behind apricot's
ROS 1 bridge peer (move, pick, place) and keeps its own world (the fridge of a case's scenario
and the counter), plus test controls: faults, a person who changes the fridge, holding a skill.

Services, under the node's namespace (default /fake_stretch): move, pick, place, get_world,
control, and stop_the_robot (std_srvs/Trigger, as the Stretch driver names its stop); their types
are ros/apricot_stretch/srv/*.srv and ros/vendor/std_srvs, generated here with genpy at start.
Each skill takes --latency seconds; stop_the_robot ends the skills in motion at once (status
ESTOPPED: a picked object goes back to the counter, nothing is placed).

    /usr/bin/python3 scripts/fake_stretch.py [--ns /fake_stretch] [--case FILE[:ID]] [--scenario N]
        [--latency SECONDS] [--pose-noise METRES]

--pose-noise (or a script's "pose_noise") makes get_world report every pose off by up to that
many metres on each axis, drawn anew each time, as real perception is; a place may then overlap a
neighbour by that much (the object nudges it aside).

Needs Debian's python3-rospy and python3-genpy, and a roscore (ROS_MASTER_URI, default
http://localhost:11311). Geometry follows apricot's world model: benchmark units scaled by the
fridge's inner width (assets/fridge3d.toml), an object's foot at the centre of its bottom face.
"""

import argparse
import json
import os
import random
import sys
import tempfile
import threading
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SRV_DIRS = {
    "apricot_stretch": os.path.join(ROOT, "ros", "apricot_stretch", "srv"),
    "std_srvs": os.path.join(ROOT, "ros", "vendor", "std_srvs", "srv"),
}
COUNTER = "counter"
SLACK = 1e-3  # metres: a pose this close to a floor or an edge is on it
TOUCH = 1e-9  # overlaps smaller than this (metres) are touching
LOCATIONS = [
    "left side of top shelf", "right side of top shelf",
    "left side of middle shelf", "right side of middle shelf",
    "left side of bottom shelf", "right side of bottom shelf",
]


def generate_types():
    """Generates the Python service classes of apricot_stretch and std_srvs into a temp dir; the
    two modules."""
    import genpy.generator
    import genpy.generate_initpy
    out = tempfile.mkdtemp(prefix="apricot_stretch_")
    for package, srv_dir in SRV_DIRS.items():
        srv_out = os.path.join(out, package, "srv")
        files = sorted(os.path.join(srv_dir, f) for f in os.listdir(srv_dir) if f.endswith(".srv"))
        if genpy.generator.SrvGenerator().generate_messages(package, files, srv_out, {}) != 0:
            sys.exit("fake_stretch: cannot generate the service types from " + srv_dir)
        genpy.generate_initpy.write_modules(srv_out)
        open(os.path.join(out, package, "__init__.py"), "w").close()
    sys.path.insert(0, out)
    import apricot_stretch.srv as srv
    import std_srvs.srv as std_srv
    return srv, std_srv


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

    def wait(self, seconds, halts):
        """Waits while held, then `seconds`; False if the robot was stopped meanwhile (the
        skill begun after `halts` stops must end)."""
        with self.motion:
            self.motion.wait_for(lambda: not self.held or self.halts != halts)
            if seconds > 0:
                self.motion.wait_for(lambda: self.halts != halts, timeout=seconds)
            return self.halts == halts

    def hold(self, on):
        with self.motion:
            self.held = on
            self.motion.notify_all()

    def halt(self):
        with self.motion:
            self.halts += 1
            self.motion.notify_all()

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

    srv, std_srv = generate_types()
    import rospy

    with open(os.path.join(ROOT, "assets", "fridge3d.toml"), "rb") as f:
        fridge = tomllib.load(f)
    placed, counter = load_scenario(args.case, args.scenario)
    world = World(fridge, load_catalog(), placed, counter)
    world.noise = args.pose_noise
    codes = srv.MoveResponse

    def answer(cls, status, message=""):
        return cls(status=status, message=message)

    def stopped(cls):
        return answer(cls, codes.ESTOPPED, "the robot was stopped (stop_the_robot)")

    def move(req):
        if not world.wait(args.latency, world.halts):
            return stopped(srv.MoveResponse)
        if req.location not in LOCATIONS:
            return answer(srv.MoveResponse, codes.BAD_LOCATION, "'%s' is not a half-shelf" % req.location)
        return answer(srv.MoveResponse, codes.OK)

    def pick(req):
        if not world.wait(args.latency, world.halts):
            return stopped(srv.PickResponse)
        with world.lock:
            if req.object not in world.sizes:
                return answer(srv.PickResponse, codes.UNKNOWN_OBJECT, "no object called '%s'" % req.object)
            if world.objects.get(req.object, ("",))[0] != COUNTER:
                return answer(srv.PickResponse, codes.NOT_ON_COUNTER, "%s is not on the counter" % req.object)
            for i, fault in enumerate(world.faults):
                if fault["object"] == req.object and fault["kind"] == "grasp_failure":
                    del world.faults[i]
                    return answer(srv.PickResponse, codes.GRASP_FAILED,
                                  "the gripper closed on nothing: %s is still on the counter" % req.object)
            world.holding = req.object
            return answer(srv.PickResponse, codes.OK)

    def place(req):
        if not world.wait(args.latency, world.halts):
            with world.lock:
                world.holding = None  # the halted arm lets go over the counter
            return stopped(srv.PlaceResponse)
        with world.lock:
            if world.holding != req.object:
                return answer(srv.PlaceResponse, codes.NOT_HOLDING, "the gripper does not hold %s" % req.object)
            world.holding = None
            for i, fault in enumerate(world.faults):
                if fault["object"] == req.object and fault["kind"] == "drop":
                    del world.faults[i]
                    return answer(srv.PlaceResponse, codes.DROPPED,
                                  "%s slipped from the gripper and is back on the counter" % req.object)
            if req.location not in LOCATIONS:
                return answer(srv.PlaceResponse, codes.BAD_LOCATION, "'%s' is not a half-shelf" % req.location)
            floor = world.floor(req.location)
            lo, hi = world.span(req.location)
            if abs(req.y - floor) > SLACK or not (lo - SLACK <= req.x <= hi + SLACK) or not (-SLACK <= req.z <= world.depth + SLACK):
                return answer(srv.PlaceResponse, codes.BAD_POSE,
                              "%s: x = %.3f m, y = %.3f m, z = %.3f m is not on the %s's floor" % (req.object, req.x, req.y, req.z, req.location))
            why = world.fits(req.object, req.location, req.x)
            if why is not None:
                return answer(srv.PlaceResponse, codes.NO_ROOM, "%s on the %s: %s" % (req.object, req.location, why))
            world.objects[req.object] = (req.location, req.x, req.y, req.z)
            world.done += 1
            for d in [d for d in world.disturbances if d.get("after_actions", 0) == world.done]:
                world.disturbances.remove(d)
                for problem in world.disturb(d):
                    rospy.logwarn("simulated person: %s", problem)
            return answer(srv.PlaceResponse, codes.OK)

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
        try:
            arg = json.loads(req.argument) if req.argument else None
            with world.lock:
                if req.command == "script":
                    world.faults.extend(arg.get("faults", []))
                    world.disturbances.extend(arg.get("disturbances", []))
                    if arg.get("pose_noise") is not None:
                        world.noise = float(arg["pose_noise"])
                    return answer(srv.ControlResponse, codes.OK)
                if req.command == "disturb":
                    return answer(srv.ControlResponse, codes.OK, json.dumps(world.disturb(arg)))
            if req.command == "hold":
                world.hold(bool(arg))
                return answer(srv.ControlResponse, codes.OK)
            return answer(srv.ControlResponse, codes.BAD_LOCATION, "unknown command '%s'" % req.command)
        except (ValueError, KeyError, TypeError, AttributeError) as e:
            return answer(srv.ControlResponse, codes.BAD_LOCATION, "%s: %s" % (req.command, e))

    ns = args.ns.rstrip("/")
    rospy.init_node(ns.strip("/").replace("/", "_") or "fake_stretch", anonymous=False, disable_signals=False)
    rospy.Service(ns + "/move", srv.Move, move)
    rospy.Service(ns + "/pick", srv.Pick, pick)
    rospy.Service(ns + "/place", srv.Place, place)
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
