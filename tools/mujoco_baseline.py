#!/usr/bin/env python3
"""MuJoCo's bare step loop of the same arm pressing a wall: the yardstick of
issue 13, section 4 ("the whole wipe at most 1.45x MuJoCo's bare 8000-step
loop, measured as the median of alternating pairs").

Needs `pip install mujoco` (not a dependency of dynimp; nothing of MuJoCo is
shipped). Run from the crate root.

    python3 tools/mujoco_baseline.py loop [--steps 8000] [--repeat 1]
        Builds the model and prints the seconds of the bare loop (one
        `mj_step(m, d, nstep)` call: no Python per step), once per repeat.
    python3 tools/mujoco_baseline.py pairs [--pairs 7] [--dynimp PATH]
        Alternates a dynimp run of the default scenario
        (`dynimp run wipe_dynamic --no-plots --no-replay --quiet --out D`,
        its summary's `wall_time_s`: the loop from the first step to the
        last, recorders included) with the MuJoCo loop, and prints each
        pair's ratio and the median ratio (dynimp / MuJoCo).
    python3 tools/mujoco_baseline.py mjcf
        Prints the generated MJCF.

The model, generated from assets/rpy6.urdf:
- the six links with the URDF's masses, CoMs and inertias (no link
  geometry: dynimp's arm has no colliders either), revolute joints with the
  URDF's viscous damping and dry friction (`damping`, `frictionloss`),
  no armature, gravity 9.81 m/s^2 along -z;
- the eraser pad (the URDF's 4 x 1 x 12 cm tool box, massless: link 6's
  inertial already includes it) and a fixed wall box whose face is the
  pad's contact face pushed 0.1 mm into the wall (10 N at dynimp's default
  wall of 1e5 N/m), the hold targets set so the actuators press 10 N
  along the wall's normal in equilibrium (K_p (ctrl - q0) = J^T F); the wall's contact is MuJoCo's direct stiffness and
  damping `solref = "-1e5 -300"` (dynimp's default 1e5 N/m, 300 N s/m);
- the start posture: the one dynimp's default run starts in (the first row
  of its trace.csv: `q1..q6`, read from a run folder with --q0-from, or
  from the pairs' first dynimp run);
- position actuators holding that posture (plus the press above) with dynimp's paper joint gains
  (kp, kd of scenarios/wipe_dynamic.toml) and gravity compensation
  (`gravcomp`), evaluated inside mj_step, so the loop stays bare C;
- dt = 1e-4 s (the scenario's physics.dt), integrator "Euler" (MuJoCo's
  semi-implicit Euler, the class of Rapier's multibody step).
"""

import argparse
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

URDF = os.path.join(os.path.dirname(__file__), "..", "assets", "rpy6.urdf")
DT_S = 1e-4  # physics.dt of the default scenario (s)
STEPS = 8000  # 0.8 s wipe / dt
GRAVITY = 9.81  # m/s^2
WALL_STIFFNESS = 1e5  # N/m, dynimp's default wall
WALL_DAMPING = 300.0  # N s/m, dynimp's default wall
PRESS_FORCE_N = 10.0  # the pad's press on the wall (N), the scenario's force_n
PRESS_DEPTH_M = PRESS_FORCE_N / WALL_STIFFNESS  # the pad's face inside the wall at the start (m)
# The paper joint gains of scenarios/wipe_dynamic.toml (N m/rad, N m s/rad).
KP = [2092.0, 10797.0, 4418.0, 273.0, 366.0, 147.0]
KD = [33.3, 171.8, 70.3, 4.35, 5.83, 2.34]
SCENARIO = "wipe_dynamic"


def rpy_to_quat(rpy):
    """URDF rpy (fixed axes x, y, z) -> MuJoCo quaternion (w, x, y, z)."""
    r, p, y = rpy
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def floats(text, default="0 0 0"):
    return [float(v) for v in (text or default).split()]


