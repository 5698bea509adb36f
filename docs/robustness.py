"""Draw docs/robustness.png from the robustness campaign's table (README, "Robustness of the tracking controller").

    python -m system campaign tracking --runs 200 --seed 2026 --stop-time 5 --out out/robustness \
        --vary "controller.base.mass=scale(uniform(0.9,1.1))" ...   (the command in the README)
    python docs/robustness.py out/robustness/campaign.csv docs/robustness.png
"""
import csv
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = (("position_error_at_5s_mm", 1.0, "object position error at t = 5 s [mm]", "tab:blue"),
          ("error_at_5s.theta", 1e3, "object attitude error at t = 5 s [mrad]", "tab:green"),
          ("internal_force_at_5s_N", 1.0, "internal force |F_I| at t = 5 s [N]", "tab:red"))


def main(table, figure, nominal=(0.0698, 1.236e-3, 0.1435)):
    rows = [r for r in csv.DictReader(open(table)) if r["status"] == "ok"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    for ax, (name, scale, label, color), reference in zip(axes, PANELS, nominal):
        ax.hist(scale * np.array([float(r[name]) for r in rows]), bins=30, color=color)
        ax.axvline(reference, color="k", ls="--", label="nominal model (measured)")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"tracking, {len(rows)} runs, controller masses and inertias each scaled by uniform(0.9, 1.1)")
    fig.tight_layout()
    fig.savefig(figure, dpi=100)


if __name__ == "__main__":
    main(*sys.argv[1:3])
