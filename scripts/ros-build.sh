#!/usr/bin/env bash
# Builds ros/apricot_stretch with Debian's catkin into a workspace under .cache/catkin_ws (which
# git ignores) and prints the folder of its Python messages, for scripts/fake_stretch.py, .ci/run
# and the bridge's tests. A workspace already built from the same sources is reused at once; one
# build at a time (a lock), so that fake robots started side by side share one. Everything but the
# printed folder goes to standard error.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
ws="${APRICOT_CATKIN_WS:-$root/.cache/catkin_ws}"
python_dir="$ws/devel/lib/python3/dist-packages"
stamp="$ws/.built"
mkdir -p "$ws/src"
exec 9>"$ws/.lock"
flock 9
# Built, and no source file changed since: reuse it.
if [ -f "$stamp" ] && [ -z "$(find "$root/ros/apricot_stretch" -newer "$stamp" -print -quit)" ]; then
    echo "$python_dir"
    exit 0
fi
if ! command -v catkin_make >/dev/null; then
    echo "ros-build: catkin_make is missing: install Debian's catkin, ros-message-generation," \
        "libactionlib-msgs-dev and libstd-msgs-dev (.ci/run does)" >&2
    exit 1
fi
# The workspace sees only the robot's package (ros/vendor is CATKIN_IGNOREd, and is not linked).
ln -sfn "$root/ros/apricot_stretch" "$ws/src/apricot_stretch"
# Debian's catkin runs on the system's Python, whatever python3 is first on the PATH.
(cd "$ws" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 >"$ws/build.log" 2>&1) || {
    echo "ros-build: catkin_make failed in $ws (the end of $ws/build.log):" >&2
    tail -n 30 "$ws/build.log" >&2
    exit 1
}
touch "$stamp"
echo "$python_dir"
