#!/usr/bin/python3
"""pbvr's reference integral against VTK's own unstructured-grid ray caster, on bluntfin.

    xvfb-run -a /usr/bin/python3 docs/compare_vtk.py BUILD_BIN_DIR [WORK_DIR]

Not part of the test suite (VTK needs an X display: xvfb-run from Debian's xvfb package gives it
one). python3-vtk9 is installed by ./pbvr.sh setup.

The scene: examples/data/vtk/bluntfin_tets.vtu, field Density, 256 x 256, an explicit camera, a
black background, a TF of five points whose colour and opacity control points coincide (VTK's
partial pre-integration is exact only between common points), dt = the unit distance of VTK's
scalar opacity. VTK renders with vtkUnstructuredGridVolumeRayCastMapper and its partial
pre-integration, and composites the preset's colours as given. Two conventions differ and are
matched: VTK's integrators take the opacity function as the attenuation per unit distance, so VTK
gets -ln(1 - alpha) where pbvr gets alpha; and VTK's rays pass through pixel corners, so its window
centre is moved by half a pixel to put them through pixel centres, where pbvr's rays are. pbvr renders the same
scene with `pbvr reference`, in its default colour convention (the preset's colours as given) and
with --color-space linear; `pbvr compare` gives the PSNR of each against VTK. VTK's image is read
back as floats from an 8-bit framebuffer (its RMSE floor is then about 1/255/sqrt(12), 59 dB).

Standard library and VTK only; writes WORK_DIR (default: a temporary directory).
"""
import json
import math
import os
import struct
import subprocess
import sys
import tempfile

import vtk

SIZE = 256
EYE = (-12.0, -26.0, 18.0)
TARGET = (3.3, 4.2, 2.9)
UP = (0.0, 0.0, 1.0)
FOVY = 30.0
# s in [0, 1] of the field's range: colour (r, g, b) and opacity per dt, at the same points.
POINTS = [(0.0, (0.23, 0.30, 0.75), 0.0), (0.35, (0.55, 0.69, 0.99), 0.05), (0.5, (0.87, 0.87, 0.87), 0.3),
          (0.7, (0.96, 0.61, 0.48), 0.1), (1.0, (0.71, 0.02, 0.15), 0.6)]


