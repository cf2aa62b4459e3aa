#include "arm_agent/sim/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace drc::arm::sim {
namespace {

constexpr double kNearM = 0.005;
constexpr int kShiftBits = 4;
constexpr double kShiftScale = 1 << kShiftBits;
constexpr double kAmbient = 0.55;
constexpr double kDiffuse = 0.45;

const cv::Scalar kFloor(105, 105, 105);
const cv::Scalar kRope(185, 185, 185);
const cv::Scalar kHook(90, 90, 90);
const cv::Scalar kCrate(70, 70, 70);
const cv::Scalar kCrateInside(35, 35, 35);
const cv::Scalar kBoard(225, 225, 225);
const cv::Scalar kGripperBody(35, 35, 35);
const cv::Scalar kFinger(70, 70, 70);
const cv::Scalar kCloth(215, 215, 215);

Eigen::Vector3d LightDirection() { return Eigen::Vector3d(0.2, -0.3, 1.0).normalized(); }

cv::Scalar Shade(const cv::Scalar& colour, const Eigen::Vector3d& normal_world) {
  const double factor = kAmbient + kDiffuse * std::max(0.0, normal_world.dot(LightDirection()));
  return cv::Scalar(colour[0] * factor, colour[1] * factor, colour[2] * factor);
}

cv::Scalar ToScalar(const std::array<uint8_t, 3>& bgr) {
  return cv::Scalar(bgr[0], bgr[1], bgr[2]);
}

// Something to draw and the camera-frame depth that orders it (far first).
struct Item {
  double depth;
  std::function<void(cv::Mat&)> draw;
};

// Sutherland-Hodgman against the plane z = kNearM in the camera frame.
std::vector<Eigen::Vector3d> ClipNear(const std::vector<Eigen::Vector3d>& polygon) {
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector3d& a = polygon[i];
    const Eigen::Vector3d& b = polygon[(i + 1) % polygon.size()];
    const bool a_in = a.z() >= kNearM;
    const bool b_in = b.z() >= kNearM;
    if (a_in) out.push_back(a);
    if (a_in != b_in) {
      const double t = (kNearM - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

cv::Point FixedPoint(const Eigen::Vector2d& pixel) {
  return cv::Point(static_cast<int>(std::lround(pixel.x() * kShiftScale)),
                   static_cast<int>(std::lround(pixel.y() * kShiftScale)));
}

void FillPolygon(cv::Mat& image, const PinholeCamera& camera,
                 const std::vector<Eigen::Vector3d>& world_points, const cv::Scalar& colour) {
  std::vector<Eigen::Vector3d> camera_points;
  camera_points.reserve(world_points.size());
  for (const Eigen::Vector3d& p : world_points) camera_points.push_back(camera.ToCamera(p));
  const std::vector<Eigen::Vector3d> clipped = ClipNear(camera_points);
  if (clipped.size() < 3) return;
  std::vector<cv::Point> pixels;
  pixels.reserve(clipped.size());
  for (const Eigen::Vector3d& p : clipped) {
    Eigen::Vector2d pixel = camera.Project(p);
    // Keep fixed-point coordinates far from overflow for points near the near plane.
    pixel = pixel.cwiseMax(Eigen::Vector2d(-1e4, -1e4)).cwiseMin(Eigen::Vector2d(1e4, 1e4));
    pixels.push_back(FixedPoint(pixel));
  }
  cv::fillConvexPoly(image, pixels, colour, cv::LINE_8, kShiftBits);
}

double DepthOf(const PinholeCamera& camera, const Eigen::Vector3d& world) {
  return camera.ToCamera(world).z();
}

// An oriented box's visible faces as items.
void AddBox(std::vector<Item>& items, const PinholeCamera& camera, const core::Pose& pose,
            const Eigen::Vector3d& half_extent, const cv::Scalar& colour) {
  const Eigen::Matrix3d rotation = pose.rotation.toRotationMatrix();
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const Eigen::Vector3d normal = sign * rotation.col(axis);
      const Eigen::Vector3d centre = pose.translation_m + normal * half_extent[axis];
      if (normal.dot(camera.position_m() - centre) <= 0.0) continue;
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      const Eigen::Vector3d du = rotation.col(u) * half_extent[u];
      const Eigen::Vector3d dv = rotation.col(v) * half_extent[v];
      std::vector<Eigen::Vector3d> corners = {centre - du - dv, centre + du - dv, centre + du + dv,
                                              centre - du + dv};
      const cv::Scalar shaded = Shade(colour, normal);
      items.push_back({DepthOf(camera, centre), [&camera, corners, shaded](cv::Mat& image) {
                         FillPolygon(image, camera, corners, shaded);
                       }});
    }
  }
}

void DrawSegment(cv::Mat& image, const PinholeCamera& camera, const Eigen::Vector3d& a_world,
                 const Eigen::Vector3d& b_world, double thickness_m, const cv::Scalar& colour) {
  Eigen::Vector3d a = camera.ToCamera(a_world);
  Eigen::Vector3d b = camera.ToCamera(b_world);
  if (a.z() < kNearM && b.z() < kNearM) return;
  if (a.z() < kNearM) a = a + (kNearM - a.z()) / (b.z() - a.z()) * (b - a);
  if (b.z() < kNearM) b = b + (kNearM - b.z()) / (a.z() - b.z()) * (a - b);
  const double depth = 0.5 * (a.z() + b.z());
  const int thickness = std::max(1, static_cast<int>(std::lround(camera.fx * thickness_m / depth)));
  cv::line(image, FixedPoint(camera.Project(a)), FixedPoint(camera.Project(b)), colour, thickness,
           cv::LINE_8, kShiftBits);
}

// A sphere as a circle of radius f r / Z around its centre's projection, Lambert-shaded.
void DrawSphere(cv::Mat& image, const PinholeCamera& camera, const Eigen::Vector3d& centre_world,
                double radius_m, const cv::Scalar& colour) {
  const Eigen::Vector3d centre = camera.ToCamera(centre_world);
  if (centre.z() < radius_m + kNearM) return;
  const Eigen::Vector2d pixel = camera.Project(centre);
  const double radius_px = camera.fx * radius_m / centre.z();
  const Eigen::Vector3d light = camera.world_from_camera.rotation.inverse() * LightDirection();
  const int x0 = std::max(0, static_cast<int>(std::floor(pixel.x() - radius_px)));
  const int x1 = std::min(image.cols - 1, static_cast<int>(std::ceil(pixel.x() + radius_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor(pixel.y() - radius_px)));
  const int y1 = std::min(image.rows - 1, static_cast<int>(std::ceil(pixel.y() + radius_px)));
  const double r2 = radius_px * radius_px;
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      const double du = x - pixel.x();
      const double dv = y - pixel.y();
      const double d2 = du * du + dv * dv;
      if (d2 > r2) continue;
      const Eigen::Vector3d normal(du / radius_px, dv / radius_px,
                                   -std::sqrt(std::max(0.0, 1.0 - d2 / r2)));
      const double factor = kAmbient + kDiffuse * std::max(0.0, normal.dot(light));
      for (int c = 0; c < 3; ++c) row[x][c] = cv::saturate_cast<uint8_t>(colour[c] * factor);
    }
  }
}

// The stain's remaining ink, mapped onto the image through the board plane's homography.
void DrawStain(cv::Mat& image, const PinholeCamera& camera, const Stain& stain, double board_y_m,
               const cv::Scalar& ink_colour) {
  if (stain.side_cells == 0) return;
  const int side = stain.side_cells;
  // Texture pixel (c, r) has its centre at cell (c, r); corners at -0.5 and side - 0.5.
  const std::array<Eigen::Vector2d, 4> texture_corners = {
      Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(side - 0.5, -0.5),
      Eigen::Vector2d(side - 0.5, side - 0.5), Eigen::Vector2d(-0.5, side - 0.5)};
  std::array<cv::Point2f, 4> source;
  std::array<cv::Point2f, 4> target;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d xz = stain.origin_xz_m + stain.cell_m * texture_corners[i];
    const Eigen::Vector3d camera_point =
        camera.ToCamera(Eigen::Vector3d(xz.x(), board_y_m, xz.y()));
    if (camera_point.z() < kNearM) return;
    const Eigen::Vector2d pixel = camera.Project(camera_point);
    // Both sides use the pixel-centre convention warpPerspective samples in.
    source[i] = cv::Point2f(static_cast<float>(texture_corners[i].x()),
                            static_cast<float>(texture_corners[i].y()));
    target[i] = cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
  }
  const cv::Rect bounds = cv::boundingRect(std::vector<cv::Point2f>(target.begin(), target.end())) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (bounds.area() == 0) return;
  for (cv::Point2f& point : target)
    point -= cv::Point2f(static_cast<float>(bounds.x), static_cast<float>(bounds.y));
  const cv::Mat homography = cv::getPerspectiveTransform(source.data(), target.data());
  cv::Mat ink(side, side, CV_8U);
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c)
      ink.at<uint8_t>(r, c) = stain.ink[static_cast<size_t>(r) * side + c] ? 255 : 0;
  }
  cv::Mat warped;
  cv::warpPerspective(ink, warped, homography, bounds.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      0);
  cv::Mat roi = image(bounds);
  for (int y = 0; y < roi.rows; ++y) {
    const uint8_t* alpha_row = warped.ptr<uint8_t>(y);
    cv::Vec3b* row = roi.ptr<cv::Vec3b>(y);
    for (int x = 0; x < roi.cols; ++x) {
      const double alpha = alpha_row[x] / 255.0;
      if (alpha <= 0.0) continue;
      for (int c = 0; c < 3; ++c) {
        row[x][c] = cv::saturate_cast<uint8_t>(alpha * ink_colour[c] + (1.0 - alpha) * row[x][c]);
      }
    }
  }
}

