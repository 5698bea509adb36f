"""Draw docs/robot3d.png: DualArmPlant3D's default robot holding its object, at its initial grasp (README).

    python docs/robot3d.py docs/robot3d.png

The picture comes from the plant's own model (the URDF, the inverse kinematics of the grasped start): the base box,
each arm as the chain of its joint origins out to the tool point, the joint axes, the tool frames and the object box
with its grip frames.
"""
import sys
from itertools import product
from pathlib import Path

import matplotlib
import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from components.interfaces import plant3d_inputs  # noqa: E402
from components.spatial.parameters import default_signals  # noqa: E402
from components.spatial.plant import DualArmPlant3DModel  # noqa: E402

BOX_EDGES = [(a, b) for a, b in product(range(8), range(8)) if a < b and bin(a ^ b).count("1") == 1]


def box(ax, placement, size, color):
    """The 12 edges of a box of extents `size` centred on `placement`."""
    corners = np.array([[(i >> k & 1) - 0.5 for k in range(3)] for i in range(8)]) * size
    world = (placement.rotation @ corners.T).T + placement.translation
    for a, b in BOX_EDGES:
        ax.plot(*world[[a, b]].T, color=color, lw=1.2)


def axes_of(ax, placement, length=0.15):
    for k, color in enumerate(("tab:red", "tab:green", "tab:blue")):
        ax.plot(*np.stack((placement.translation, placement.translation + length * placement.rotation[:, k])).T,
                color=color, lw=1.5)


def draw(ax, plant, signals, elev, azim, title, hidden=None):
    model, data, lay = plant.model, plant.data, plant.layout
    box(ax, data.oMi[1], np.array([1.4, 1.6, 1.4]), "0.3")
    for a, (arm_v, ee) in enumerate(zip(lay.arm_v, lay.ee_frames), start=1):
        joints = [model.idx_vs.tolist().index(i) for i in range(arm_v.start, arm_v.stop)]
        points = np.array([data.oMi[j].translation for j in joints] + [data.oMf[ee].translation])
        ax.plot(*points.T, "o-", color=("tab:blue", "tab:orange")[a - 1], lw=3, ms=4, label=f"arm {a}")
        axes_of(ax, data.oMf[ee])
    size = np.array([signals[f"object.size.{c}"] for c in "xyz"])
    box(ax, data.oMi[lay.object_joint], size, "tab:purple")
    for grip in lay.grip_frames:
        axes_of(ax, data.oMf[grip], 0.1)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", xlim=(-0.8, 2.6), ylim=(-1.7, 1.7), zlim=(-1.0, 1.4))
    ax.set_box_aspect((3.4, 3.4, 2.4))
    ax.set_proj_type("ortho")
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(title, fontsize=9)
    if hidden:   # the axis seen end-on
        getattr(ax, f"set_{hidden}ticks")([])
        getattr(ax, f"set_{hidden}label")("")


def main(figure):
    signals = default_signals()
    signals.update({p.name: p.start for p in plant3d_inputs()})
    plant = DualArmPlant3DModel.from_parameters(signals)
    pin.framesForwardKinematics(plant.model, plant.data, plant.q)
    fig = plt.figure(figsize=(15, 5.2))
    draw(fig.add_subplot(1, 3, 1, projection="3d"), plant, signals, 20, -40, "oblique")
    draw(fig.add_subplot(1, 3, 2, projection="3d"), plant, signals, 90, -90, "from above", "z")
    draw(fig.add_subplot(1, 3, 3, projection="3d"), plant, signals, 0, -90, "from the side (from -y)", "y")
    fig.axes[0].legend(loc="upper left")
    fig.suptitle("DualArmPlant3D default: 1000 kg servicer, two 7-joint arms (elbows up), a 50 kg box held at its ends; "
                 "tool and grip frames: x red, y green, z blue", fontsize=10)
    plt.tight_layout()
    plt.savefig(figure, dpi=100)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/robot3d.png")
