"""Samples the OpenFOAM jet in crossflow onto a regular grid, written as VTK ImageData in
float32 (run with /usr/bin/python3; needs python3-vtk9).

    /usr/bin/python3 sample_openfoam.py OUT.vti --flow CASE [--tracer NAME=CASE ...]
        [--lower -2 -3 0] [--upper 12 3 11] [--spacing 0.1666667]

The velocity (array `velocity`) comes from the latest time of the flow case, each tracer
(array NAME) from the latest time of its scalarTransportFoam case. VTK's OpenFOAM reader
interpolates cell values to the mesh points, with the patch values on boundary points (so
the wall is at rest and the jet exit at its bulk velocity), and the probe filter
interpolates trilinearly inside each hexahedron.
"""
import argparse
from pathlib import Path

import numpy as np
import vtk
from vtk.util import numpy_support


def read_latest(case: Path, array: str):
    foam = case / "case.foam"
    foam.touch()
    reader = vtk.vtkOpenFOAMReader()
    reader.SetFileName(str(foam))
    reader.CreateCellToPointOn()
    reader.UpdateInformation()
    times = reader.GetTimeValues()
    if times is None or times.GetNumberOfTuples() == 0:
        raise SystemExit(f"{case}: no time folders to sample")
    latest = max(times.GetValue(i) for i in range(times.GetNumberOfTuples()))
    reader.UpdateTimeStep(latest)
    for i in range(reader.GetNumberOfPatchArrays()):
        name = reader.GetPatchArrayName(i)
        reader.SetPatchArrayStatus(name, 1 if name == "internalMesh" else 0)
    reader.DisableAllCellArrays()
    reader.SetCellArrayStatus(array, 1)
    reader.Update()
    mesh = reader.GetOutput().GetBlock(0)
    if mesh.GetPointData().GetArray(array) is None:
        raise SystemExit(f"{case}: no field {array} at time {latest}")
    return mesh, latest


def probe(mesh, image, array):
    p = vtk.vtkProbeFilter()
    p.SetInputData(image)
    p.SetSourceData(mesh)
    p.Update()
    out = p.GetOutput()
    valid = numpy_support.vtk_to_numpy(out.GetPointData().GetArray(p.GetValidPointMaskArrayName()))
    if not valid.all():
        raise SystemExit(f"{np.count_nonzero(valid == 0)} grid points lie outside the OpenFOAM mesh")
    return numpy_support.vtk_to_numpy(out.GetPointData().GetArray(array)).astype(np.float32)


def write_image(path: Path, image, arrays):
    """Writes `arrays` ({name: point values, x fastest}) on the structure of `image` as a .vti:
    float32, zlib-compressed appended data."""
    out = vtk.vtkImageData()
    out.CopyStructure(image)
    for name, values in arrays.items():
        v = numpy_support.numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float32), deep=True,
                                       array_type=vtk.VTK_FLOAT)
        v.SetName(name)
        out.GetPointData().AddArray(v)
    w = vtk.vtkXMLImageDataWriter()
    w.SetFileName(str(path))
    w.SetInputData(out)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    w.SetCompressorTypeToZLib()
    if not w.Write():
        raise SystemExit(f"{path}: cannot write")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--flow", type=Path, required=True)
    ap.add_argument("--tracer", action="append", default=[], metavar="NAME=CASE")
    ap.add_argument("--lower", type=float, nargs=3, default=[-2.0, -3.0, 0.0])
    ap.add_argument("--upper", type=float, nargs=3, default=[12.0, 3.0, 11.0])
    ap.add_argument("--spacing", type=float, default=1.0 / 6.0)
    a = ap.parse_args()

    lower, upper = np.array(a.lower), np.array(a.upper)
    dims = np.rint((upper - lower) / a.spacing).astype(int) + 1
    spacing = (upper - lower) / (dims - 1)
    image = vtk.vtkImageData()
    image.SetDimensions(*dims.tolist())
    image.SetOrigin(*lower.tolist())
    image.SetSpacing(*spacing.tolist())

    mesh, t = read_latest(a.flow, "U")
    arrays = {"velocity": probe(mesh, image, "U")}
    print(f"{a.flow}: U at iteration {t:g}")
    for item in a.tracer:
        name, _, case = item.partition("=")
        mesh, t = read_latest(Path(case), "T")
        arrays[name] = probe(mesh, image, "T")
        print(f"{case}: T at {t:g} -> {name}")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    write_image(a.out, image, arrays)
    print(f"{a.out}: {dims[0]} x {dims[1]} x {dims[2]} nodes, spacing {spacing[0]:.4g}, "
          f"{a.out.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
