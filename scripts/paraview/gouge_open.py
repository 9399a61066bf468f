#!/usr/bin/env pvpython
"""Open a gouge run folder in ParaView: the grains as spheres of their radius coloured by rotation rate
(angular velocity, z component), the contact network coloured by normal force (hidden at first), and
the two plates, all as the .pvd collections of vtk/ so that the time controls play the run.

    pvpython scripts/paraview/gouge_open.py RUN_DIR                      # interactive window
    pvbatch  scripts/paraview/gouge_open.py RUN_DIR --screenshot a.png   # one picture, no window
    python3  scripts/paraview/gouge_open.py RUN_DIR --check              # no ParaView: check the files
                                                                         # with VTK's readers (python3-vtk9)

The --check mode reads every file the collections list through VTK's XML readers and checks that the
arrays this script colours by are there, so the script and the files it expects cannot drift apart
where ParaView is not installed (Debian's paraview package removes libvtk9-dev). The test
paraview_end_to_end runs this script in Debian 12's ParaView 5.11 (docs/howto/paraview.md).
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

# kind -> (file of the collection, point or cell data, arrays the script uses)
COLLECTIONS = {
    "particles": ("particles.pvd", "POINTS", ["radius", "angular_velocity", "velocity", "rotation",
                                               "rolling_cap_fraction", "sliding_fraction", "contacts"]),
    "contacts": ("contacts.pvd", "CELLS", ["normal_force", "tangential_force", "rolling_moment",
                                            "rolling_at_cap", "sliding"]),
    "plates": ("plates.pvd", "CELLS", ["force", "plate"]),
}
GRAIN_COLOR = ("angular_velocity", 2)  # rotation rate w_z, as the paper's rotation snapshots
CONTACT_COLOR = "normal_force"


def read_collection(pvd_path):
    """The (time, file path) entries of a .pvd collection, in file order."""
    root = ET.parse(pvd_path).getroot()
    folder = os.path.dirname(pvd_path)
    return [(float(d.get("timestep")), os.path.join(folder, d.get("file"))) for d in root.iter("DataSet")]


def collections(run_dir):
    vtk_dir = os.path.join(run_dir, "vtk")
    out = {}
    for kind, (name, _, _) in COLLECTIONS.items():
        path = os.path.join(vtk_dir, name)
        if not os.path.isfile(path):
            raise SystemExit(f"{path}: missing; the run needs output.vtk = true in its scene")
        out[kind] = (path, read_collection(path))
    return out


def check(run_dir):
    """Reads every listed file with VTK's readers; returns a list of problems (empty: all good)."""
    import vtk  # python3-vtk9, the same VTK the C++ code uses
    problems = []
    found = collections(run_dir)
    counts = {kind: len(entries) for kind, (_, entries) in found.items()}
    if len(set(counts.values())) != 1:
        problems.append(f"collections of different lengths: {counts}")
    for kind, (pvd, entries) in found.items():
        _, where, arrays = COLLECTIONS[kind]
        if not entries:
            problems.append(f"{pvd}: lists no file")
        times = [t for t, _ in entries]
        if any(b <= a for a, b in zip(times, times[1:])):
            problems.append(f"{pvd}: times not increasing")
        for _, path in entries:
            if not os.path.isfile(path):
                problems.append(f"{path}: listed in {pvd} but missing")
                continue
            reader = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkXMLPolyDataReader()
            reader.SetFileName(path)
            reader.Update()
            data = reader.GetOutput()
            if data is None or data.GetNumberOfPoints() == 0:
                problems.append(f"{path}: unreadable or empty")
                continue
            attributes = data.GetPointData() if where == "POINTS" else data.GetCellData()
            for name in arrays:
                if attributes.GetArray(name) is None:
                    problems.append(f"{path}: no {where.lower()[:-1]} array '{name}'")
    if not problems:
        print(f"{run_dir}: {counts['particles']} snapshots, times {found['particles'][1][0][0]:.6g} to "
              f"{found['particles'][1][-1][0]:.6g} s; every file readable with the arrays this script uses")
    return problems


def step_through(pv, source):
    """Plays the run through the time controls, first to last snapshot, as the VCR buttons do; returns
    the times visited (the time keeper's, which the views and readers follow)."""
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    keeper = pv.GetTimeKeeper()
    scene.GoToFirst()
    visited = [keeper.Time]
    source.UpdatePipeline(keeper.Time)
    while keeper.Time < scene.EndTime and len(visited) <= len(source.TimestepValues):
        scene.GoToNext()
        visited.append(keeper.Time)
        source.UpdatePipeline(keeper.Time)
    return visited


