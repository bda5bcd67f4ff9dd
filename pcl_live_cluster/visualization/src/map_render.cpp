/*
 * pcl_live_cluster - 3D map renders through pcl::visualization / VTK.
 */
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/visualization/pcl_visualizer.h>

#include <Eigen/Eigenvalues>

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkRenderWindow.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <pcl_live_cluster/io/run_output.h>
#include <pcl_live_cluster/visualization/cluster_palette.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <pcl_live_cluster/visualization/map_render.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

// Register VTK's OpenGL and FreeType implementations (object factories) here,
// rather than relying on PCL having done so: without FreeType text silently
// does not render.
VTK_MODULE_INIT (vtkRenderingOpenGL2);
VTK_MODULE_INIT (vtkRenderingFreeType);
VTK_MODULE_INIT (vtkInteractionStyle);

namespace pcl {
namespace live_cluster {
namespace {
bool
setError (std::string* error, const std::string& method, const std::string& message)
{
  PCL_ERROR ("[pcl::live_cluster::%s] %s\n", method.c_str(), message.c_str());
  if (error)
    *error = message;
  return false;
}

bool
finite3 (const Eigen::Vector3f& v)
{
  return std::isfinite (v.x()) && std::isfinite (v.y()) && std::isfinite (v.z());
}

/** Per-axis median: a centre that a few far outliers do not drag. */
Eigen::Vector3f
robustCentre (std::vector<Eigen::Vector3f> pts)
{
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  if (pts.empty())
    return c;
  for (int a = 0; a < 3; ++a) {
    auto mid = pts.begin() + pts.size() / 2;
    std::nth_element (pts.begin(),
                      mid,
                      pts.end(),
                      [a] (const Eigen::Vector3f& l, const Eigen::Vector3f& r) {
                        return l[a] < r[a];
                      });
    c[a] = (*mid)[a];
  }
  return c;
}

/** Lines with one colour per cell, as an actor. */
vtkSmartPointer<vtkActor>
lineActor (const std::vector<Eigen::Vector3f>& vertices,
           const std::vector<std::pair<int, int>>& segments,
           const std::vector<std::array<unsigned char, 3>>& colours,
           double width)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  for (const auto& v : vertices)
    points->InsertNextPoint (v.x(), v.y(), v.z());
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto rgb = vtkSmartPointer<vtkUnsignedCharArray>::New();
  rgb->SetNumberOfComponents (3);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const vtkIdType ids[2] = {segments[i].first, segments[i].second};
    lines->InsertNextCell (2, ids);
    rgb->InsertNextTypedTuple (colours[i].data());
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints (points);
  poly->SetLines (lines);
  poly->GetCellData()->SetScalars (rgb);
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData (poly);
  mapper->SetScalarModeToUseCellData();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper (mapper);
  actor->GetProperty()->SetLineWidth (static_cast<float> (width));
  actor->GetProperty()->LightingOff();
  return actor;
}

/** The oriented box of \a pts: principal axes of their covariance, the
 * central 90 % along each (a few stray features must not blow it up). Its
 * 8 corners, in the order of the bits (x, y, z) of the corner's index. */
std::array<Eigen::Vector3f, 8>
orientedBox (const std::vector<Eigen::Vector3f>& pts)
{
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (const auto& p : pts)
    mean += p;
  mean /= static_cast<float> (pts.size());
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  for (const auto& p : pts)
    cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig (cov);
  const Eigen::Matrix3f axes = eig.eigenvectors();
  Eigen::Vector3f lo, hi;
  for (int k = 0; k < 3; ++k) {
    std::vector<float> t;
    t.reserve (pts.size());
    for (const auto& p : pts)
      t.push_back ((p - mean).dot (axes.col (k)));
    std::sort (t.begin(), t.end());
    const std::size_t n = t.size();
    lo[k] = t[static_cast<std::size_t> (0.05 * static_cast<double> (n - 1))];
    hi[k] = t[static_cast<std::size_t> (0.95 * static_cast<double> (n - 1))];
    // A flat cluster (a poster) still gets a visible box.
    const float pad = std::max (0.005f, 0.05f * (hi[k] - lo[k]));
    lo[k] -= pad;
    hi[k] += pad;
  }
  std::array<Eigen::Vector3f, 8> corners;
  for (int c = 0; c < 8; ++c) {
    Eigen::Vector3f local (
        (c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]);
    corners[static_cast<std::size_t> (c)] = mean + axes * local;
  }
  return corners;
}

/** A wire box in the cluster's colour around each cluster of at least
 * \a min_features finite features, and its persistent id at the box's top. */
void
addClusterOutlines (const pcl::PointCloud<pcl::PointXYZRGBL>& map,
                    int min_features,
                    double point_size,
                    int image_height,
                    const Eigen::Vector3f& up,
                    float scene_radius,
                    vtkRenderer* renderer)
{
  std::map<std::uint32_t, std::vector<Eigen::Vector3f>> members;
  for (const auto& p : map)
    if (p.label != kUnlabelled && std::isfinite (p.x) && std::isfinite (p.y) &&
        std::isfinite (p.z))
      members[p.label].emplace_back (p.x, p.y, p.z);
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::pair<int, int>> segments;
  std::vector<std::array<unsigned char, 3>> colours;
  const int font = std::max (10, image_height / 50);
  for (const auto& [label, pts] : members) {
    if (pts.size() < static_cast<std::size_t> (min_features))
      continue;
    const auto corners = orientedBox (pts);
    // A cluster spread over much of the scene (a wall, the floor, stray
    // features) is no object: a box around it would hide the others.
    if ((corners[7] - corners[0]).norm() > 0.5f * scene_radius)
      continue;
    const PaletteColour c = clusterColour (label);
    const int base = static_cast<int> (vertices.size());
    vertices.insert (vertices.end(), corners.begin(), corners.end());
    for (int a = 0; a < 8; ++a)
      for (int bit = 1; bit < 8; bit <<= 1)
        if (!(a & bit)) { // the 12 edges: corners differing in one bit
          segments.emplace_back (base + a, base + (a | bit));
          colours.push_back ({c.r, c.g, c.b});
        }
    // The id at the box's highest corner in the view; a billboard faces the eye.
    Eigen::Vector3f anchor = corners[0];
    for (const auto& q : corners)
      if (q.dot (up) > anchor.dot (up))
        anchor = q;
    auto text = vtkSmartPointer<vtkBillboardTextActor3D>::New();
    text->SetInput (std::to_string (label).c_str());
    text->SetPosition (anchor.x(), anchor.y(), anchor.z());
    text->GetTextProperty()->SetFontSize (font);
    text->GetTextProperty()->SetColor (c.r / 255.0, c.g / 255.0, c.b / 255.0);
    text->GetTextProperty()->SetBold (1);
    renderer->AddActor (text);
  }
  if (!segments.empty())
    renderer->AddActor (
        lineActor (vertices, segments, colours, std::max (1.5, 0.5 * point_size)));
}
} // namespace

bool
parseImageSize (const std::string& text, int& width, int& height)
{
  const std::size_t x = text.find_first_of ("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size())
    return false;
  const std::string w = text.substr (0, x), h = text.substr (x + 1);
  if (w.find_first_not_of ("0123456789") != std::string::npos ||
      h.find_first_not_of ("0123456789") != std::string::npos || w.size() > 6 ||
      h.size() > 6)
    return false;
  const int wi = std::stoi (w), hi = std::stoi (h);
  if (wi < 1 || hi < 1 || wi > 16384 || hi > 16384)
    return false;
  width = wi;
  height = hi;
  return true;
}

bool
readTrajectoryCsv (const std::string& path,
                   std::vector<KeyframePose>& poses,
                   std::string* error)
{
  static const std::string method = "readTrajectoryCsv";
  // The run output's one reader (io/run_output.h); the poses checked here.
  std::vector<TrajectoryRow> rows;
  std::string why;
  if (!readTrajectoryRows (path, rows, &why))
    return setError (error, method, why);
  poses.clear();
  for (const auto& r : rows) {
    KeyframePose p;
    p.keyframe = static_cast<int> (r.keyframe);
    p.centre = r.centre;
    p.orientation = r.orientation;
    const float n = p.orientation.norm();
    if (!finite3 (p.centre) || !std::isfinite (n) || n < 1e-6f)
      return setError (error,
                       method,
                       path + ": keyframe " + std::to_string (r.keyframe) +
                           ": non-finite pose or zero quaternion");
    p.orientation.normalize();
    poses.push_back (p);
  }
  std::stable_sort (
      poses.begin(), poses.end(), [] (const KeyframePose& a, const KeyframePose& b) {
        return a.keyframe < b.keyframe;
      });
  return true;
}

bool
readTrajectory (const std::string& dir,
                std::vector<KeyframePose>& poses,
                std::string* error)
{
  static const std::string method = "readTrajectory";
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file (dir, ec) && fs::path (dir).extension() == ".csv")
    return readTrajectoryCsv (dir, poses, error);
  if (!fs::is_directory (dir, ec))
    return setError (
        error, method, dir + ": neither a directory nor a trajectory .csv");
  if (fs::exists (fs::path (dir) / "trajectory.csv", ec))
    return readTrajectoryCsv (
        (fs::path (dir) / "trajectory.csv").string(), poses, error);

  for (const fs::path& sub : {fs::path (dir), fs::path (dir) / "keyframes"}) {
    if (!fs::is_directory (sub, ec))
      continue;
    std::set<fs::path> files;
    for (const auto& e : fs::directory_iterator (sub, ec))
      if (e.is_regular_file() && e.path().extension() == ".pcd" &&
          e.path().filename() != "map.pcd")
        files.insert (e.path());
    if (files.empty())
      continue;
    poses.clear();
    pcl::PCDReader reader;
    int index = 0;
    for (const auto& f : files) {
      pcl::PCLPointCloud2 header;
      Eigen::Vector4f origin;
      Eigen::Quaternionf orientation;
      int version = 0, type = 0;
      unsigned int data_idx = 0;
      if (reader.readHeader (
              f.string(), header, origin, orientation, version, type, data_idx) < 0)
        return setError (
            error, method, f.string() + ": not a PCD file (header unreadable)");
      KeyframePose p;
      // The keyframe number is the last run of digits in the name, else the file's
      // rank.
      const std::string stem = f.stem().string();
      const std::size_t last = stem.find_last_of ("0123456789");
      p.keyframe = index;
      if (last != std::string::npos) {
        std::size_t first = last;
        while (first > 0 && std::isdigit (static_cast<unsigned char> (stem[first - 1])))
          --first;
        if (last - first < 9)
          p.keyframe = std::stoi (stem.substr (first, last - first + 1));
      }
      p.centre = origin.head<3>();
      p.orientation = orientation;
      const float n = orientation.norm();
      if (!finite3 (p.centre) || !std::isfinite (n) || n < 1e-6f)
        return setError (error, method, f.string() + ": non-finite VIEWPOINT");
      p.orientation.normalize();
      poses.push_back (p);
      ++index;
    }
    return true;
  }
  return setError (
      error, method, dir + ": has neither trajectory.csv nor keyframe PCD files");
}

bool
renderMap (const pcl::PointCloud<pcl::PointXYZRGBL>& map,
           const std::vector<KeyframePose>& trajectory,
           const MapRenderOptions& o,
           const std::string& png_path,
           std::string* error)
{
  static const std::string method = "renderMap";
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    return setError (error, method, "image size must be 1..16384 pixels per side");
  if (!std::isfinite (o.azimuth_deg) || !std::isfinite (o.elevation_deg) ||
      !(o.point_size >= 0.0) || !(o.frustum_depth >= 0.0) ||
      !(o.surroundings_colour >= 0.0 && o.surroundings_colour <= 1.0) ||
      o.outline_min_features < 1)
    return setError (
        error,
        method,
        "azimuth / elevation must be finite, point size and frustum depth >= 0, "
        "surroundings colour in [0, 1], outline_min_features >= 1");
  {
    const std::filesystem::path parent = std::filesystem::path (png_path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory (parent, ec))
      return setError (error, method, png_path + ": the directory does not exist");
  }
  // VTK aborts the process when it cannot open a display; refuse first.
  // The probe stays connected until VTK is done (see XConnection).
  const char* display = std::getenv ("DISPLAY");
  const XConnection probe (display ? display : "");
  if (!probe.ok())
    return setError (error, method, HeadlessDisplay::kHelp);

  // ---- geometry of the scene: robust centre and radius
  std::vector<Eigen::Vector3f> pts;
  pts.reserve (map.size());
  for (const auto& p : map)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      pts.emplace_back (p.x, p.y, p.z);
  std::vector<Eigen::Vector3f> cams;
  for (const auto& t : trajectory)
    cams.push_back (t.centre);
  Eigen::Vector3f centre = robustCentre (pts.empty() ? cams : pts);
  float radius = 0.0f;
  if (!pts.empty()) {
    std::vector<float> d;
    d.reserve (pts.size());
    for (const auto& p : pts)
      d.push_back ((p - centre).norm());
    auto q = d.begin() +
             static_cast<std::ptrdiff_t> (0.95 * static_cast<double> (d.size() - 1));
    std::nth_element (d.begin(), q, d.end());
    radius = *q;
  }
  if (o.draw_trajectory)
    for (const auto& c : cams)
      radius = std::max (radius, (c - centre).norm());
  if (!(radius > 1e-6f))
    radius = 1.0f;

  // ---- view: behind and above the mean camera, looking at the map centre
  Eigen::Vector3f forward (0.0f, 0.0f, 1.0f), up (0.0f, -1.0f, 0.0f);
  if (!trajectory.empty()) {
    Eigen::Vector3f f = Eigen::Vector3f::Zero(), u = Eigen::Vector3f::Zero();
    for (const auto& t : trajectory) {
      f += t.orientation * Eigen::Vector3f::UnitZ();
      u -= t.orientation * Eigen::Vector3f::UnitY();
    }
    u -= u.dot (f.normalized()) * f.normalized();
    if (f.norm() > 1e-3f && u.norm() > 1e-3f) {
      forward = f.normalized();
      up = u.normalized();
    }
  }
  const Eigen::Vector3f right = forward.cross (up).normalized();
  constexpr double kDeg = M_PI / 180.0;
  const double base_elevation = 30.0;
  const double el =
      std::max (-89.0, std::min (89.0, base_elevation + o.elevation_deg)) * kDeg;
  const double az = o.azimuth_deg * kDeg;
  const Eigen::Vector3f horizontal = (static_cast<float> (std::cos (az)) * -forward +
                                      static_cast<float> (std::sin (az)) * right)
                                         .normalized();
  const Eigen::Vector3f offset = (static_cast<float> (std::cos (el)) * horizontal +
                                  static_cast<float> (std::sin (el)) * up)
                                     .normalized();

  const int viewports = o.show_original ? 2 : 1;
  const double aspect = static_cast<double> (o.width) / viewports / o.height;
  const double view_angle = 30.0; // VTK's vertical view angle, degrees
  const double tan_v = std::tan (0.5 * view_angle * kDeg);
  const double tan_h = tan_v * aspect;

  // Fit the view to what is shown: the points within the robust radius and
  // the cameras. First centre their screen-plane extent, then back off until
  // every one of them is inside the frustum of the virtual camera.
  const Eigen::Vector3f view_up = (up - up.dot (offset) * offset).normalized();
  const Eigen::Vector3f view_right = (-offset).cross (view_up).normalized();
  std::vector<Eigen::Vector3f> fit;
  for (const auto& p : pts)
    if ((p - centre).norm() <= radius)
      fit.push_back (p);
  if (o.draw_trajectory)
    fit.insert (fit.end(), cams.begin(), cams.end());
  if (fit.empty())
    fit.push_back (centre);
  float x0 = std::numeric_limits<float>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& q : fit) {
    const Eigen::Vector3f d = q - centre;
    x0 = std::min (x0, d.dot (view_right));
    x1 = std::max (x1, d.dot (view_right));
    y0 = std::min (y0, d.dot (view_up));
    y1 = std::max (y1, d.dot (view_up));
  }
  const Eigen::Vector3f focal =
      centre + 0.5f * (x0 + x1) * view_right + 0.5f * (y0 + y1) * view_up;
  double distance = 0.0;
  for (const auto& q : fit) {
    const Eigen::Vector3f d = q - focal;
    const double z = d.dot (offset);
    distance = std::max ({distance,
                          z + std::abs (d.dot (view_right)) / tan_h,
                          z + std::abs (d.dot (view_up)) / tan_v});
  }
  // A margin, and never so close that the fitted points reach the eye.
  distance = std::max (1.06 * distance, 0.05 * static_cast<double> (radius));
  const Eigen::Vector3f eye = focal + static_cast<float> (distance) * offset;

