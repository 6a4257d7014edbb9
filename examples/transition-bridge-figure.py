#!/usr/bin/env python3
"""The transition onto a bridge (examples/transition-bridge.ini), with its ramp and denser sleepers,
with the ramp alone, and with neither: the envelope of rail deflection and of the sleeper-ballast
force along the track, the support under them, and the peak forces on each side of the transition.

    dati run examples/transition-bridge.ini --output.file=dense.h5
    dati run examples/transition-bridge.ini --zone.2.sleeper_spacing=0.55 --output.file=ramp.h5
    dati run examples/transition-bridge.ini --zone.2.sleeper_spacing=0.55 --zone.1.ramp_in=0 --output.file=step.h5
    python3 examples/transition-bridge-figure.py "ramp, denser sleepers=dense.h5" "10 m ramp=ramp.h5" \
        step=step.h5 [--png FIGURE.png]

Each run is LABEL=FILE (or FILE, labelled by its name).

The sleeper-ballast force at sleeper i is K_b,i (z_s - z_b) + C_b,i (z_s' - z_b') (positive in
compression), evaluated on the whole-track snapshots (output.snapshot_interval = 10: every 1 ms);
the velocities by central differences of the snapshots. K_b,i and C_b,i are /track/ballast_stiffness
and /track/ballast_damping where the file has them (the keys that vary), else the uniform values of
/input/effective_config. Needs h5py, numpy and (for the figure) matplotlib.
"""
import argparse
import configparser
import sys

import h5py
import numpy as np


def uniform_value(f, section, key):
    text = f["/input/effective_config"][()]
    text = text.decode() if isinstance(text, bytes) else text
    ini = configparser.ConfigParser(inline_comment_prefixes=("#",))
    ini.read_string(text)
    return float(ini[section][key])


def per_sleeper(f, key, sleepers):
    name = "/track/" + key.replace(".", "_")
    if name in f:
        return f[name][()]
    section, field = key.split(".")
    return np.full(sleepers, uniform_value(f, section, field))


def read_run(path):
    with h5py.File(path, "r") as f:
        x_rail = f["/track/x_rail"][()]
        x_sleeper = f["/track/x_sleeper"][()]
        n = len(x_sleeper)
        k_b = per_sleeper(f, "ballast.stiffness", n)
        c_b = per_sleeper(f, "ballast.damping", n)
        k_f = per_sleeper(f, "formation.stiffness", n)
        time = f["/snapshots/time"][()]
        z_s = f["/snapshots/sleeper"][()]
        z_b = f["/snapshots/ballast"][()]
        rail_max = f["/envelopes/max/rail"][()]
    relative = z_s - z_b
    rate = np.gradient(relative, time, axis=0)
    force = k_b * relative + c_b * rate
    return {
        "x_rail": x_rail,
        "x_sleeper": x_sleeper,
        "rail_max": rail_max,
        "force_max": force.max(axis=0),
        "k_b": k_b,
        "k_f": k_f,
    }


def peak(run, lo, hi, field="force_max", x="x_sleeper"):
    inside = (run[x] >= lo) & (run[x] <= hi)
    k = np.argmax(np.where(inside, run[field], -np.inf))
    return run[field][k], run[x][k]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="LABEL=FILE.h5 (or FILE.h5)")
    parser.add_argument("--png", default="transition-bridge.png")
    parser.add_argument("--start", type=float, default=80.0, help="m, the transition's start (zone.1.start)")
    parser.add_argument("--ramp-length", type=float, default=10.0, help="m, zone.1.ramp_in")
    args = parser.parse_args()
    runs = {}
    for item in args.runs:
        label, _, path = item.rpartition("=")
        runs[label or path] = read_run(path)
    s, r = args.start, args.ramp_length
    # Away from both ends and from where the car starts (its last wheel at 1.1 m, leading wheel at
    # 22.6 m) and stops (leading wheel at 124.8 m).
    regions = {
        "embankment (40 m to the transition)": (40.0, s),
        "transition (ramp)": (s, s + r),
        "bridge (to 20 m past the ramp)": (s + r, s + r + 20.0),
        "embankment far (40 to 60 m)": (40.0, 60.0),
        "bridge far (100 to 120 m)": (100.0, 120.0),
    }
    print("| region | run | peak sleeper-ballast force (kN) at x (m) | peak rail deflection (mm) at x (m) |")
    print("|---|---|---|---|")
    for region, (lo, hi) in regions.items():
        for name, run in runs.items():
            f, xf = peak(run, lo, hi)
            w, xw = peak(run, lo, hi, "rail_max", "x_rail")
            print(f"| {region} | {name} | {f / 1e3:.2f} at {xf:.2f} | {w * 1e3:.3f} at {xw:.2f} |")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not found: no figure", file=sys.stderr)
        return 0
    fig, axes = plt.subplots(3, 1, figsize=(9, 8.5), sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.6]})
    for name, run in runs.items():
        axes[0].plot(run["x_rail"], run["rail_max"] * 1e3, label=name, lw=1.2)
        axes[1].plot(run["x_sleeper"], run["force_max"] / 1e3, ".-", label=name, lw=0.8, ms=3)
        axes[2].plot(run["x_sleeper"], run["k_b"] / 1e6, label=f"ballast, {name}", lw=1.2)
    first = next(iter(runs))
    axes[2].plot(runs[first]["x_sleeper"], runs[first]["k_f"] / 1e6, "--", label=f"formation, {first}", lw=1.0)
    axes[0].set_ylabel("max rail deflection (mm)")
    axes[1].set_ylabel("max sleeper-ballast\nforce (kN)")
    axes[2].set_ylabel("stiffness (MN/m)")
    axes[2].set_yscale("log")
    axes[2].set_xlabel("x (m)")
    for ax in axes:
        ax.axvspan(s, s + r, color="0.9", zorder=0)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[0].set_title("ICE2 coach at 160 km/h from an embankment onto a bridge (support 4x stiffer)")
    # Where the sleepers are: a tick per sleeper of the first run under the stiffness.
    axes[2].plot(runs[first]["x_sleeper"], np.full(len(runs[first]["x_sleeper"]), 40.0), "|", color="0.4", ms=6,
                 label=f"sleepers, {first}")
    axes[0].set_xlim(30.0, 120.0)
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    print(f"figure: {args.png}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
