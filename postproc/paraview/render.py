"""Renders a wetcd output directory with ParaView (pvbatch or pvpython, 5.11):

    pvbatch postproc/paraview/render.py OUT [--time T] [--prefix P] [--report R.json]
    xvfb-run -a -s "-noreset -screen 0 1024x768x24" pvbatch postproc/paraview/render.py OUT      # without a display (Debian's build)

writes P_grains.png (the grains of snapshots.xdmf as spheres of their radius, coloured by speed)
and, where OUT has a pores.xdmf, P_liquid.png (the pore cells holding liquid, state >= 1,
coloured by pressure), both at the last snapshot time unless --time is given. P defaults to
OUT/render. --report writes what ParaView read and coloured (time, grain count, speed range,
liquid cell count, pressure range) as JSON, which tests/scenes/test_paraview.py checks against
the HDF5 files. Opened in the ParaView GUI instead (View > Python Shell > Run Script), the same
pipeline is left on screen to explore.
"""
import argparse
import json
import os
import sys

from paraview import simple as pv


def last_time(source, wanted):
    times = list(source.TimestepValues) if source.TimestepValues else [0.0]
    return times[-1] if wanted is None else min(times, key=lambda t: abs(t - wanted))


def colour_by(display, view, array, association, title):
    pv.ColorBy(display, (association, array))
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(pv.GetColorTransferFunction(array), view)
    bar.Title = title
    bar.ComponentTitle = ""


def render(source, t, array, association, title, path):
    """Shows `source` at time t in a view of its own, coloured by `array`, and saves it to path."""
    view = pv.CreateView("RenderView")
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    display = pv.Show(source, view)
    colour_by(display, view, array, association, title)
    view.ResetCamera()
    pv.Render(view)
    pv.SaveScreenshot(path, view, ImageResolution=[800, 600])
    print(f"wrote {path}")


def grains(out, wanted, path, report):
    snapshots = pv.XDMFReader(registrationName="snapshots", FileNames=[os.path.join(out, "snapshots.xdmf")])
    snapshots.PointArrayStatus = ["radius", "velocity", "angular_velocity", "id"]
    t = last_time(snapshots, wanted)
    speed = pv.Calculator(registrationName="speed", Input=snapshots, ResultArrayName="speed",
                          Function="mag(velocity)")
    # Spheres of the grains' own radius: a glyph of unit radius scaled by the radius array.
    spheres = pv.Glyph(registrationName="grains", Input=speed, GlyphType="Sphere")
    spheres.ScaleArray = ["POINTS", "radius"]
    spheres.ScaleFactor = 2.0  # the sphere source has radius 0.5
    spheres.GlyphMode = "All Points"
    spheres.GlyphType.ThetaResolution = 16
    spheres.GlyphType.PhiResolution = 16
    render(spheres, t, "speed", "POINTS", f"grain speed at t = {t:g}", path)
    speed.UpdatePipeline(t)
    report.update(time=t, grains=speed.GetDataInformation().GetNumberOfPoints(),
                  speed_range=list(speed.PointData["speed"].GetRange()))


def liquid(out, wanted, path, report):
    pores = pv.XDMFReader(registrationName="pores", FileNames=[os.path.join(out, "pores.xdmf")])
    t = last_time(pores, wanted)
    wet = pv.Threshold(registrationName="liquid cells", Input=pores, Scalars=["CELLS", "state"],
                       LowerThreshold=1, UpperThreshold=1e9)
    render(wet, t, "pressure", "CELLS", f"liquid pressure at t = {t:g}", path)
    wet.UpdatePipeline(t)
    report.update(pores_time=t, liquid_cells=wet.GetDataInformation().GetNumberOfCells(),
                  pressure_range=list(wet.CellData["pressure"].GetRange()))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="a wetcd output directory (snapshots.xdmf, pores.xdmf)")
    parser.add_argument("--time", type=float, default=None, help="the snapshot time to show (default: the last)")
    parser.add_argument("--prefix", default=None, help="PNG path prefix (default: OUT/render)")
    parser.add_argument("--report", default=None, help="write what was read and coloured to this JSON file")
    args = parser.parse_args(argv)
    prefix = args.prefix or os.path.join(args.out, "render")
    if not os.path.isfile(os.path.join(args.out, "snapshots.xdmf")):
        sys.exit(f"render.py: {args.out}: no snapshots.xdmf (is it a wetcd output directory?)")
    report = {}
    grains(args.out, args.time, prefix + "_grains.png", report)
    if os.path.isfile(os.path.join(args.out, "pores.xdmf")):
        liquid(args.out, args.time, prefix + "_liquid.png", report)
    if args.report:
        with open(args.report, "w") as f:
            json.dump(report, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
