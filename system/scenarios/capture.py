"""Scenario `capture` (Wang): metrics of the three phases, plots, and an animation (GIF) of robot and object.

Sees only recorded data (no `components` import). Variants `--case 1..4` start the robot
in a configuration that needs that retreat case of Wang's sec. 4.1 (object pose relative
to the base; the object is placed `DEST_OFFSET` away from where it starts):
  1  the object outside the robot's hull, Gamma too close: a separating line's normal;
  2  the object (turned 90 deg) partly inside the hull between the open arms: an exit edge, eq. (6);
  3  the object wholly inside the hull, the arms open: eqs. (7) and (8);
  4  the object wholly inside, the hands curled in front of it: joint changes first, then case 3.
The drawing uses the Wang robot of this project (below) and is checked against the recorded
end-effector positions; the arms are left out if they differ.
"""
import math

import numpy as np

MOUNTS = ((-0.6, 0.5), (0.6, 0.5))      # shoulders in the base frame, m (components.interfaces.WANG_ROBOT)
LINKS = (0.5, 0.4)                      # link lengths, m
BASE_BOX = (2.0, 1.0)                   # base rectangle, m
OBJECT_BOX = (1.2, 0.24)                # object outline, m (WANG_OBJECT)
PHASE_NAMES = {0: "not started", 1: "alignment", 2: "acquisition", 3: "task", 4: "done", -1: "aborted"}
DEST_OFFSET = (1.5, 1.0, 0.5)           # object destination minus its start (x, y in I; theta), m, rad
SPREAD = (2.15, -0.55, math.pi - 2.15, 0.55)   # arms open (arm1 q1, q2, arm2 q1, q2), rad
CURL = (2.15, -1.6, math.pi - 2.15, 1.6)       # hands curled in
# case: (base pose in I, joint angles, object pose in the base frame, stop time s)
CASES = {1: ((0.0, -1.55, 0.3), (1.65, -0.1, 1.45, 0.1), (0.0, 1.75, -0.3), 90.0),
         2: ((0.0, 0.0, 0.4), SPREAD, (0.0, 1.25, math.pi / 2), 110.0),
         3: ((0.0, 0.0, -0.4), SPREAD, (0.0, 0.78, 0.15), 95.0),
         4: ((0.0, 0.0, 0.3), CURL, (0.0, 0.75, 0.0), 105.0)}


def _place(base, rel):
    c, s = math.cos(base[2]), math.sin(base[2])
    return (base[0] + c * rel[0] - s * rel[1], base[1] + s * rel[0] + c * rel[1], base[2] + rel[2])


def case_parameters(case):
    """Bindings of one case: the plant's initial state and the supervisor's destination."""
    base, q, rel, _ = CASES[case]
    obj = _place(base, rel)
    p = {"plant.base.x0": base[0], "plant.base.y0": base[1], "plant.base.theta0": base[2],
         "plant.object.x0": obj[0], "plant.object.y0": obj[1], "plant.object.theta0": obj[2]}
    p.update({f"plant.arm{a}.q{k}_0": q[2 * (a - 1) + k - 1] for a in (1, 2) for k in (1, 2)})
    p.update({f"supervisor.dest.{c}": obj[i] + DEST_OFFSET[i] for i, c in enumerate(("x", "y", "theta"))})
    return p


variants = {case: {"parameters": case_parameters(case), "stop_time": CASES[case][3]} for case in CASES}


def _first(mask):
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def phase_times(data):
    """Time at which each phase was first entered (s)."""
    phase = data["supervisor.phase"]
    return {PHASE_NAMES[p]: float(data["time"][_first(phase == p)]) for p in (1, 2, 3, 4, -1)
            if _first(phase == p) is not None}


def metrics(data):
    """summary.json metrics: phases, clearance before the grasp, final approach, placement, rest."""
    t, grasped = data["time"], data["plant.grasped"] > 0.5
    ig = _first(grasped)
    before = slice(1, ig if ig is not None else len(t))
    approach = np.flatnonzero((data["supervisor.phase"] == 2) & ~grasped)
    dp = np.column_stack((data["supervisor.approach.dp1"], data["supervisor.approach.dp2"]))
    final = {k: float(data[f"supervisor.task.d{k}"][-1]) for k in ("x", "y", "theta")}
    speeds = np.abs(np.column_stack([data[f"plant.base.{k}"] for k in ("vx", "vy", "omega")]
                                    + [data[f"plant.arm{a}.qd{k}"] for a in (1, 2) for k in (1, 2)]))
    return {"final_phase": int(data["supervisor.phase"][-1]), "retreat_case": int(data["supervisor.retreat.case"][-1]),
            "phase_times_s": phase_times(data),
            "grasp_time_s": None if ig is None else float(t[ig]),
            "min_clearance_before_grasp_m": float(np.min(data["supervisor.clearance"][before])),
            "final_approach_monotone": bool(approach.size > 2 and np.all(np.diff(dp[approach[1:]], axis=0) < 0)),
            "dp_at_grasp_m": None if ig is None else dp[ig].tolist(),
            "object_position_error_m": math.hypot(final["x"], final["y"]),
            "object_attitude_error_rad": abs(final["theta"]),
            "final_clearance_m": float(data["supervisor.clearance"][-1]),
            "final_max_rate": float(np.max(speeds[-1]))}