  // ---- VTK scene
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering (1);
  window->SetSize (o.width, o.height);
  window->AddRenderer (renderer);
  pcl::visualization::PCLVisualizer viz (
      renderer, window, "pcl_live_cluster map", false);
  viz.setShowFPS (false);
  // PCLVisualizer's constructor resizes the window (to half the screen).
  window->SetSize (o.width, o.height);
  int v_clusters = 0, v_original = 0;
  if (o.show_original) {
    viz.createViewPort (0.0, 0.0, 0.5, 1.0, v_clusters);
    viz.createViewPort (0.5, 0.0, 1.0, 1.0, v_original);
  }
  viz.setBackgroundColor (o.background[0], o.background[1], o.background[2]);

  pcl::PointCloud<pcl::PointXYZRGB>::Ptr by_cluster (
      new pcl::PointCloud<pcl::PointXYZRGB>);
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr original (
      new pcl::PointCloud<pcl::PointXYZRGB>);
  std::set<std::uint32_t> labels;
  for (const auto& p : map) {
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      continue;
    pcl::PointXYZRGB q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    const PaletteColour c = clusterColour (p.label);
    q.r = c.r;
    q.g = c.g;
    q.b = c.b;
    by_cluster->push_back (q);
    q.r = p.r;
    q.g = p.g;
    q.b = p.b;
    original->push_back (q);
    if (p.label != kUnlabelled)
      labels.insert (p.label);
  }
  const double point_size =
      o.point_size > 0.0
          ? o.point_size
          : std::max (2.0, std::min (8.0, std::round (o.height / 240.0)));
  if (!by_cluster->empty()) {
    pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> h1 (
        by_cluster);
    viz.addPointCloud<pcl::PointXYZRGB> (by_cluster, h1, "clusters", v_clusters);
    viz.setPointCloudRenderingProperties (
        pcl::visualization::PCL_VISUALIZER_POINT_SIZE, point_size, "clusters");
    if (o.show_original) {
      pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> h2 (
          original);
      viz.addPointCloud<pcl::PointXYZRGB> (original, h2, "original", v_original);
      viz.setPointCloudRenderingProperties (
          pcl::visualization::PCL_VISUALIZER_POINT_SIZE, point_size, "original");
    }
  }

