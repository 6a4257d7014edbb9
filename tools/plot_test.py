#!/usr/bin/python3
"""Test driver of tools/plot.

    /usr/bin/python3 tools/plot_test.py          (DATI_EXE=/path/to/dati: also plots real runs)

Builds synthetic dati result files with h5py, following docs/results-format.md (the layout
io/result_writer.cpp writes), runs tools/plot on them as a user would (the executable, through its
#!/usr/bin/python3 line) and checks: every expected figure is written and is a valid, non-trivial
PNG (or PDF / SVG) of the requested size; nothing else is written; the error exits (status 2, one
line on stderr naming the file, the dataset or the option). When the environment variable DATI_EXE
names a dati binary, it also runs a short dynamic and a static case and plots the real files.

Prints one line per check and closes with "N passed, M failed"; exit status 0 when none failed.
"""

import os
import shutil
import struct
import subprocess
import sys
import tempfile
import traceback

try:
    import h5py
    import numpy as np
except ImportError as missing:
    sys.stderr.write("plot_test: %s (%s): run it with /usr/bin/python3 (Debian's python3-h5py)\n"
                     % (missing, sys.executable))
    sys.exit(2)

HERE = os.path.dirname(os.path.abspath(__file__))
PLOT = os.path.join(HERE, "plot")

DYNAMIC_FIGURES = ["wheel_rail_force", "track_displacement", "rail_acceleration_velocity",
                   "support_forces", "envelope"]
STATIC_FIGURES = ["static_deflection"]

# A figure is 9 in wide (tools/plot); a PNG of dpi D is 9 D pixels wide, exactly.
FIGURE_WIDTH_IN = 9.0
# "Non-trivial": measured at dpi 100, an empty frame with title and labels is 11.6 kB (one panel)
# and 15.7 kB (two panels) as tools/plot's palette PNG; the figures with their curves are 20-110 kB.
# A floor of 1.3 x the empty frame fails an empty figure and passes every real one.
MIN_PNG_BYTES = {1: 15000, 2: 20000}  # by number of panels
TWO_PANELS = ("wheel_rail_force", "rail_acceleration_velocity")
# docs/images must stay small: <= 150 kB each at dpi ~100.
MAX_PNG_BYTES = 150000

PROBES = ("rail_midspan", "rail_support", "sleeper", "ballast")


# ----------------------------------------------------------------------------------------------
# Synthetic result files (docs/results-format.md)


class Case:
    """The synthetic track and train: a moving-load response on a Winkler-like track, smooth
    enough to look like a run and cheap to build (no solver)."""

    sleepers = 80
    spacing = 0.55                 # m
    elements_per_bay = 2
    offsets = np.array([0.0, 2.5, 19.0, 21.5])   # m behind the leading wheel
    speed = 44.444                 # m/s
    time_step = 5e-4               # s
    static_wheel_load = 97854.75   # N
    beta = 1.1                     # 1/m, (k / 4 EI)^(1/4) of the equivalent foundation
    winkler_k = 125e6 / 0.55       # N/m^2, series support stiffness per length

    def __init__(self):
        self.x_sleeper = np.arange(self.sleepers) * self.spacing
        self.x_rail = np.linspace(0.0, self.x_sleeper[-1],
                                  (self.sleepers - 1) * self.elements_per_bay + 1)
        self.probe_sleeper = (self.sleepers - 1) // 2
        self.probe_midspan_x = self.x_sleeper[self.probe_sleeper] + self.spacing / 2
        start = self.offsets[-1] + 2 * self.spacing            # last wheel two spacings in
        end = self.x_sleeper[-1] - 2 * self.spacing            # leading wheel stops before the end
        steps = int((end - start) / (self.speed * self.time_step))
        self.time = np.arange(steps + 1) * self.time_step
        self.wheel_x = start + self.speed * self.time[:, None] - self.offsets[None, :]
        # Contact force: static load with a sleeper-passing ripple (period = spacing).
        ripple = 0.03 * np.sin(2 * np.pi * self.wheel_x / self.spacing)
        self.contact_force = self.static_wheel_load * (1.0 + ripple)

    def rail(self, x):
        """m, rail deflection at x (array) for every step, superposed Hetényi lines."""
        d = np.abs(x[None, :, None] - self.wheel_x[:, None, :]) * self.beta
        line = np.exp(-d) * (np.cos(d) + np.sin(d))
        load = self.contact_force[:, None, :]
        return (load * self.beta / (2 * self.winkler_k) * line).sum(axis=2)


