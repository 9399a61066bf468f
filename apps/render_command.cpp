// `gouge render RUN_DIR [--snapshot K] [--color FIELD] --out FILE.png`: the grains of one VTK snapshot
// of a run, coloured by a field, with the two plates, seen along z (the shear plane x-y, as the
// paper's rotation snapshots), rendered offscreen with VTK's own rendering modules. Debian's VTK
// renders offscreen only through an X server: run it under `xvfb-run -a` on a machine without one.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkUnstructuredGrid.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "common/input_error.h"
#include "dem/writers/vtk_datasets.h"
#include "dem/writers/vtk_writer.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
namespace f = dem::vtk_fields;

// What --color can show: the array of particles_NNNNNN.vtu, its component (-1: scalar), the title of
// the colour bar, and whether the colour scale is symmetric about zero.
struct ColorField {
  const char* array;
  int component;
  const char* title;
  bool symmetric;
};

const std::map<std::string, ColorField>& ColorFields() {
  static const std::map<std::string, ColorField> fields = {
      {"rotation_rate", {f::kAngularVelocity, 2, "rotation rate w_z (rad/s)", true}},
      {"rotation", {f::kRotation, 2, "accumulated rotation theta_z (rad)", true}},
      {"velocity", {f::kVelocity, 0, "velocity v_x (m/s)", false}},
      {"rolling", {f::kRollingFraction, -1, "contacts at the rolling cap (fraction)", false}},
      {"sliding", {f::kSlidingFraction, -1, "contacts sliding (fraction)", false}},
  };
  return fields;
}

template <class Reader>
auto ReadXml(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(path.string(), "", "", "missing (listed in the run's .pvd collection)");
  auto reader = vtkSmartPointer<Reader>::New();
  reader->SetFileName(path.c_str());
  reader->Update();
  auto* out = reader->GetOutput();
  if (out == nullptr || out->GetNumberOfPoints() == 0) throw InputError(path.string(), "", "", "not a readable VTK file");
  return vtkSmartPointer<std::remove_pointer_t<decltype(out)>>(out);
}