def spin_limit(pv, source, component, percentile=90.0):
    """The percentile of |angular_velocity[component]| over the grains of the source's current data."""
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy
    import numpy as np
    data = servermanager.Fetch(source)
    if data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    w = np.abs(vtk_to_numpy(data.GetPointData().GetArray(GRAIN_COLOR[0]))[:, component])
    limit = float(np.percentile(w, percentile)) if w.size else 0.0
    return limit if limit > 0.0 else 1.0


def open_in_paraview(run_dir, screenshot=None, size=(1200, 900)):
    from paraview import simple as pv
    found = collections(run_dir)
    view = pv.GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(size)
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView 5.10 and later: the white above, not the palette's
    except AttributeError:
        pass

    particles = pv.PVDReader(registrationName="particles", FileName=found["particles"][0])
    grains = pv.Glyph(registrationName="grains", Input=particles, GlyphType="Sphere")
    grains.OrientationArray = ["POINTS", "No orientation array"]
    grains.ScaleArray = ["POINTS", "radius"]
    grains.ScaleFactor = 2.0  # the sphere glyph has diameter 1: scaled by 2 r it is the grain
    grains.GlyphMode = "All Points"
    grains.GlyphType.ThetaResolution = 16
    grains.GlyphType.PhiResolution = 12
    grain_display = pv.Show(grains, view)
    array, component = GRAIN_COLOR
    pv.ColorBy(grain_display, ("POINTS", array, "Z"))
    lut = pv.GetColorTransferFunction(array)
    lut.VectorMode = "Component"
    lut.VectorComponent = component
    lut.ApplyPreset("Cool to Warm", True)
    grain_display.SetScalarBarVisibility(view, True)
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "rotation rate w_z (rad/s)"
    bar.ComponentTitle = ""
    # dark text on the white background (the palette's default text is light, unreadable on white)
    bar.TitleColor = [0.0, 0.0, 0.0]
    bar.LabelColor = [0.0, 0.0, 0.0]
    bar.TitleFontSize = 18
    bar.LabelFontSize = 16
    bar.RangeLabelFormat = "%-#6.3g"

    contacts = pv.PVDReader(registrationName="contacts", FileName=found["contacts"][0])
    contact_display = pv.Show(contacts, view)
    pv.ColorBy(contact_display, ("CELLS", CONTACT_COLOR))
    contact_display.LineWidth = 2.0
    pv.Hide(contacts, view)  # the force chains: switch on in the pipeline browser

    plates = pv.PVDReader(registrationName="plates", FileName=found["plates"][0])
    plate_display = pv.Show(plates, view)
    # a solid colour: no array (ColorBy(display, None) fails in ParaView 5.11 with 'NONE')
    plate_display.ColorArrayName = ["POINTS", ""]
    plate_display.DiffuseColor = [0.6, 0.6, 0.62]
    plate_display.AmbientColor = [0.6, 0.6, 0.62]

    times = step_through(pv, particles)
    print(f"gouge_open: {len(times)} time steps, {times[0]:.6g} to {times[-1]:.6g} s")
    # the colours of the snapshot shown (the last one): symmetric about zero, so that white is no spin,
    # out to the 90th percentile of |w_z|: the common spins are told apart, the few fastest saturate
    limit = spin_limit(pv, particles, component)
    lut.RescaleTransferFunction(-limit, limit)
    lut.AutomaticRescaleRangeMode = "Never"
    view.CameraPosition = [0.0, 0.0, 1.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 1
    pv.ResetCamera(view)
    pv.Render(view)
    if screenshot:
        pv.SaveScreenshot(screenshot, view, ImageResolution=list(size))
        print(f"gouge_open: {screenshot} written, snapshot at t = {times[-1]:.6g} s")
    elif hasattr(pv, "Interact"):
        pv.Interact(view)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", help="a gouge run folder with vtk/ (scene key output.vtk = true)")
    parser.add_argument("--check", action="store_true", help="check the files with VTK's readers, no ParaView")
    parser.add_argument("--screenshot", help="save a picture of the last snapshot instead of opening a window (pvbatch)")
    parser.add_argument("--size", type=int, nargs=2, default=[1200, 900], metavar=("WIDTH", "HEIGHT"),
                        help="the picture's size in pixels (default 1200 900)")
    args = parser.parse_args()
    if args.check:
        problems = check(args.run_dir)
        for p in problems:
            print(p, file=sys.stderr)
        return 1 if problems else 0
    open_in_paraview(args.run_dir, args.screenshot, tuple(args.size))
    return 0


if __name__ == "__main__":
    status = main()
    # only on failure: pvbatch 5.11 crashes (SIGSEGV, exit 139) in its teardown after sys.exit(), while a
    # script that runs to its end exits 0
    if status:
        sys.exit(status)