  if (o.surroundings && !o.surroundings->empty()) {
    // Faint: the points' colour blended towards a grey a little off the
    // background, drawn smaller than the features.
    const double bg =
        0.299 * o.background[0] + 0.587 * o.background[1] + 0.114 * o.background[2];
    const double grey = 255.0 * (bg < 0.5 ? bg + 0.25 : bg - 0.25);
    const double a = o.surroundings_colour;
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr faint (
        new pcl::PointCloud<pcl::PointXYZRGB> (*o.surroundings));
    // Pushed back from the eye by 1 % of the scene's radius, so the features,
    // which lie on these same surfaces, are drawn in front of them.
    const float back = 0.01f * radius;
    for (auto& p : *faint) {
      const Eigen::Vector3f v = p.getVector3fMap() - eye;
      if (v.norm() > 0.0f)
        p.getVector3fMap() += back * v.normalized();
      p.r = static_cast<std::uint8_t> (a * p.r + (1.0 - a) * grey);
      p.g = static_cast<std::uint8_t> (a * p.g + (1.0 - a) * grey);
      p.b = static_cast<std::uint8_t> (a * p.b + (1.0 - a) * grey);
    }
    const double small = std::max (2.0, 0.75 * point_size);
    pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> hs (faint);
    viz.addPointCloud<pcl::PointXYZRGB> (faint, hs, "surroundings", v_clusters);
    viz.setPointCloudRenderingProperties (
        pcl::visualization::PCL_VISUALIZER_POINT_SIZE, small, "surroundings");
    if (o.show_original) {
      pcl::visualization::PointCloudColorHandlerRGBField<pcl::PointXYZRGB> ho (
          o.surroundings);
      viz.addPointCloud<pcl::PointXYZRGB> (
          o.surroundings, ho, "surroundings_original", v_original);
      viz.setPointCloudRenderingProperties (
          pcl::visualization::PCL_VISUALIZER_POINT_SIZE,
          small,
          "surroundings_original");
    }
  }