def write_text(group, name, text):
    group.create_dataset(name, data=text, dtype=h5py.string_dtype("utf-8"))


def write_synthetic(path, analysis="dynamic", status="completed", drop=(), unit_override=None):
    """Writes a result file. drop: paths (without the leading /) not to write; unit_override:
    (dataset path, unit) to write a wrong unit."""
    case = Case()
    with h5py.File(path, "w") as f:
        h5md = f.create_group("h5md")
        h5md.attrs["version"] = np.array([1, 1], dtype=np.int64)
        h5md.create_group("creator").attrs.update({"name": "dati", "version": "0.1.0"})
        h5md.create_group("author").attrs["name"] = "plot_test"
        run = f.create_group("run")
        steps = len(case.time) if analysis == "dynamic" else 0
        run.attrs.update({"status": status, "steps_written": np.int64(steps), "analysis": analysis,
                          "dofs": np.int64(598), "wheels": np.int64(4),
                          "vehicle_dofs": np.int64(10 if analysis == "dynamic" else 0),
                          "time_step": case.time_step if analysis == "dynamic" else 0.0,
                          "steps_planned": np.int64(max(steps - 1, 0)),
                          "static_wheel_load": case.static_wheel_load, "solver": "frontal"})
        if status == "failed":
            run.attrs["failure"] = "synthetic failure"
        provenance = f.create_group("provenance")
        provenance.attrs.update({"dati_version": "0.1.0", "git_commit": "synthetic",
                                 "hdf5_version": "1.10.8", "start_time": "2026-01-01T00:00:00Z"})
        write_text(provenance, "command_line", "dati run synthetic.ini")
        inputs = f.create_group("input")
        inputs.attrs["name"] = "/some/where/synthetic.ini"
        write_text(inputs, "text", "# synthetic input of tools/plot_test.py\n")
        write_text(inputs, "effective_config", "[analysis]\ntype = %s\n" % analysis)

        track = f.create_group("track")
        x_rail = track.create_dataset("x_rail", data=case.x_rail)
        x_sleeper = track.create_dataset("x_sleeper", data=case.x_sleeper)
        x_rail.attrs["unit"] = x_sleeper.attrs["unit"] = "m"
        x_rail.make_scale("x_rail")
        x_sleeper.make_scale("x_sleeper")
        track.attrs["probe_sleeper"] = np.int64(case.probe_sleeper)
        track.attrs["probe_midspan_x"] = case.probe_midspan_x

        def field(group, rail, sleeper, ballast):
            for name, values, scale in (("rail", rail, x_rail), ("sleeper", sleeper, x_sleeper),
                                        ("ballast", ballast, x_sleeper)):
                if "%s/%s" % (group.name.lstrip("/"), name) in drop:
                    continue
                data = group.create_dataset(name, data=values)
                data.attrs["unit"] = "m"
                data.dims[0].attach_scale(scale)

        if analysis == "static":
            rail = case.rail(case.x_rail)[0]
            seat = case.rail(case.x_sleeper)[0]
            field(f.create_group("static"), rail, 0.82 * seat, 0.3 * seat)
        else:
            write_dynamic(f, case, field, drop)
        maxima = f.create_group("maxima")
        maxima.attrs["static_wheel_load_N"] = case.static_wheel_load
        if unit_override is not None:
            f[unit_override[0]].attrs["unit"] = unit_override[1]