void AddGripper(std::vector<Item>& items, const SimWorld& world, const PinholeCamera& camera) {
  const core::Pose tcp = world.actual_pose();
  const GripperParams& g = world.params().gripper;
  const auto at = [&tcp](const Eigen::Vector3d& local) {
    core::Pose pose = tcp;
    pose.translation_m = tcp.translation_m + tcp.rotation * local;
    return pose;
  };
  const double half_length = 0.5 * g.finger_length_m;
  if (world.task() == Task::kHarvest) {
    AddBox(items, camera, at(Eigen::Vector3d(0.0, -half_length - 0.02, 0.0)),
           Eigen::Vector3d(0.022, 0.02, 0.008), kGripperBody);
    for (int side = -1; side <= 1; side += 2) {
      const double x = side * (0.5 * world.aperture_m() + 0.5 * g.jaw_thickness_m);
      AddBox(items, camera, at(Eigen::Vector3d(x, 0.0, 0.0)),
             Eigen::Vector3d(0.5 * g.jaw_thickness_m, half_length, 0.5 * g.pad_height_m), kFinger);
    }
  } else {
    const WipeParams& w = world.params().wipe;
    AddBox(items, camera, at(Eigen::Vector3d(0.0, -0.03 - 0.02, 0.0)),
           Eigen::Vector3d(0.022, 0.02, 0.008), kGripperBody);
    AddBox(items, camera, at(Eigen::Vector3d(0.0, -0.015, 0.0)),
           Eigen::Vector3d(0.5 * w.patch_width_m, 0.015, 0.5 * w.patch_height_m), kCloth);
  }
}

