"""Long test: ParaView (Debian's pvpython, 5.11) opens sievedem's run.xdmf (issue 17, item 9).

    pvpython paraview_xdmf.py SIEVEDEM_BINARY WORK_DIR

Runs the default scene (a 4 x 4 sieve of bumps) for a few snapshots, opens DIR/run.xdmf with
ParaView's "XDMF Reader" and "Xdmf3 Reader T" and checks, at the first and the last snapshot time, that it finds three
blocks, "particles", "bumps" and "floor", with as many points as run.h5's snapshot has particles,
16 bumps and 4 floor corners, the bumps' points at run.h5's bump positions (they move with the floor:
the first and last differ) and a "diameter" array on the particles. Exit 1 naming what differs.
The ctest entry runs it only through pvpython: a missing pvpython fails the test (CMake finds none
and the entry runs a command that fails, saying so).
"""
import os
import subprocess
import sys

from paraview import servermanager
from paraview.simple import XDMFReader, Xdmf3ReaderT
from vtkmodules.util.numpy_support import vtk_to_numpy
import h5py
import numpy as np


def fail(message):
    print(f"paraview_xdmf: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def main():
    if len(sys.argv) != 3:
        fail("usage: pvpython paraview_xdmf.py SIEVEDEM_BINARY WORK_DIR")
    binary, work = sys.argv[1], sys.argv[2]
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    run = os.path.join(work, "run")
    done = subprocess.run([binary, "run", os.path.join(src, "scenes", "thesis-sieve.toml"), "--set", "run.duration=0.01",
                           "--set", "output.interval=0.002", "--set", "output.snapshot_interval=0.005",
                           "-o", run, "--no-plot", "--progress", "none"], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        fail(f"sievedem run exited {done.returncode}: {done.stderr}")
    expected = {}
    with h5py.File(os.path.join(run, "run.h5"), "r", locking=False) as h5:
        for name in sorted(h5["snapshots"]):
            g = h5["snapshots"][name]
            expected[float(g.attrs["time"])] = (len(g["id"]), g["bumps/position"][...])
    xdmf = os.path.join(run, "run.xdmf")
    # ParaView offers three readers for .xdmf: "XDMF Reader" (names the blocks) and "Xdmf3 Reader T"
    # (three blocks in file order, unnamed) keep the grids apart; "Xdmf3 Reader S" reads the three
    # top-level grids as pieces of one data set (README says to pick another).
    readers = (("XDMFReader", XDMFReader(FileNames=[xdmf]), True),
               ("Xdmf3ReaderT", Xdmf3ReaderT(FileName=[xdmf]), False))
    seen_bumps = []
    for label, reader, named in readers:
        reader.UpdatePipelineInformation()
        times = list(reader.TimestepValues)
        if len(times) != len(expected):
            fail(f"{label}: {len(times)} time steps in run.xdmf, run.h5 has {len(expected)} snapshots")
        for t in (times[0], times[-1]):
            reader.UpdatePipeline(t)
            data = servermanager.Fetch(reader)
            found = {}
            for i in range(data.GetNumberOfBlocks()):
                meta = data.GetMetaData(i)
                name = meta.Get(data.NAME()) if named and meta.Has(data.NAME()) else ("particles", "bumps", "floor")[i]
                found[name] = data.GetBlock(i)
            names = sorted(found)
            if data.GetNumberOfBlocks() != 3 or names != ["bumps", "floor", "particles"]:
                fail(f"{label}, t = {t}: {data.GetNumberOfBlocks()} blocks {names}, expected particles, bumps, floor")
            counts = {n: found[n].GetNumberOfPoints() for n in names}
            key = min(expected, key=lambda s: abs(s - t))
            n, positions = expected[key]
            if counts != {"particles": n, "bumps": 16, "floor": 4}:
                fail(f"{label}, t = {t}: point counts {counts}, expected particles {n} (run.h5), bumps 16, floor 4")
            if found["floor"].GetNumberOfCells() != 1:
                fail(f"{label}, t = {t}: the floor has {found['floor'].GetNumberOfCells()} cells, 1 quad expected")
            if found["particles"].GetPointData().GetArray("diameter") is None:
                fail(f"{label}, t = {t}: no diameter array on the particles")
            bumps = vtk_to_numpy(found["bumps"].GetPoints().GetData())
            if not np.array_equal(bumps, positions):
                fail(f"{label}, t = {t}: the bump points differ from run.h5's bumps/position")
            seen_bumps.append(bumps)
            print(f"{label}, t = {t}: blocks {counts}")
    if np.array_equal(seen_bumps[0], seen_bumps[-1]):
        fail("the bumps did not move between the first and the last snapshot (the floor shakes)")
    print(f"paraview_xdmf: PASS ({len(expected)} time steps, three blocks, with both readers)")


if __name__ == "__main__":
    main()