  // Collect the renderers the map is shown in (the first, full-window one
  // stays hidden behind the two viewports when there are two).
  std::vector<vtkRenderer*> shown;
  {
    vtkRendererCollection* rens = viz.getRendererCollection();
    rens->InitTraversal();
    int i = 0;
    while (vtkRenderer* r = rens->GetNextItem()) {
      if (!o.show_original || i > 0)
        shown.push_back (r);
      ++i;
    }
  }

  const bool dark =
      0.299 * o.background[0] + 0.587 * o.background[1] + 0.114 * o.background[2] < 0.5;
  if (o.draw_trajectory && !trajectory.empty()) {
    const std::array<unsigned char, 3> path_colour =
        dark ? std::array<unsigned char, 3>{255, 255, 255}
             : std::array<unsigned char, 3>{20, 20, 20};
    std::vector<Eigen::Vector3f> vertices;
    std::vector<std::pair<int, int>> segments;
    std::vector<std::array<unsigned char, 3>> colours;
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      vertices.push_back (trajectory[i].centre);
      if (i > 0) {
        segments.emplace_back (static_cast<int> (i - 1), static_cast<int> (i));
        colours.push_back (path_colour);
      }
    }
    auto path_actor =
        lineActor (vertices, segments, colours, std::max (2.0, point_size * 0.6));