def write_dynamic(f, case, field, drop):
    rail_nodes = case.rail(case.x_rail)
    seats = case.rail(case.x_sleeper)
    rail_env, seat_env = rail_nodes, seats
    probe = case.probe_sleeper
    midspan = case.rail(np.array([case.probe_midspan_x]))[:, 0]
    support = seats[:, probe]
    sleeper = 0.82 * support
    ballast = 0.3 * support
    displacement = {"rail_midspan": midspan, "rail_support": support, "sleeper": sleeper,
                    "ballast": ballast}
    dt = case.time_step
    observables = f.create_group("observables")
    series = [("wheel_position", case.wheel_x, "m"), ("contact_force", case.contact_force, "N")]
    vehicle = np.zeros((len(case.time), 10))
    for name, unit in (("vehicle_displacement", "m | rad"), ("vehicle_velocity", "m/s | rad/s"),
                       ("vehicle_acceleration", "m/s^2 | rad/s^2")):
        series.append((name, vehicle, unit))
    for probe_name in PROBES:
        w = displacement[probe_name]
        v = np.gradient(w, dt)
        series += [(probe_name + "_displacement", w, "m"), (probe_name + "_velocity", v, "m/s"),
                   (probe_name + "_acceleration", np.gradient(v, dt), "m/s^2")]
    series += [("pad_force", 240e6 * (support - sleeper), "N"),
               ("ballast_force", 70e6 * (sleeper - ballast), "N")]
    step_data = time_data = None
    for name, value, unit in series:
        group = observables.create_group(name)
        if step_data is None:
            # The first observable owns step and time; the others hold hard links to them.
            step_data = group.create_dataset("step", data=np.arange(len(case.time), dtype=np.int64))
            time_data = group.create_dataset("time", data=case.time)
            time_data.attrs["unit"] = "s"
            time_data.make_scale("time")
        else:
            group["step"] = step_data
            group["time"] = time_data
        if name.startswith("vehicle_"):
            group.attrs["dof_names"] = ["dof %d" % i for i in range(10)]
        if "observables/%s/value" % name in drop:
            continue
        data = group.create_dataset("value", data=value, chunks=True, shuffle=True,
                                    compression="gzip", compression_opts=4, fletcher32=True)
        data.attrs["unit"] = unit
        data.dims[0].attach_scale(time_data)
    envelopes = f.create_group("envelopes")
    field(envelopes.create_group("max"), rail_env.max(axis=0), 0.82 * seat_env.max(axis=0),
          0.3 * seat_env.max(axis=0))
    field(envelopes.create_group("min"), rail_env.min(axis=0), 0.82 * seat_env.min(axis=0),
          0.3 * seat_env.min(axis=0))


# ----------------------------------------------------------------------------------------------
# Checks


def run_plot(*arguments):
    """Runs tools/plot (the executable: its #! line chooses the interpreter)."""
    return subprocess.run([PLOT] + [str(a) for a in arguments], capture_output=True, text=True,
                          timeout=300)


def png_size(path):
    """(width, height) of a PNG; raises AssertionError if the file is not one."""
    with open(path, "rb") as stream:
        head = stream.read(33)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "%s: not a PNG (signature %r)" % (path, head[:8])
    assert head[12:16] == b"IHDR", "%s: PNG without IHDR first" % path
    return struct.unpack(">II", head[16:24])


def check_pngs(directory, names, dpi=100, max_bytes=None):
    written = sorted(os.listdir(directory))
    expected = sorted(name + ".png" for name in names)
    assert written == expected, "wrote %s, expected %s" % (written, expected)
    for name in expected:
        path = os.path.join(directory, name)
        width, height = png_size(path)
        assert width == round(FIGURE_WIDTH_IN * dpi), "%s: %d px wide at dpi %d" % (name, width, dpi)
        assert height >= 0.4 * width, "%s: %d x %d px" % (name, width, height)
        size = os.path.getsize(path)
        floor = MIN_PNG_BYTES[2 if name[:-4] in TWO_PANELS else 1] * (dpi / 100.0) ** 2
        assert size >= floor, "%s: only %d bytes (floor %d)" % (name, size, floor)
        if max_bytes is not None:
            assert size <= max_bytes, "%s: %d bytes > %d" % (name, size, max_bytes)