void Render(const std::string& run_dir, int snapshot, const std::string& color, const std::string& out,
            int width, int height) {
  const fs::path vtk_dir = fs::path(run_dir) / "vtk";
  const fs::path pvd = vtk_dir / "particles.pvd";
  if (!fs::exists(pvd)) {
    throw InputError(pvd.string(), "RUN_DIR", run_dir,
                     "missing: render needs a run folder with VTK snapshots (scene key output.vtk = true)");
  }
  const auto particles_list = dem::ReadPvd(pvd.string());
  const auto plates_list = dem::ReadPvd((vtk_dir / "plates.pvd").string());
  if (particles_list.empty()) {
    throw InputError(pvd.string(), "RUN_DIR", run_dir, "lists no snapshot yet: nothing to render");
  }
  const int n = static_cast<int>(particles_list.size());
  if (snapshot < -1 || snapshot >= n) {
    throw InputError("command line", "--snapshot", std::to_string(snapshot),
                     "allowed 0 to " + std::to_string(n - 1) + " (the run has " + std::to_string(n) +
                         " VTK snapshots), or -1 for the last");
  }
  const int k = snapshot < 0 ? n - 1 : snapshot;
  if (k >= static_cast<int>(plates_list.size())) throw InputError((vtk_dir / "plates.pvd").string(), "", "", "shorter than particles.pvd");
  if (std::getenv("DISPLAY") == nullptr) {
    throw InputError("environment", "DISPLAY", "(unset)",
                     "VTK on Debian renders offscreen only through an X server: run under xvfb-run -a gouge render ...");
  }
  auto grains = ReadXml<vtkXMLUnstructuredGridReader>(vtk_dir / particles_list[k].file);
  auto plates = ReadXml<vtkXMLPolyDataReader>(vtk_dir / plates_list[k].file);

  // the colour scalar: one component of the chosen array
  const ColorField& field = ColorFields().at(color);
  vtkDataArray* source = grains->GetPointData()->GetArray(field.array);
  if (source == nullptr) {
    throw InputError(particles_list[k].file, "--color", color, std::string("the file has no array ") + field.array);
  }
  auto scalar = vtkSmartPointer<vtkDoubleArray>::New();
  scalar->SetName("color");
  scalar->SetNumberOfTuples(source->GetNumberOfTuples());
  std::vector<double> values(static_cast<std::size_t>(source->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < source->GetNumberOfTuples(); ++i) {
    values[i] = source->GetComponent(i, field.component < 0 ? 0 : field.component);
    scalar->SetValue(i, values[i]);
  }
  grains->GetPointData()->AddArray(scalar);
  // colour range: the 98th percentile of |value| (symmetric) or min..max, so that a few rattlers do
  // not wash out the picture
  double lo = *std::min_element(values.begin(), values.end());
  double hi = *std::max_element(values.begin(), values.end());
  if (field.symmetric) {
    std::vector<double> mags(values.size());
    std::transform(values.begin(), values.end(), mags.begin(), [](double v) { return std::abs(v); });
    const auto at = mags.begin() + static_cast<long>(0.98 * static_cast<double>(mags.size() - 1));
    std::nth_element(mags.begin(), at, mags.end());
    hi = *at;
    lo = -hi;
  }
  if (!(hi > lo)) hi = lo + 1.0;

  auto colors = vtkSmartPointer<vtkColorTransferFunction>::New();
  colors->SetColorSpaceToDiverging();
  colors->AddRGBPoint(lo, 0.230, 0.299, 0.754);  // cool to warm (Moreland), ParaView's default map
  colors->AddRGBPoint(hi, 0.706, 0.016, 0.150);

  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(1.0);  // scaled by each grain's radius
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(12);
  auto glyphs = vtkSmartPointer<vtkGlyph3DMapper>::New();
  glyphs->SetInputData(grains);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->SetScaleArray(f::kRadius);
  glyphs->SetScaleModeToScaleByMagnitude();
  glyphs->SetScalarModeToUsePointFieldData();
  glyphs->SelectColorArray("color");
  glyphs->SetLookupTable(colors);
  glyphs->SetScalarRange(lo, hi);
  glyphs->ScalarVisibilityOn();
  auto grain_actor = vtkSmartPointer<vtkActor>::New();
  grain_actor->SetMapper(glyphs);

  auto plate_mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  plate_mapper->SetInputData(plates);
  plate_mapper->ScalarVisibilityOff();
  auto plate_actor = vtkSmartPointer<vtkActor>::New();
  plate_actor->SetMapper(plate_mapper);
  plate_actor->GetProperty()->SetColor(0.55, 0.55, 0.58);

  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(colors);
  bar->SetTitle(field.title);
  bar->SetNumberOfLabels(5);
  bar->SetOrientationToHorizontal();
  bar->SetPosition(0.2, 0.02);
  bar->SetWidth(0.6);
  bar->SetHeight(0.1);
  bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
  bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);

  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(1.0, 1.0, 1.0);
  renderer->AddActor(plate_actor);
  renderer->AddActor(grain_actor);
  renderer->AddActor2D(bar);
  // look along -z at the shear plane, parallel projection, the whole cell in view above the bar
  double bounds[6];
  grains->GetBounds(bounds);
  double plate_bounds[6];
  plates->GetBounds(plate_bounds);
  for (int d = 0; d < 6; d += 2) {
    bounds[d] = std::min(bounds[d], plate_bounds[d]);
    bounds[d + 1] = std::max(bounds[d + 1], plate_bounds[d + 1]);
  }
  const double cx = 0.5 * (bounds[0] + bounds[1]), cy = 0.5 * (bounds[2] + bounds[3]);
  const double span_x = bounds[1] - bounds[0], span_y = bounds[3] - bounds[2];
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(cx, cy - 0.06 * span_y, 0.5 * (bounds[4] + bounds[5]));
  camera->SetPosition(cx, cy - 0.06 * span_y, bounds[5] + 10.0 * std::max(span_x, span_y));
  camera->SetViewUp(0.0, 1.0, 0.0);
  const double aspect = static_cast<double>(width) / height;
  camera->SetParallelScale(0.5 * 1.2 * std::max(span_y, span_x / aspect));
  renderer->ResetCameraClippingRange();

  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->AddRenderer(renderer);
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  const std::string tmp = out + ".tmp.png";
  auto png = vtkSmartPointer<vtkPNGWriter>::New();
  png->SetFileName(tmp.c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  if (!fs::exists(tmp) || fs::file_size(tmp) == 0) throw InputError(out, "--out", out, "cannot be written");
  fs::rename(tmp, out);
  std::printf("%s: snapshot %d of %d (t = %.6g s), %d grains coloured by %s, %dx%d\n", out.c_str(), k, n,
              particles_list[k].time, static_cast<int>(grains->GetNumberOfPoints()), color.c_str(), width, height);
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "PNG of a run's grains coloured by a field, with the plates (VTK, offscreen)");
  static std::string run_dir, color = "rotation_rate", out;
  static int snapshot = -1, width = 1200, height = 900;
  cmd->add_option("run_dir", run_dir, "run folder with vtk/ (scene key output.vtk = true)")->required();
  cmd->add_option("--snapshot", snapshot, "VTK snapshot number, 0 first; -1 the last (default)");
  std::vector<std::string> names;
  for (const auto& [name, field] : ColorFields()) names.push_back(name);
  cmd->add_option("--color", color, "field: rotation_rate (w_z, default), rotation, velocity (v_x), rolling, sliding")
      ->check(CLI::IsMember(names));
  cmd->add_option("--out", out, "PNG file to write")->required();
  cmd->add_option("--width", width, "image width, pixels")->check(CLI::Range(64, 8192));
  cmd->add_option("--height", height, "image height, pixels")->check(CLI::Range(64, 8192));
  cmd->callback([] { Render(run_dir, snapshot, color, out, width, height); });
}

}  // namespace gouge::apps