    // Frustums: a 4:3 pyramid per keyframe, shaded from light blue (first
    // keyframe) to light orange (last) so the direction of travel shows.
    // Default depth: twice the median step between keyframes, so neighbouring
    // frustums barely overlap, kept within 3 % .. 8 % of the fitted radius so
    // they stay visible without hiding the map.
    float depth = 0.08f * radius;
    if (o.frustum_depth > 0.0)
      depth = static_cast<float> (o.frustum_depth);
    else if (trajectory.size() > 1) {
      std::vector<float> steps;
      for (std::size_t i = 1; i < trajectory.size(); ++i)
        steps.push_back ((trajectory[i].centre - trajectory[i - 1].centre).norm());
      std::nth_element (steps.begin(), steps.begin() + steps.size() / 2, steps.end());
      depth = std::max (0.03f * radius,
                        std::min (0.08f * radius, 2.0f * steps[steps.size() / 2]));
    }
    const float hw = 0.6f * depth, hh = 0.45f * depth;
    vertices.clear();
    segments.clear();
    colours.clear();
    const std::array<float, 3> c0 = {120.0f, 190.0f, 255.0f},
                               c1 = {255.0f, 190.0f, 110.0f};
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      const float t =
          trajectory.size() > 1
              ? static_cast<float> (i) / static_cast<float> (trajectory.size() - 1)
              : 0.0f;
      std::array<unsigned char, 3> col;
      for (int k = 0; k < 3; ++k)
        col[k] = static_cast<unsigned char> (c0[k] + t * (c1[k] - c0[k]));
      if (!dark)
        for (auto& ch : col)
          ch = static_cast<unsigned char> (ch * 0.6f);
      const auto& pose = trajectory[i];
      const int base = static_cast<int> (vertices.size());
      vertices.push_back (pose.centre);
      for (const auto& corner : {Eigen::Vector3f (-hw, -hh, depth),
                                 Eigen::Vector3f (hw, -hh, depth),
                                 Eigen::Vector3f (hw, hh, depth),
                                 Eigen::Vector3f (-hw, hh, depth)})
        vertices.push_back (pose.centre + pose.orientation * corner);
      for (int k = 0; k < 4; ++k) {
        segments.emplace_back (base, base + 1 + k);
        segments.emplace_back (base + 1 + k, base + 1 + (k + 1) % 4);
        colours.push_back (col);
        colours.push_back (col);
      }
    }
    auto frustum_actor = lineActor (vertices, segments, colours, 1.5);
    for (vtkRenderer* r : shown) {
      r->AddActor (frustum_actor);
      r->AddActor (path_actor);
    }
  }

  if (o.outlines && !shown.empty())
    addClusterOutlines (
        map, o.outline_min_features, point_size, o.height, up, radius, shown[0]);

  // One camera for all viewports, so both show the same view.
  auto camera = vtkSmartPointer<vtkCamera>::New();
  camera->SetPosition (eye.x(), eye.y(), eye.z());
  camera->SetFocalPoint (focal.x(), focal.y(), focal.z());
  camera->SetViewUp (up.x(), up.y(), up.z());
  camera->OrthogonalizeViewUp();
  camera->SetViewAngle (view_angle);
  for (vtkRenderer* r : shown) {
    r->SetActiveCamera (camera);
    r->ResetCameraClippingRange();
  }
  // The clipping range must hold everything, even far outliers and cameras
  // behind the virtual eye's focal plane.
  camera->SetClippingRange (0.01 * distance, distance + 50.0 * radius);

  if (o.titles && !shown.empty()) {
    const int font = std::max (12, o.height / 40);
    const double ink = dark ? 0.92 : 0.1;
    char text[160];
    std::snprintf (text,
                   sizeof (text),
                   "%zu features, %zu clusters, %zu keyframes",
                   by_cluster->size(),
                   labels.size(),
                   trajectory.size());
    for (std::size_t i = 0; i < shown.size(); ++i) {
      // vtkTextActor directly: PCLVisualizer::addText did not show up in
      // off-screen captures.
      auto caption = vtkSmartPointer<vtkTextActor>::New();
      caption->SetInput (i == 0 ? text : "original colours");
      caption->SetPosition (font / 2, o.height - font - font / 2);
      caption->GetTextProperty()->SetFontSize (font);
      caption->GetTextProperty()->SetColor (ink, ink, ink);
      shown[i]->AddActor2D (caption);
    }
  }

  window->SetSize (o.width, o.height);
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput (window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName (png_path.c_str());
  writer->SetInputConnection (grab->GetOutputPort());
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists (png_path, ec) ||
      std::filesystem::file_size (png_path, ec) == 0)
    return setError (error, method, png_path + ": cannot write the PNG");
  return true;
}

} // namespace live_cluster
} // namespace pcl
