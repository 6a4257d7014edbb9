#!/usr/bin/python3
"""ParaView reads the XDMF file of dati's snapshots.

    DATI_EXE=/path/to/dati /usr/bin/python3 tests/xdmf_paraview_test.py

Runs dati with snapshots into a temporary directory (a short default run, a run whose only snapshot
is step 0, a one-wheel moving-force run, a run with a [zone.1] of stiffer pads and ballast), opens each .xmf file with ParaView's three XDMF readers
(XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT) by absolute path, by a relative path with a directory and
by its bare file name (from its own directory), and checks against the HDF5 file read with h5py:
the time steps (= /snapshots/time), the three grids (rail polyline, sleeper and ballast vertices:
points, cells, x of every point, their display depths) and, at the first, middle and last time
step, the point array "deflection" of each grid equal to the row of /snapshots/{rail,sleeper,
ballast}, value for value, and on the sleepers the point array of each varied support key equal
to its /track dataset (the zone case: pad.stiffness, ballast.stiffness).

ParaView 5.11's Xdmf3 readers join the HDF5 name onto the .xmf path as a string, its directory
part taken as everything up to the last '/': given a bare "d.xmf" they open "d.xmfd.h5", fail
and abort the process. No relative reference can be right there (only an absolute path, which
breaks moving the two files together), so that case runs in a forked child and must either read
correctly (a ParaView that fixed it) or fail naming "d.xmfd.h5"; anything else fails the test.

Needs ParaView's Python modules (Debian's python3-paraview) and h5py; exits 77 (skipped) without
them. Needs no X display: DISPLAY is removed before ParaView is imported (readers only, no
rendering). Prints one line per check and closes with "N passed, M failed"; exit status 0 when
none failed.
"""

import os
import shutil
import subprocess
import sys
import tempfile

SKIPPED = 77

os.environ.pop("DISPLAY", None)
os.environ.pop("WAYLAND_DISPLAY", None)
try:
    import h5py
    import numpy as np
    from paraview import simple
except ImportError as missing:
    print("xdmf_paraview_test: skipped: %s (%s): needs Debian's python3-paraview and python3-h5py"
          % (missing, sys.executable))
    sys.exit(SKIPPED)

READERS = ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT")
MODES = ("absolute", "relative", "bare")
# The grids, told apart by the display depth of their points (io/xdmf.hpp): z = 0, -0.2, -0.5 m.
GRIDS = (("rail", 0.0, "rail"), ("sleepers", -0.2, "sleeper"), ("ballast", -0.5, "ballast"))

# dati runs: name -> extra arguments (each also gets --output.file=<name>.h5 --quiet).
CASES = {
    # 500 steps of 0.1 ms, a snapshot every 100: 6 snapshots.
    "run": ["--time.duration=0.05", "--output.snapshot_interval=100"],
    # 5 steps, a snapshot every 1000: step 0 is the only one.
    "one_snapshot": ["--time.duration=0.0005", "--output.snapshot_interval=1000"],
    # one wheel: 20 steps, a snapshot every 10 (3 snapshots).
    "one_wheel": ["--vehicle.model=moving-force", "--vehicle.wheel_loads=1e5", "--vehicle.wheel_offsets=0",
                  "--time.duration=0.002", "--output.snapshot_interval=10"],
    # a stiffer pad and ballast over 20 .. 35 m: the sleepers also carry pad.stiffness and
    # ballast.stiffness (100 steps, 3 snapshots).
    "zone": ["--time.duration=0.01", "--output.snapshot_interval=50", "--zone.1.start=20",
             "--zone.1.end=35", "--zone.1.ramp=2", "--zone.1.pad.stiffness=960e6",
             "--zone.1.ballast.stiffness=2e8"],
}

passed = 0
failed = 0