def check_error(result, *needles):
    assert result.returncode == 2, "exit %d, expected 2; stderr: %s" % (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, "expected one line on stderr, got %r" % result.stderr
    for needle in needles:
        assert needle in lines[0], "stderr %r does not mention %r" % (lines[0], needle)


class Tests:
    def __init__(self, work):
        self.work = work
        self.dynamic = os.path.join(work, "dynamic.h5")
        self.static = os.path.join(work, "static.h5")
        write_synthetic(self.dynamic)
        write_synthetic(self.static, analysis="static")

    def out(self, name):
        path = os.path.join(self.work, "out-" + name)
        shutil.rmtree(path, ignore_errors=True)
        return path

    def test_dynamic_figures(self):
        out = self.out("dynamic")
        result = run_plot(self.dynamic, "-o", out)
        assert result.returncode == 0, result.stderr
        check_pngs(out, DYNAMIC_FIGURES, max_bytes=MAX_PNG_BYTES)
        printed = result.stdout.split()
        for name in DYNAMIC_FIGURES:
            assert os.path.join(out, name + ".png") in printed, "%s not printed: %s" % (name, printed)

    def test_static_figure_and_note(self):
        out = self.out("static")
        result = run_plot(self.static, "-o", out)
        assert result.returncode == 0, result.stderr
        check_pngs(out, STATIC_FIGURES, max_bytes=MAX_PNG_BYTES)
        assert "time plots skipped" in result.stdout, result.stdout

    def test_only(self):
        out = self.out("only")
        result = run_plot(self.dynamic, "-o", out, "--only", "support_forces,wheel_rail_force")
        assert result.returncode == 0, result.stderr
        check_pngs(out, ["support_forces", "wheel_rail_force"])

    def test_dpi(self):
        out = self.out("dpi")
        result = run_plot(self.dynamic, "-o", out, "--dpi", "60", "--only", "envelope")
        assert result.returncode == 0, result.stderr
        check_pngs(out, ["envelope"], dpi=60)

    def test_pdf_and_svg(self):
        for fmt, magic in (("pdf", b"%PDF-"), ("svg", b"<svg")):
            out = self.out(fmt)
            result = run_plot(self.dynamic, "-o", out, "--format", fmt, "--only",
                              "track_displacement,rail_acceleration_velocity")
            assert result.returncode == 0, result.stderr
            written = sorted(os.listdir(out))
            assert written == ["rail_acceleration_velocity." + fmt, "track_displacement." + fmt], written
            for name in written:
                with open(os.path.join(out, name), "rb") as stream:
                    head = stream.read(4096)
                assert magic in head, "%s: no %r in its first 4 kB" % (name, magic)

    def test_time_range(self):
        out = self.out("range")
        result = run_plot(self.dynamic, "-o", out, "--time-range", "0.1,0.2")
        assert result.returncode == 0, result.stderr
        check_pngs(out, DYNAMIC_FIGURES)
        check_error(run_plot(self.dynamic, "-o", out, "--time-range", "0.2,0.1"), "T1")

    def test_interrupted_run_is_plotted_with_its_status(self):
        path = os.path.join(self.work, "interrupted.h5")
        write_synthetic(path, status="interrupted")
        out = self.out("interrupted")
        result = run_plot(path, "-o", out)
        assert result.returncode == 0, result.stderr
        check_pngs(out, DYNAMIC_FIGURES)
        assert "interrupted" in result.stdout, result.stdout

    def test_help(self):
        result = run_plot("--help")
        assert result.returncode == 0, result.stderr
        for word in ("usage", "--dpi", "--format", "--only", "-o"):
            assert word in result.stdout, "--help lacks %r" % word

    def test_error_missing_file(self):
        missing = os.path.join(self.work, "nowhere.h5")
        check_error(run_plot(missing, "-o", self.out("e1")), missing, "no such file")
        assert not os.path.exists(self.out("e1"))

    def test_error_not_hdf5(self):
        path = os.path.join(self.work, "text.h5")
        with open(path, "w") as stream:
            stream.write("not HDF5\n" * 100)
        check_error(run_plot(path, "-o", self.out("e2")), path, "not an HDF5 file")

    def test_error_not_a_dati_result(self):
        path = os.path.join(self.work, "other.h5")
        with h5py.File(path, "w") as f:
            f["data"] = np.arange(10.0)
        check_error(run_plot(path, "-o", self.out("e3")), path, "not a dati result")

    def test_error_missing_dataset_names_it(self):
        path = os.path.join(self.work, "no_pad.h5")
        write_synthetic(path, drop=("observables/pad_force/value",))
        out = self.out("e4")
        check_error(run_plot(path, "-o", out), "/observables/pad_force/value", "support_forces")
        assert not os.path.exists(out), "an error must leave OUTDIR untouched"
        # The other figures are still drawable.
        result = run_plot(path, "-o", out, "--only", "envelope")
        assert result.returncode == 0, result.stderr

    def test_error_missing_envelope_names_it(self):
        path = os.path.join(self.work, "no_envelope.h5")
        write_synthetic(path, drop=("envelopes/min/ballast",))
        check_error(run_plot(path, "-o", self.out("e5")), "/envelopes/min/ballast", "envelope")

    def test_error_wrong_unit(self):
        path = os.path.join(self.work, "mm.h5")
        write_synthetic(path, unit_override=("observables/sleeper_displacement/value", "mm"))
        check_error(run_plot(path, "-o", self.out("e6")), "sleeper_displacement", "'mm'")

    def test_error_truncated_file(self):
        # What a kill during a write can leave: the HDF5 signature, then nothing usable.
        path = os.path.join(self.work, "truncated.h5")
        with open(self.dynamic, "rb") as source, open(path, "wb") as target:
            target.write(source.read(os.path.getsize(self.dynamic) // 3))
        check_error(run_plot(path, "-o", self.out("e9")), path)

    def test_error_bad_options(self):
        out = self.out("e7")
        check_error(run_plot(self.dynamic, "-o", out, "--only", "bogus"), "bogus")
        check_error(run_plot(self.dynamic, "-o", out, "--format", "jpg"), "jpg")
        check_error(run_plot(self.dynamic, "-o", out, "--dpi", "ten"), "ten")
        check_error(run_plot(self.dynamic, "-o", out, "--only", "static_deflection"),
                    "static_deflection", "dynamic result")
        check_error(run_plot(self.static, "-o", out, "--only", "envelope"), "envelope", "static result")
        assert not os.path.exists(out)

    def test_error_run_that_never_began(self):
        path = os.path.join(self.work, "failed_early.h5")
        write_synthetic(path, status="failed")
        with h5py.File(path, "a") as f:
            del f["run"].attrs["analysis"]
        check_error(run_plot(path, "-o", self.out("e8")), "analysis", "synthetic failure")

    def test_real_dati_runs(self):
        exe = os.environ.get("DATI_EXE")
        if not exe:
            print("  (DATI_EXE not set: real runs not plotted)")
            return
        # 0.1 s at 160 km/h: 4.4 m of travel, enough for the steady-state panel of Fig. 5.
        dynamic = os.path.join(self.work, "real-dynamic.h5")
        static = os.path.join(self.work, "real-static.h5")
        for arguments in (["--output.file=" + dynamic, "--time.duration=0.1"],
                          ["--output.file=" + static, "--analysis.type=static"]):
            run = subprocess.run([exe, "run", "--quiet"] + arguments, capture_output=True, text=True,
                                 timeout=300)
            assert run.returncode == 0, "dati run %s: exit %d: %s" % (arguments, run.returncode,
                                                                     run.stderr.strip())
        out = self.out("real-dynamic")
        result = run_plot(dynamic, "-o", out)
        assert result.returncode == 0, result.stderr
        check_pngs(out, DYNAMIC_FIGURES, max_bytes=MAX_PNG_BYTES)
        out = self.out("real-static")
        result = run_plot(static, "-o", out)
        assert result.returncode == 0, result.stderr
        check_pngs(out, STATIC_FIGURES, max_bytes=MAX_PNG_BYTES)


def main():
    passed = failed = 0
    with tempfile.TemporaryDirectory(prefix="dati-plot-test-") as work:
        tests = Tests(work)
        for name in sorted(n for n in dir(tests) if n.startswith("test_")):
            try:
                getattr(tests, name)()
            except Exception:  # an assertion or anything unexpected: report and go on
                failed += 1
                print("FAIL %s" % name)
                print("  " + traceback.format_exc().strip().replace("\n", "\n  "))
            else:
                passed += 1
                print("ok   %s" % name)
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
