"""Reading partrans outputs for the plotting scripts: 2D ImageData arrays and .pvd series.

Uses Debian's Python (/usr/bin/python3) with python3-vtk9 and python3-numpy.
"""
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader


def series(pvd: pathlib.Path):
    """(time, path) of every entry of a .pvd collection, in time order."""
    entries = ET.parse(pvd).getroot().find("Collection")
    return sorted((float(e.get("timestep")), pvd.parent / e.get("file")) for e in entries)


def read_image_2d(path: pathlib.Path, *arrays: str):
    """(extent, x, y, {name: array of shape (ny, nx)}) of a 2D .vti written by partrans."""
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    nx, ny, _ = image.GetDimensions()
    ox, oy, _ = image.GetOrigin()
    dx, dy, _ = image.GetSpacing()
    x = ox + dx * np.arange(nx)
    y = oy + dy * np.arange(ny)
    data = {name: vtk_to_numpy(image.GetPointData().GetArray(name)).reshape(ny, nx) for name in arrays}
    return (x[0], x[-1], y[0], y[-1]), x, y, data


def read_image_3d(path: pathlib.Path, *arrays: str):
    """(axes [x, y, z], {name: array indexed [i, j, k], or None if absent}) of a 3D .vti."""
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    if image.GetNumberOfPoints() == 0:
        raise SystemExit(f"{path}: not a readable VTK ImageData file")
    dims, origin, spacing = image.GetDimensions(), image.GetOrigin(), image.GetSpacing()
    axes = [origin[a] + spacing[a] * np.arange(dims[a]) for a in range(3)]
    data = {}
    for name in arrays:
        array = image.GetPointData().GetArray(name)
        data[name] = None if array is None else (
            vtk_to_numpy(array).reshape(dims[2], dims[1], dims[0]).transpose(2, 1, 0).astype(np.float64))
    return axes, data