void AddHarvestScene(std::vector<Item>& items, const SimWorld& world, const PinholeCamera& camera) {
  const HarvestParams& h = world.params().harvest;
  // Rope.
  constexpr int kRopeSegments = 32;
  for (int i = 0; i < kRopeSegments; ++i) {
    const double x0 = -h.rope_anchor_x_m + 2.0 * h.rope_anchor_x_m * i / kRopeSegments;
    const double x1 = -h.rope_anchor_x_m + 2.0 * h.rope_anchor_x_m * (i + 1) / kRopeSegments;
    const Eigen::Vector3d a(x0, h.rope_y_m, world.RopeZ(x0));
    const Eigen::Vector3d b(x1, h.rope_y_m, world.RopeZ(x1));
    items.push_back({DepthOf(camera, 0.5 * (a + b)), [&camera, a, b, &h](cv::Mat& image) {
                       DrawSegment(image, camera, a, b, h.rope_thickness_m, kRope);
                     }});
  }
  // Crate: walls and rim as one item, the opening drawn on top.
  const double base = h.box_base_z_m;
  const double top = base + h.box_height_m;
  const Eigen::Vector3d crate_centre(h.box_center_xy_m.x(), h.box_center_xy_m.y(),
                                     0.5 * (base + top));
  std::vector<Item> crate;
  core::Pose crate_pose;
  crate_pose.translation_m = crate_centre;
  AddBox(crate, camera, crate_pose,
         Eigen::Vector3d(0.5 * h.box_outer_m, 0.5 * h.box_outer_m, 0.5 * h.box_height_m), kCrate);
  std::sort(crate.begin(), crate.end(),
            [](const Item& a, const Item& b) { return a.depth > b.depth; });
  const double crate_depth =
      DepthOf(camera, Eigen::Vector3d(crate_centre.x(), crate_centre.y(), top));
  const double inner = 0.5 * h.box_inner_m;
  const Eigen::Vector2d c = h.box_center_xy_m;
  const std::vector<Eigen::Vector3d> opening = {{c.x() - inner, c.y() - inner, top},
                                                {c.x() + inner, c.y() - inner, top},
                                                {c.x() + inner, c.y() + inner, top},
                                                {c.x() - inner, c.y() + inner, top}};
  const bool sees_opening = camera.position_m().z() > top;
  items.push_back({crate_depth, [crate, &camera, opening, sees_opening](cv::Mat& image) {
                     for (const Item& face : crate) face.draw(image);
                     if (sees_opening) FillPolygon(image, camera, opening, kCrateInside);
                   }});
  // Fruit and hook.
  const Eigen::Vector3d fruit = world.fruit_center_m();
  const double radius = world.fruit_radius_m();
  const Eigen::Vector3d curl = world.hook_curl_m();
  const Eigen::Vector3d fruit_top = fruit + Eigen::Vector3d(0.0, 0.0, radius);
  const Eigen::Vector3d curl_top = curl + Eigen::Vector3d(0.0, 0.0, h.rope_thickness_m);
  const Eigen::Vector3d curl_tip = curl_top + Eigen::Vector3d(0.0, 0.006, -0.006);
  const cv::Scalar colour = ToScalar(world.fruit().bgr);
  const double fruit_depth =
      world.fruit_state() == FruitState::kInBox ? crate_depth - 1e-4 : DepthOf(camera, fruit);
  items.push_back({fruit_depth, [&camera, fruit, radius, colour](cv::Mat& image) {
                     DrawSphere(image, camera, fruit, radius, colour);
                   }});
  items.push_back({DepthOf(camera, 0.5 * (fruit_top + curl_top)),
                   [&camera, fruit_top, curl_top, curl_tip](cv::Mat& image) {
                     DrawSegment(image, camera, fruit_top, curl_top, 0.0015, kHook);
                     DrawSegment(image, camera, curl_top, curl_tip, 0.0015, kHook);
                   }});
}