def fmt(values):
    return " ".join(repr(float(v)) for v in values)


def origin_attrs(elem):
    """pos/quat attributes of a URDF <origin> (or identity)."""
    if elem is None:
        return 'pos="0 0 0" quat="1 0 0 0"'
    pos = floats(elem.get("xyz"))
    quat = rpy_to_quat(floats(elem.get("rpy")))
    return f'pos="{fmt(pos)}" quat="{fmt(quat)}"'


def mjcf(q0=None, wall=None):
    """The MJCF text: the arm from the URDF, the pad, optionally the wall
    (`wall` = (centre, quat, half sizes)) and the posture `q0` as keyframe."""
    robot = ET.parse(URDF).getroot()
    links = {l.get("name"): l for l in robot.findall("link")}
    joints = robot.findall("joint")
    by_parent = {}
    for j in joints:
        by_parent.setdefault(j.find("parent").get("link"), []).append(j)

    body_xml = []

    def emit(link_name, depth):
        ind = "  " * depth
        for j in by_parent.get(link_name, []):
            child = j.find("child").get("link")
            link = links[child]
            body_xml.append(f'{ind}<body name="{child}" {origin_attrs(j.find("origin"))} gravcomp="1">')
            inertial = link.find("inertial")
            if inertial is not None:
                io = inertial.find("origin")
                i = inertial.find("inertia")
                full = [float(i.get(k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
                if any(floats(io.get("rpy"))):
                    sys.exit("mujoco_baseline: a rotated <inertial> origin is not supported")
                body_xml.append(
                    f'{ind}  <inertial pos="{fmt(floats(io.get("xyz")))}"'
                    f' mass="{inertial.find("mass").get("value")}" fullinertia="{fmt(full)}"/>'
                )
            if j.get("type") == "revolute":
                lim = j.find("limit")
                dyn = j.find("dynamics")
                body_xml.append(
                    f'{ind}  <joint name="{j.get("name")}" type="hinge" axis="{j.find("axis").get("xyz")}"'
                    f' range="{lim.get("lower")} {lim.get("upper")}" limited="false"'
                    f' damping="{dyn.get("damping")}" frictionloss="{dyn.get("friction")}"/>'
                )
            elif child == "tool":
                # The pad: the tool link's box, massless (link 6 carries it).
                box = link.find("visual")
                size = floats(box.find("geometry/box").get("size"))
                half = [s / 2 for s in size]
                body_xml.append(
                    f'{ind}  <inertial pos="0 0 0" mass="1e-9" diaginertia="1e-12 1e-12 1e-12"/>'
                )
                body_xml.append(
                    f'{ind}  <geom name="pad" type="box" {origin_attrs(box.find("origin"))}'
                    f' size="{fmt(half)}" mass="0" contype="1" conaffinity="2"/>'
                )
                body_xml.append(f'{ind}  <site name="tool" pos="0 0 0"/>')
            emit(child, depth + 1)
            body_xml.append(f"{ind}</body>")

    emit(robot.find("link").get("name"), 2)
    revolute = [j for j in joints if j.get("type") == "revolute"]
    actuators = "\n".join(
        f'    <position joint="{j.get("name")}" kp="{KP[k]}" kv="{KD[k]}"/>'
        for k, j in enumerate(revolute)
    )
    wall_xml = ""
    if wall is not None:
        centre, quat, half = wall
        wall_xml = (
            f'    <geom name="wall" type="box" pos="{fmt(centre)}" quat="{fmt(quat)}"'
            f' size="{fmt(half)}" contype="2" conaffinity="1"'
            f' solref="{-WALL_STIFFNESS} {-WALL_DAMPING}" condim="3"/>'
        )
    key = ""
    if q0 is not None:
        key = f'  <keyframe><key name="start" qpos="{fmt(q0)}" ctrl="{fmt(q0)}"/></keyframe>'
    return f"""<mujoco model="rpy6">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{DT_S}" gravity="0 0 {-GRAVITY}" integrator="Euler"/>
  <worldbody>
{wall_xml}
{chr(10).join(body_xml)}
  </worldbody>
  <actuator>
{actuators}
  </actuator>
{key}
</mujoco>
"""


def build(q0):
    """The compiled model and data at `q0`, the wall placed against the pad."""
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_string(mjcf(q0=q0))
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    site = m.site("tool").id
    p = d.site_xpos[site].copy()
    r = d.site_xmat[site].reshape(3, 3)  # columns: tool axes in world
    normal = r[:, 1]  # tool +y: the pad's outward normal, the pressing direction
    half = np.array([0.5, 0.05, 0.5])  # wall box half sizes along tool x, y, z (m)
    centre = p + normal * (half[1] - PRESS_DEPTH_M)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r.flatten())
    # Hold targets that press PRESS_FORCE_N along the normal in equilibrium:
    # the actuators' static torque K_p (ctrl - q) = J^T F, gravity compensated.
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jacp, None, site)
    ctrl = np.asarray(q0) + jacp.T @ (PRESS_FORCE_N * normal) / np.asarray(KP)
    m = mujoco.MjModel.from_xml_string(mjcf(q0=q0, wall=(centre, quat, half)))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.ctrl[:] = ctrl
    return m, d


def loop_seconds(q0, steps):
    """Seconds of `steps` MuJoCo steps from the start posture (the loop only)."""
    import mujoco

    m, d = build(q0)
    started = time.perf_counter()
    mujoco.mj_step(m, d, nstep=steps)
    elapsed = time.perf_counter() - started
    if d.ncon == 0:
        sys.exit("mujoco_baseline: the pad is not touching the wall at the end of the loop")
    return elapsed


def q0_from(run_dir):
    """The first row's q1..q6 (rad) of a dynimp run folder's trace.csv."""
    with open(os.path.join(run_dir, "trace.csv"), newline="") as f:
        row = next(csv.DictReader(f))
    return [float(row[f"q{i}"]) for i in range(1, 7)]


def dynimp_run(exe, out):
    """One default dynimp run into `out`; its summary's wall_time_s (s)."""
    if os.path.exists(out):
        shutil.rmtree(out)
    subprocess.run(
        [exe, "run", SCENARIO, "--no-plots", "--no-replay", "--quiet", "--out", out],
        check=True,
    )
    with open(os.path.join(out, "summary.json")) as f:
        return float(json.load(f)["wall_time_s"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    lp = sub.add_parser("loop")
    lp.add_argument("--steps", type=int, default=STEPS)
    lp.add_argument("--repeat", type=int, default=1)
    lp.add_argument("--q0-from", required=True, help="a dynimp run folder (its trace.csv)")
    pp = sub.add_parser("pairs")
    pp.add_argument("--pairs", type=int, default=7)
    pp.add_argument("--steps", type=int, default=STEPS)
    pp.add_argument("--dynimp", default="target/release/dynimp")
    sub.add_parser("mjcf")
    args = ap.parse_args()

    if args.cmd == "mjcf":
        print(mjcf())
    elif args.cmd == "loop":
        q0 = q0_from(args.q0_from)
        for _ in range(args.repeat):
            print(f"{loop_seconds(q0, args.steps):.6f}")
    else:
        import mujoco

        ratios = []
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            q0 = None
            for k in range(args.pairs):
                ours = dynimp_run(args.dynimp, out)
                if q0 is None:
                    q0 = q0_from(out)
                theirs = loop_seconds(q0, args.steps)
                ratios.append(ours / theirs)
                print(f"pair {k + 1}: dynimp {ours:.4f} s, mujoco {theirs:.4f} s, ratio {ours / theirs:.3f}")
        print(f"mujoco {mujoco.__version__}, {args.pairs} pairs, median ratio {statistics.median(ratios):.3f}")


if __name__ == "__main__":
    main()
