#!/usr/bin/env python3
"""The paper's single-irregularity study (docs/validation.md): examples/paper-vshape.ini run
against the smooth rail (the same input with depth 0), then the sensitivity to the V's depth, length,
placement and the time step. Prints the Markdown tables of docs/validation.md.

    python3 examples/paper-vshape-study.py [path/to/dati] [work-directory]

dati defaults to ./build/dati; the runs' files (HDF5 results, JSON summaries) go to the work directory
(default: a fresh temporary directory, removed at the end). Python 3 standard library only.
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
INPUT = os.path.join(HERE, "paper-vshape.ini")

# The paper's increases (section 7.2), %.
PAPER = {
    "displacement": 117,
    "acceleration": 987,
    "velocity": 414,
    "wheel_rail": 198,
    "rail_sleeper": 243,
    "sleeper_ballast": 210,
}


def run(dati, work, name, overrides):
    summary = os.path.join(work, name + ".json")
    command = [dati, "run", INPUT, "--quiet", "--output.file=" + os.path.join(work, name + ".h5"),
               "--output.summary=" + summary] + ["--" + o for o in overrides]
    subprocess.run(command, check=True)
    with open(summary) as f:
        return json.load(f)["max"]


def quantities(m):
    """The compared maxima (SI) from a summary's "max" block."""
    return {
        "displacement_midspan": m["rail_midspan"]["displacement_m"],
        "displacement_support": m["rail_support"]["displacement_m"],
        "velocity_midspan": m["rail_midspan"]["velocity_m_s"],
        "velocity_support": m["rail_support"]["velocity_m_s"],
        "acceleration_midspan": m["rail_midspan"]["acceleration_m_s2"],
        "acceleration_support": m["rail_support"]["acceleration_m_s2"],
        "wheel_rail": m["wheel_rail_force_N"]["max"],
        "rail_sleeper": m["rail_sleeper_force_N"],
        "sleeper_ballast": m["sleeper_ballast_force_N"],
    }


def increase(v, smooth, key):
    return 100.0 * (v[key] / smooth[key] - 1.0)


def main():
    dati = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.getcwd(), "build", "dati")
    keep = len(sys.argv) > 2
    work = sys.argv[2] if keep else tempfile.mkdtemp(prefix="dati-vshape-")
    os.makedirs(work, exist_ok=True)

    # --- The study: the V against the smooth rail, same input, same step.
    smooth = quantities(run(dati, work, "smooth", ["irregularity.1.depth=0"]))
    vshape = quantities(run(dati, work, "vshape", []))
    rows = [
        ("Rail displacement, mid-span (mm)", "displacement_midspan", 1e3, "displacement"),
        ("Rail displacement, over the sleeper (mm)", "displacement_support", 1e3, "displacement"),
        ("Rail acceleration, mid-span (g)", "acceleration_midspan", 1 / 9.81, "acceleration"),
        ("Rail acceleration, over the sleeper (g)", "acceleration_support", 1 / 9.81, "acceleration"),
        ("Rail velocity, mid-span (cm/s)", "velocity_midspan", 1e2, "velocity"),
        ("Rail velocity, over the sleeper (cm/s)", "velocity_support", 1e2, "velocity"),
        ("Wheel-rail force (kN)", "wheel_rail", 1e-3, "wheel_rail"),
        ("Rail-sleeper force (kN)", "rail_sleeper", 1e-3, "rail_sleeper"),
        ("Sleeper-ballast force (kN)", "sleeper_ballast", 1e-3, "sleeper_ballast"),
    ]
    print("| maximum | smooth | V-shape | our increase | paper's increase |")
    print("|---|---|---|---|---|")
    for label, key, scale, paper in rows:
        print("| %s | %.4g | %.4g | %+.0f %% | +%d %% |" % (label, smooth[key] * scale, vshape[key] * scale,
                                                           increase(vshape, smooth, key), PAPER[paper]))

    # --- Sensitivity: each case against the smooth run with the same time step.
    def case_row(label, overrides, reference):
        v = quantities(run(dati, work, "case", overrides))
        cells = [increase(v, reference, k) for k in ("displacement_midspan", "acceleration_midspan",
                                                      "velocity_midspan", "wheel_rail", "rail_sleeper",
                                                      "sleeper_ballast")]
        print("| %s | %.1f | " % (label, v["wheel_rail"] * 1e-3) + " | ".join("%+.0f %%" % c for c in cells) + " |")

    print()
    print("| case | wheel-rail force (kN) | rail displacement | rail acceleration | rail velocity | "
          "wheel-rail force | rail-sleeper force | sleeper-ballast force |")
    print("|---|---|---|---|---|---|---|---|")
    for depth in ("0.5e-3", "1e-3", "2e-3", "3e-3"):
        case_row("depth %g mm, length 0.6 m" % (float(depth) * 1e3), ["irregularity.1.depth=" + depth], smooth)
    for length, start in (("0.3", "26.8"), ("1.0", "26.45"), ("2.0", "25.95")):
        case_row("depth 2 mm, length %s m" % length,
                 ["irregularity.1.length=" + length, "irregularity.1.start=" + start], smooth)
    # The V's bottom at mid-bay (x = 27.225 m) instead of over the middle sleeper.
    case_row("depth 2 mm, length 0.6 m, bottom at mid-bay", ["irregularity.1.start=26.925"], smooth)
    # The time step: each V run against the smooth run with the same step.
    for step in ("1e-4", "1e-5"):
        reference = quantities(run(dati, work, "smooth-" + step, ["irregularity.1.depth=0", "time.step=" + step]))
        case_row("depth 2 mm, length 0.6 m, time step %s s" % step, ["time.step=" + step], reference)

    if not keep:
        for name in os.listdir(work):
            os.remove(os.path.join(work, name))
        os.rmdir(work)


if __name__ == "__main__":
    main()