def summarize(results, out_dir):
    summary = metrics(results)
    if out_dir is not None:
        plot_phases(results, out_dir / "phases.png")
        animate(results, out_dir / "capture.gif")
    return summary


def plot_phases(data, path):
    """Phase and maneuver, clearance, heading deviation ||dn|| and grip deviations ||dp_i|| against time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = data["time"]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].step(t, data["supervisor.phase"], where="post", label="phase")
    ax[0].step(t, data["supervisor.maneuver"], where="post", label="maneuver", alpha=0.6)
    ax[0].step(t, data["plant.grasped"], where="post", label="grasped", alpha=0.6)
    ax[1].plot(t, data["supervisor.clearance"])
    ax[1].set_ylabel("robot-object\ndistance (m)")
    ax[2].plot(t, data["supervisor.approach.dn"])
    ax[2].set_ylabel("||dn||")
    for a in (1, 2):
        ax[3].semilogy(t, np.maximum(data[f"supervisor.approach.dp{a}"], 1e-6), label=f"||dp{a}||")
    ax[3].set_ylabel("m")
    ax[3].set_xlabel("time (s)")
    for axis in (ax[0], ax[3]):
        axis.legend(loc="upper right")
    for axis in ax:
        axis.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _robot_lines(data, i):
    """Base outline and the two arms (joint points) in I at row i; None for the arms if they disagree
    with the recorded end-effectors (another robot geometry)."""
    x, y, th = (float(data[f"plant.base.{k}"][i]) for k in ("x", "y", "theta"))
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    w, h = BASE_BOX
    box = (np.array([(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2), (-w / 2, -h / 2)]) @ R.T
           + (x, y))
    arms = []
    for a, mount in zip((1, 2), MOUNTS):
        phi, p = th, np.array((x, y)) + R @ mount
        points = [p]
        for k, length in enumerate(LINKS, start=1):
            phi += float(data[f"plant.arm{a}.q{k}"][i])
            p = p + length * np.array((math.cos(phi), math.sin(phi)))
            points.append(p)
        if math.hypot(p[0] - data[f"plant.ee{a}.x"][i], p[1] - data[f"plant.ee{a}.y"][i]) > 1e-6:
            return box, None
        arms.append(np.array(points))
    return box, arms


def _object_outline(data, i):
    x, y, th = (float(data[f"plant.object.{k}"][i]) for k in ("x", "y", "theta"))
    w, h = OBJECT_BOX
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    corners = np.array([(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2), (-w / 2, -h / 2)])
    return corners @ R.T + (x, y)


def animate(data, path, frames=80):
    """GIF of robot and object, `frames` frames evenly spaced in time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    rows = np.linspace(0, len(data["time"]) - 1, frames).astype(int)
    xs = np.concatenate([data["plant.base.x"], data["plant.object.x"]])
    ys = np.concatenate([data["plant.base.y"], data["plant.object.y"]])
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.set_aspect("equal")
    ax.set_xlim(xs.min() - 2.0, xs.max() + 2.0)
    ax.set_ylim(ys.min() - 2.0, ys.max() + 2.0)
    base_line, = ax.plot([], [], "k-")
    arm_lines = [ax.plot([], [], "o-", color=c, ms=3)[0] for c in ("tab:blue", "tab:orange")]
    object_line, = ax.plot([], [], "g-")
    label = ax.text(0.02, 0.96, "", transform=ax.transAxes)

    def draw(i):
        box, arms = _robot_lines(data, i)
        base_line.set_data(box[:, 0], box[:, 1])
        for line, arm in zip(arm_lines, arms or [np.zeros((0, 2))] * 2):
            line.set_data(arm[:, 0], arm[:, 1])
        outline = _object_outline(data, i)
        object_line.set_data(outline[:, 0], outline[:, 1])
        phase = int(data["supervisor.phase"][i])
        label.set_text(f"t = {data['time'][i]:.1f} s, phase {phase} ({PHASE_NAMES.get(phase, '?')})")
        return [base_line, *arm_lines, object_line, label]

    FuncAnimation(fig, draw, frames=rows, blit=True).save(path, writer=PillowWriter(fps=10))
    plt.close(fig)