void AddWipeScene(std::vector<Item>& items, const SimWorld& world, const PinholeCamera& camera) {
  const WipeParams& w = world.params().wipe;
  const double y = w.board_y_m;
  const std::vector<Eigen::Vector3d> face = {{w.board_min_x_m, y, w.board_min_z_m},
                                             {w.board_max_x_m, y, w.board_min_z_m},
                                             {w.board_max_x_m, y, w.board_max_z_m},
                                             {w.board_min_x_m, y, w.board_max_z_m}};
  const double y1 = y + w.board_thickness_m;
  const std::vector<Eigen::Vector3d> top = {{w.board_min_x_m, y, w.board_max_z_m},
                                            {w.board_max_x_m, y, w.board_max_z_m},
                                            {w.board_max_x_m, y1, w.board_max_z_m},
                                            {w.board_min_x_m, y1, w.board_max_z_m}};
  const bool sees_face = camera.position_m().y() < y;
  const bool sees_top = camera.position_m().z() > w.board_max_z_m;
  const cv::Scalar ink = ToScalar(w.stain_bgr);
  const Stain* stain = &world.stain();
  // The board is the farthest thing in the wrist view; draw it first.
  items.push_back({1e9, [&camera, face, top, sees_face, sees_top, stain, y, ink](cv::Mat& image) {
                     if (sees_face) {
                       FillPolygon(image, camera, face, kBoard);
                       DrawStain(image, camera, *stain, y, ink);
                     }
                     if (sees_top)
                       FillPolygon(image, camera, top, Shade(kBoard, Eigen::Vector3d::UnitZ()));
                   }});
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Sensor noise comes from a table of rounded Gaussian samples, made once per sigma, instead of a
// Gaussian draw per pixel and channel (which took most of a frame's time). Each image row reads a
// contiguous stretch of the table starting at a place drawn from the frame's seed and the row, so
// a frame's noise is as reproducible as before, rows and frames are independent draws of
// positions in a table of a million samples, and the per-pixel statistics are those of the
// rounded N(0, sigma) the renderer always added. Values are kept within +-255, beyond which the
// saturating add is the same.
constexpr size_t kNoiseTableSize = size_t{1} << 20;

const std::vector<int16_t>& NoiseTable(double sigma) {
  static std::mutex mutex;
  static std::map<double, std::unique_ptr<const std::vector<int16_t>>> tables;
  std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<const std::vector<int16_t>>& table = tables[sigma];
  if (!table) {
    cv::Mat samples(1, static_cast<int>(kNoiseTableSize), CV_16S);
    cv::RNG rng(0x5EED0FD015Eull);
    rng.fill(samples, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
    auto values = std::make_unique<std::vector<int16_t>>(kNoiseTableSize);
    const int16_t* source = samples.ptr<int16_t>(0);
    for (size_t i = 0; i < kNoiseTableSize; ++i) {
      (*values)[i] = static_cast<int16_t>(std::clamp<int>(source[i], -255, 255));
    }
    table = std::move(values);
  }
  return *table;
}

// image[i] = saturate(image[i] + noise[i]) over one row. Blocks of fixed length let the compiler
// vectorise the loop.
void AddNoiseRow(uint8_t* __restrict pixels, const int16_t* __restrict noise, size_t count) {
  constexpr size_t kBlock = 32;
  size_t i = 0;
  for (; i + kBlock <= count; i += kBlock) {
    for (size_t j = 0; j < kBlock; ++j) {
      const int value = pixels[i + j] + noise[i + j];
      pixels[i + j] = static_cast<uint8_t>(std::min(255, std::max(0, value)));
    }
  }
  for (; i < count; ++i) {
    const int value = pixels[i] + noise[i];
    pixels[i] = static_cast<uint8_t>(std::min(255, std::max(0, value)));
  }
}

void AddNoise(cv::Mat& image, double sigma, uint64_t seed) {
  if (sigma <= 0.0) return;
  const std::vector<int16_t>& table = NoiseTable(sigma);
  const size_t row_values = static_cast<size_t>(image.cols) * image.channels();
  if (row_values > kNoiseTableSize) return;
  const uint64_t positions = kNoiseTableSize - row_values + 1;
  for (int y = 0; y < image.rows; ++y) {
    const uint64_t start = SplitMix64(seed + static_cast<uint64_t>(y)) % positions;
    AddNoiseRow(image.ptr<uint8_t>(y), table.data() + start, row_values);
  }
}

}  // namespace

void RenderView(const SimWorld& world, const PinholeCamera& camera, bool wrist_view,
                cv::Mat& image) {
  image.create(camera.height, camera.width, CV_8UC3);
  if (wrist_view) {
    // A grey gradient: every channel of a row has the same level, so a row is one memset.
    const size_t row_bytes = static_cast<size_t>(image.cols) * 3;
    for (int y = 0; y < image.rows; ++y) {
      const double level = 150.0 - 30.0 * y / std::max(1, image.rows - 1);
      std::memset(image.ptr<uint8_t>(y), cv::saturate_cast<uint8_t>(level), row_bytes);
    }
  } else {
    image.setTo(kFloor);
  }
  std::vector<Item> items;
  if (world.task() == Task::kHarvest) {
    AddHarvestScene(items, world, camera);
  } else {
    AddWipeScene(items, world, camera);
  }
  AddGripper(items, world, camera);
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.depth > b.depth; });
  for (const Item& item : items) item.draw(image);
}

CameraImages RenderCameras(const SimWorld& world, uint64_t frame_index,
                           const RenderOptions& options) {
  CameraImages images;
  images.stamp_ns = world.stamp_ns();
  RenderView(world, TopCamera(), /*wrist_view=*/false, images.top);
  const PinholeCamera wrist = WristCamera(world.actual_pose());
  RenderView(world, wrist, /*wrist_view=*/true, images.wrist);
  const int strip = options.mirrors.strip_px;
  if (strip > 0) {
    for (int side = -1; side <= 1; side += 2) {
      cv::Mat view;
      RenderView(world, MirrorCamera(wrist, options.mirrors, side), /*wrist_view=*/true, view);
      cv::Mat mirrored;
      cv::flip(view, mirrored, 1);
      const int x = side < 0 ? 0 : images.wrist.cols - strip;
      mirrored.copyTo(images.wrist(cv::Rect(x, 0, strip, images.wrist.rows)));
    }
  }
  const uint64_t base = SplitMix64(world.seed() ^ SplitMix64(frame_index));
  AddNoise(images.top, options.noise_sigma, SplitMix64(base + 1));
  AddNoise(images.wrist, options.noise_sigma, SplitMix64(base + 2));
  return images;
}

}  // namespace drc::arm::sim
