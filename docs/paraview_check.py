# Manual check that ParaView opens grains' XDMF sidecars (docs/output.md, "ParaView"). Not part
# of the test suite: the project does not depend on ParaView.
#
#   pvpython --force-offscreen-rendering docs/paraview_check.py RUN.xdmf [RUN.xdmf ...]
#
# For each sidecar and each of ParaView's XDMF readers (XDMF Reader = Xdmf2, Xdmf3 Reader S),
# loads every time step headless and compares with the HDF5 file read by h5py: the time steps,
# the number of points, the point coordinates, and the arrays (diameter, velocity,
# angular_velocity) with their number of components. Prints one line per check and exits
# non-zero if one fails.
import os
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import Delete, XDMFReader, Xdmf3ReaderS
from vtk.util.numpy_support import vtk_to_numpy

READERS = {
    "XDMFReader": lambda path: XDMFReader(FileNames=[path]),
    "Xdmf3ReaderS": lambda path: Xdmf3ReaderS(FileName=[path]),
}


def unstructured(data):
    while data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    return data


def check(sidecar, reader_name):
    failures = []
    run = h5py.File(os.path.splitext(sidecar)[0] + ".h5", "r")
    dimension = int(run.attrs["dimension"])
    grains = int(run.attrs["grains"])
    frames = sorted(run["frames"])
    reader = READERS[reader_name](os.path.abspath(sidecar))
    times = list(reader.TimestepValues) if len(frames) > 1 else [run["frames"][frames[0]].attrs["time"]] if frames else []
    expected_times = [run["frames"][f].attrs["time"] for f in frames]
    if not np.array_equal(np.array(times), np.array(expected_times)):
        failures.append(f"time steps {times} != {expected_times}")
    for k, time in enumerate(times):
        reader.UpdatePipeline(time)
        data = unstructured(servermanager.Fetch(reader))
        frame = run["frames"][frames[k]]
        if data.GetNumberOfPoints() != grains:
            failures.append(f"t = {time}: {data.GetNumberOfPoints()} points, expected {grains}")
            continue
        if grains == 0:
            continue
        points = vtk_to_numpy(data.GetPoints().GetData())
        position = np.zeros((grains, 3))
        position[:, :dimension] = frame["position"][...]
        if not np.array_equal(points, position):
            failures.append(f"t = {time}: point coordinates differ from /frames/{frames[k]}/position")
        arrays = data.GetPointData()
        expected = {
            "diameter": run["grains/diameter"][...].reshape(grains, 1),
            "velocity": frame["velocity"][...],
            "angular_velocity": frame["angular_velocity"][...],
        }
        for name, values in expected.items():
            array = arrays.GetArray(name)
            if array is None:
                failures.append(f"t = {time}: no array {name}")
                continue
            got = vtk_to_numpy(array).reshape(grains, -1)
            width = values.shape[1]
            padded = got.shape[1] == 3 and width == 2 and np.all(got[:, 2] == 0)
            if not np.array_equal(got[:, :width], values) or (got.shape[1] != width and not padded):
                failures.append(f"t = {time}: array {name} ({got.shape[1]} components) differs")
        components = {arrays.GetArrayName(i): arrays.GetArray(i).GetNumberOfComponents()
                      for i in range(arrays.GetNumberOfArrays())}
        if k == len(times) - 1:
            print(f"  {reader_name}: {len(times)} time steps, {grains} points, arrays {components}")
    Delete(reader)
    return failures


def main(paths):
    failed = False
    for sidecar in paths:
        print(sidecar)
        for reader_name in READERS:
            failures = check(sidecar, reader_name)
            for failure in failures:
                print(f"  {reader_name}: FAILED {failure}")
            failed = failed or bool(failures)
    print("ParaView check:", "FAILED" if failed else "passed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
