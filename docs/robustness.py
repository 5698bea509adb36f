"""The robustness study's table and figure (README, "Robustness of the tracking controller").

    python -m system campaign tracking --runs 200 --seed 2026 --workers 2 --stop-time 5 --out out/robustness \\
        --vary "controller.base.mass=scale(uniform(0.9,1.1))" ...   (the command in the README)
    python docs/robustness.py out/robustness/campaign.csv [--figure PNG]

Prints the README's table in Markdown: the nominal model's values (from a 5 s `tracking` run made
here, on the FMUs in fmus/), then the median, 95th percentile and worst of the campaign's successful
runs. Writes the histograms to `--figure` (default: robustness.png beside the table; the README's
picture is docs/robustness.png, written only when asked for by name).
"""
import argparse
import csv
from pathlib import Path

import numpy as np

# (campaign.csv column, scale, row label, unit, histogram label, colour)
ROWS = (("position_error_at_5s_mm", 1.0, "object position error", " mm", "object position error at t = 5 s [mm]",
         "tab:blue"),
        ("error_at_5s.theta", 1e3, "object attitude error", " mrad", "object attitude error at t = 5 s [mrad]",
         "tab:green"),
        ("internal_force_at_5s_N", 1.0, "internal force abs(F_I)", " N", "internal force |F_I| at t = 5 s [N]",
         "tab:red"),
        ("object_error_vs_analysis_percent_e0", 1.0, "transient error vs the analysis (% of e0)", "",
         "transient error vs the analysis [% of e0]", "tab:purple"))


def read(table):
    """{column: values of the successful runs}, and the number of runs in the table."""
    with open(table) as stream:
        rows = list(csv.DictReader(stream))
    ok = [r for r in rows if r["status"] == "ok"]
    return {name: np.array([float(r[name]) for r in ok]) for name, *_ in ROWS}, len(ok), len(rows)


def nominal():
    """The four quantities of the nominal model: `tracking` for 5 s, the controller's model exact."""
    import system
    metrics = system.run(system.load_system("tracking"), stop_time=5.0).summary["metrics"]
    flat = {"position_error_at_5s_mm": metrics["position_error_at_5s_mm"],
            "error_at_5s.theta": metrics["error_at_5s"]["theta"],
            "internal_force_at_5s_N": metrics["internal_force_at_5s_N"],
            "object_error_vs_analysis_percent_e0": metrics["object_error_vs_analysis_percent_e0"]}
    return flat


def _cell(value, unit):
    text = f"{value:.2f}" if abs(value) >= 0.01 else f"{value:.2g}"
    return text + unit


def table(values, ok, total, reference):
    """The Markdown table."""
    lines = [f"| at t = 5 s, {ok} of {total} runs | nominal model | median | 95th percentile | worst |",
             "|---|---|---|---|---|"]
    for name, scale, label, unit, *_ in ROWS:
        v = scale * values[name]
        cells = [_cell(scale * reference[name], unit)]
        cells += [_cell(q, unit) for q in (np.median(v), np.percentile(v, 95), v.max())]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def figure(values, ok, reference, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(ROWS), figsize=(17, 3.4))
    for ax, (name, scale, _, _, label, color) in zip(axes, ROWS):
        ax.hist(scale * values[name], bins=30, color=color)
        ax.axvline(scale * reference[name], color="k", ls="--", label="nominal model")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"tracking, {ok} runs, controller masses and inertias each scaled by uniform(0.9, 1.1)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", type=Path, help="the campaign's campaign.csv")
    parser.add_argument("--figure", type=Path, help="histograms to write (default: robustness.png beside the table)")
    args = parser.parse_args(argv)
    values, ok, total = read(args.table)
    reference = nominal()
    print(table(values, ok, total, reference))
    path = args.figure or args.table.parent / "robustness.png"
    figure(values, ok, reference, path)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