def report(ok, what, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print("ok    %s" % what)
    else:
        failed += 1
        print("FAIL  %s%s" % (what, (": " + detail) if detail else ""))
    sys.stdout.flush()


def leaves(data):
    """The non-composite datasets of a reader's output, in order."""
    if not data.IsA("vtkCompositeDataSet"):
        return [data]
    found = []
    iterator = data.NewIterator()
    iterator.InitTraversal()
    while not iterator.IsDoneWithTraversal():
        found.append(iterator.GetCurrentDataObject())
        iterator.GoToNextItem()
    return found


def time_steps(reader):
    values = reader.TimestepValues
    if isinstance(values, (int, float)):
        return [float(values)]
    return [float(v) for v in values]


def read_and_check(reader_name, file_name, expected):
    """Opens file_name (relative to the current directory) with reader_name; returns a list of
    problems (empty: everything as in the HDF5 file)."""
    problems = []
    if reader_name == "XDMFReader":
        reader = simple.XDMFReader(FileNames=[file_name])
    else:
        reader = getattr(simple, reader_name)(FileName=file_name)
    try:
        reader.UpdatePipelineInformation()
        times = time_steps(reader)
        if len(times) != len(expected["time"]) or not np.allclose(times, expected["time"], rtol=0, atol=1e-12):
            problems.append("time steps %s, the file has %s" % (times, list(expected["time"])))
            return problems
        rows = sorted({0, len(times) // 2, len(times) - 1})
        for row in rows:
            reader.UpdatePipeline(times[row])
            output = reader.GetClientSideObject().GetOutputDataObject(0)
            grids = [leaf for leaf in leaves(output) if leaf is not None and leaf.GetNumberOfPoints() > 0]
            if len(grids) != 3:
                problems.append("t = %g: %d grids with points, expected 3" % (times[row], len(grids)))
                continue
            seen = set()
            for grid in grids:
                points = np.array([grid.GetPoint(i) for i in range(grid.GetNumberOfPoints())])
                match = [g for g in GRIDS if np.allclose(points[:, 2], g[1], rtol=0, atol=1e-12)]
                if len(match) != 1:
                    problems.append("t = %g: a grid at depths %s" % (times[row], sorted(set(points[:, 2]))))
                    continue
                name, _, field = match[0]
                seen.add(name)
                x = expected["x_rail"] if name == "rail" else expected["x_sleeper"]
                cells = len(x) - 1 if name == "rail" else len(x)
                if len(points) != len(x) or not np.array_equal(points[:, 0], x):
                    problems.append("%s: %d points, x not the track's %d" % (name, len(points), len(x)))
                if grid.GetNumberOfCells() != cells:
                    problems.append("%s: %d cells, expected %d" % (name, grid.GetNumberOfCells(), cells))
                data = grid.GetPointData()
                names = [data.GetArrayName(i) for i in range(data.GetNumberOfArrays())]
                # The sleepers also carry each varied support key, constant in time.
                wanted = ["deflection"] + (sorted(expected["supports"]) if name == "sleepers" else [])
                if sorted(names) != sorted(wanted):
                    problems.append("%s: point arrays %s, expected %s" % (name, names, wanted))
                    continue
                for key in wanted[1:]:
                    array = data.GetArray(key)
                    values = np.array([array.GetValue(i) for i in range(array.GetNumberOfTuples())])
                    if not np.array_equal(values, expected["supports"][key]):
                        problems.append("sleepers at t = %g: %s differs from its /track dataset"
                                        % (times[row], key))
                array = data.GetArray("deflection")
                values = np.array([array.GetValue(i) for i in range(array.GetNumberOfTuples())])
                if not np.array_equal(values, expected[field][row]):
                    problems.append("%s at t = %g: deflection differs from /snapshots/%s[%d]"
                                    % (name, times[row], field, row))
            if seen != {"rail", "sleepers", "ballast"}:
                problems.append("t = %g: grids %s" % (times[row], sorted(seen)))
    finally:
        simple.Delete(reader)
    return problems


def in_child(function):
    """Runs function() in a forked child (a reader may abort the process); returns (exit status
    or -signal, the child's stderr)."""
    log = tempfile.TemporaryFile()
    sys.stdout.flush()
    pid = os.fork()
    if pid == 0:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
        try:
            problems = function()
            sys.stderr.write("\n".join(problems))
            code = 0 if not problems else 1
        except BaseException as error:  # the child reports every failure through its status
            sys.stderr.write("exception: %r" % error)
            code = 1
        sys.stderr.flush()
        os._exit(code)
    _, status = os.waitpid(pid, 0)
    log.seek(0)
    text = log.read().decode("utf-8", "replace")
    log.close()
    return (os.WEXITSTATUS(status) if os.WIFEXITED(status) else -os.WTERMSIG(status)), text


def main():
    dati = os.environ.get("DATI_EXE")
    if not dati or not os.access(dati, os.X_OK):
        print("xdmf_paraview_test: DATI_EXE must name the dati binary")
        return 2
    top = tempfile.mkdtemp(prefix="dati-xdmf-")
    home = os.getcwd()
    try:
        for case, arguments in CASES.items():
            directory = os.path.join(top, case)
            os.mkdir(directory)
            run = subprocess.run([dati, "run"] + arguments + ["--output.file=%s.h5" % case, "--quiet"],
                                 cwd=directory, capture_output=True, text=True, timeout=120)
            report(run.returncode == 0, "%s: dati run" % case, run.stderr.strip())
            xmf = os.path.join(directory, case + ".xmf")
            report(os.path.exists(xmf), "%s: %s.xmf beside %s.h5" % (case, case, case))
            if run.returncode != 0 or not os.path.exists(xmf):
                continue
            with h5py.File(os.path.join(directory, case + ".h5"), "r") as f:
                expected = {name: f["snapshots/" + name][...] for name in ("time", "rail", "sleeper", "ballast")}
                expected["x_rail"] = f["track/x_rail"][...]
                expected["x_sleeper"] = f["track/x_sleeper"][...]
                expected["supports"] = {d.attrs["key"]: d[...] for d in f["track"].values()
                                        if "key" in d.attrs}
            wanted = ["ballast.stiffness", "pad.stiffness"] if case == "zone" else []
            report(sorted(expected["supports"]) == wanted, "%s: support datasets %s in /track"
                   % (case, wanted), "found %s" % sorted(expected["supports"]))
            for reader in READERS:
                for mode in MODES:
                    cwd, name = {"absolute": (home, xmf),
                                 "relative": (top, os.path.join(case, case + ".xmf")),
                                 "bare": (directory, case + ".xmf")}[mode]
                    what = "%s: %s, %s name %s: %d time steps, 3 grids, deflection as in h5py" % (
                        case, reader, mode, name, len(expected["time"]))
                    os.chdir(cwd)
                    try:
                        if mode == "bare" and reader != "XDMFReader":
                            status, log = in_child(lambda: read_and_check(reader, name, expected))
                            wrong_name = case + ".xmf" + case + ".h5"
                            if status == 0:
                                report(True, what)
                            else:
                                report(wrong_name in log, "%s: %s, bare name %s: ParaView 5.11 reads %s "
                                       "(the known Xdmf3 path join), nothing else goes wrong"
                                       % (case, reader, name, wrong_name), log[-2000:])
                        else:
                            problems = read_and_check(reader, name, expected)
                            report(not problems, what, "; ".join(problems))
                    finally:
                        os.chdir(home)
    finally:
        os.chdir(home)
        shutil.rmtree(top, ignore_errors=True)
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