def write_exr(path, width, height, rgba_rows):
    """A minimal OpenEXR file: scan lines, no compression, FLOAT channels A, B, G, R."""
    def attribute(name, kind, value):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value
    channels = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in "ABGR") + b"\0"
    box = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    header = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + attribute("channels", "chlist", channels) +
              attribute("compression", "compression", b"\0") + attribute("dataWindow", "box2i", box) +
              attribute("displayWindow", "box2i", box) + attribute("lineOrder", "lineOrder", b"\0") +
              attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
              attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)) +
              attribute("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    line_bytes = 4 * 4 * width
    first = len(header) + 8 * height
    offsets = b"".join(struct.pack("<Q", first + y * (8 + line_bytes)) for y in range(height))
    blocks = []
    for y, row in enumerate(rgba_rows):
        data = b"".join(struct.pack("<%df" % width, *[p[c] for p in row]) for c in (3, 2, 1, 0))
        blocks.append(struct.pack("<ii", y, line_bytes) + data)
    with open(path, "wb") as f:
        f.write(header + offsets + b"".join(blocks))


def vtk_image(mesh_path, lo, hi, dt):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(mesh_path)
    reader.Update()
    grid = reader.GetOutput()
    grid.GetPointData().SetActiveScalars("Density")
    tetra = vtk.vtkDataSetTriangleFilter()  # the mesh is tetrahedra already; the mapper wants them
    tetra.SetInputData(grid)
    colors = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    # VTK's unstructured ray integrators read the opacity function as the attenuation per unit
    # distance (sigma dt); pbvr's alpha is the opacity of a segment dt long, sigma dt = -ln(1 - alpha).
    # The two agree at the control points and differ slightly between them (VTK interpolates
    # sigma linearly, pbvr alpha).
    for s, rgb, alpha in POINTS:
        colors.AddRGBPoint(lo + s * (hi - lo), *rgb)
        opacity.AddPoint(lo + s * (hi - lo), -math.log(1.0 - alpha))
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colors)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(dt)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    mapper.SetInputConnection(tetra.GetOutputPort())
    mapper.SetRayIntegrator(vtk.vtkUnstructuredGridPartialPreIntegration())  # exact between points
    mapper.SetImageSampleDistance(1.0)
    mapper.AutoAdjustSampleDistancesOff()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    renderer.SetBackground(0.0, 0.0, 0.0)
    camera = renderer.GetActiveCamera()
    camera.SetPosition(*EYE)
    camera.SetFocalPoint(*TARGET)
    camera.SetViewUp(*UP)
    camera.SetViewAngle(FOVY)
    # Half a pixel (1 / SIZE in normalised window coordinates, which span 2): rays through centres.
    camera.SetWindowCenter(1.0 / SIZE, 1.0 / SIZE)
    renderer.ResetCameraClippingRange()
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(SIZE, SIZE)
    window.AddRenderer(renderer)
    window.Render()
    pixels = vtk.vtkFloatArray()
    window.GetRGBAPixelData(0, 0, SIZE - 1, SIZE - 1, 1, pixels)
    # VTK's rows go bottom-up; the image's alpha is the volume's coverage over black.
    rows = []
    for j in range(SIZE - 1, -1, -1):
        rows.append([pixels.GetTuple4(j * SIZE + i) for i in range(SIZE)])
    return rows


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__)
        return 2
    pbvr = os.path.join(sys.argv[1], "pbvr")
    mesh = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "data", "vtk", "bluntfin_tets.vtu")
    work = sys.argv[2] if len(sys.argv) == 3 else tempfile.mkdtemp(prefix="pbvr_vtk_")
    os.makedirs(work, exist_ok=True)
    info = json.loads(subprocess.run([pbvr, "info", mesh, "--json"], check=True, capture_output=True, text=True).stdout)
    field = next(f for f in info["fields"] if f["name"] == "Density")
    lo, hi = field["range"]
    dt = 0.4
    preset = [{"Name": "five points", "ColorSpace": "RGB",
               "RGBPoints": [v for s, rgb, _ in POINTS for v in (s, *rgb)],
               "Points": [v for s, _, a in POINTS for v in (s, a, 0.5, 0.0)]}]
    tf = os.path.join(work, "five_points.json")
    with open(tf, "w") as f:
        json.dump(preset, f)
    vtk_exr = os.path.join(work, "vtk.exr")
    write_exr(vtk_exr, SIZE, SIZE, vtk_image(mesh, lo, hi, dt))
    camera = ["--eye", "%g,%g,%g" % EYE, "--target", "%g,%g,%g" % TARGET, "--up", "%g,%g,%g" % UP, "--fovy", str(FOVY)]
    results = {}
    for colors in ("preset", "linear"):
        out = os.path.join(work, "pbvr_%s.exr" % colors)
        subprocess.run([pbvr, "reference", mesh, "--field", "Density", "--tf", tf, "--range", "data", "--size",
                        "%dx%d" % (SIZE, SIZE), "--dt", str(dt), "--color-space", colors, "-o", out, "--force", "--quiet"]
                       + camera, check=True, capture_output=True)
        compared = json.loads(subprocess.run([pbvr, "compare", out, vtk_exr, "--json"], check=True, capture_output=True,
                                             text=True).stdout)
        results[colors] = compared
        print("pbvr reference (--color-space %s) against VTK: PSNR %.2f dB, RMSE %.5f, max %.4f"
              % (colors, compared["psnr"], compared["rmse"], compared["max_abs"]))
    print("images in", work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
