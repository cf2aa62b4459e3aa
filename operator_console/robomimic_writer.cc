#include "operator_console/robomimic_writer.h"

#include <hdf5.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "core/intervention.h"
#include "core/observation.h"
#include "core/pose.h"
#include "core/status_macros.h"
#include "policy_service/dataset.h"
#include "proto/convert.h"

namespace drc::console {
namespace {

// Image datasets are stored one frame per chunk (a reader takes any step cheaply) with the
// fastest deflate: camera frames are JPEG-decoded already, so stronger levels cost several
// times the time for a few per cent of size.
constexpr int kImageDeflateLevel = 1;

// Closes an HDF5 identifier on scope exit.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

absl::Status Hdf5Error(const std::string& what) {
  return absl::InternalError(absl::StrCat("HDF5: could not ", what));
}

absl::Status WriteStringAttribute(hid_t object, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose);
  const char* text = value.c_str();
  if (!attribute.ok() || H5Awrite(attribute.get(), type.get(), &text) < 0) {
    return Hdf5Error(absl::StrCat("write attribute ", name));
  }
  return absl::OkStatus();
}

template <typename T>
absl::Status WriteScalarAttribute(hid_t object, const char* name, hid_t type, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attribute.ok() || H5Awrite(attribute.get(), type, &value) < 0) {
    return Hdf5Error(absl::StrCat("write attribute ", name));
  }
  return absl::OkStatus();
}

// A dataset of `dims` written from `data` (memory and file type `type`), contiguous.
absl::Status WriteDataset(hid_t group, const std::string& name, hid_t type,
                          const std::vector<hsize_t>& dims, const void* data) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dataset(
      H5Dcreate2(group, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  // HDF5 callocs its type-conversion buffer (1 MiB by default) on every write that converts,
  // such as the variable-length strings; 64 KiB is plenty for an episode's rows.
  Handle transfer(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  H5Pset_buffer(transfer.get(), 64 * 1024, nullptr, nullptr);
  if (!dataset.ok() || H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, transfer.get(), data) < 0) {
    return Hdf5Error(absl::StrCat("write dataset ", name));
  }
  return absl::OkStatus();
}

absl::Status WriteStrings(hid_t group, const std::string& name,
                          const std::vector<std::string>& values) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& value : values) pointers.push_back(value.c_str());
  return WriteDataset(group, name, type.get(), {values.size()}, pointers.data());
}

void AppendAction(const v1::GripperAction& action, std::vector<double>& out) {
  const core::GripperAction a = convert::FromProto(action);
  const Eigen::Vector3d rotation = core::LogSO3(a.pose.rotation);
  for (int k = 0; k < 3; ++k) out.push_back(a.pose.translation_m[k]);
  for (int k = 0; k < 3; ++k) out.push_back(rotation[k]);
  out.push_back(a.gripper_opening);
}

core::Observation ToObservation(const v1::Observation& o) {
  core::Observation obs;
  obs.feature_count = std::min<int>(o.image_features_size(), core::kMaxImageFeatures);
  for (int i = 0; i < obs.feature_count; ++i) obs.image_features[i] = o.image_features(i);
  obs.gripper_pose = convert::FromProto(o.gripper_pose());
  obs.gripper_opening = o.gripper_opening();
  return obs;
}

// A JPEG frame decoded to RGB in `rgb`; INVALID_ARGUMENT naming the step when unreadable.
absl::Status DecodeFrame(const std::string& jpeg, const std::string& where, cv::Mat& rgb) {
  const cv::Mat bytes(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<char*>(jpeg.data()));
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) return absl::InvalidArgumentError(absl::StrCat(where, " is unreadable"));
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return absl::OkStatus();
}

// obs/<camera>_image [n, H, W, 3] written one frame at a time (one chunk per frame, deflate),
// so at most one decoded frame is in memory.
absl::Status WriteCameraImages(hid_t obs, const std::string& episode_id, const std::string& camera,
                               const std::vector<std::string>& jpegs) {
  auto where = [&](size_t i) {
    return absl::StrCat("episode ", episode_id, ": the ", camera, " frame of step ", i);
  };
  cv::Mat rgb;
  DRC_RETURN_IF_ERROR(DecodeFrame(jpegs.front(), where(0), rgb));
  const hsize_t n = jpegs.size(), h = rgb.rows, w = rgb.cols;
  const hsize_t dims[4] = {n, h, w, 3};
  const hsize_t one[4] = {1, h, w, 3};
  Handle space(H5Screate_simple(4, dims, nullptr), H5Sclose);
  Handle memory(H5Screate_simple(4, one, nullptr), H5Sclose);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(properties.get(), 4, one);
  H5Pset_deflate(properties.get(), kImageDeflateLevel);
  const std::string name = camera + "_image";
  Handle dataset(H5Dcreate2(obs, name.c_str(), H5T_NATIVE_UINT8, space.get(), H5P_DEFAULT,
                            properties.get(), H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.ok()) return Hdf5Error("create dataset " + name);
  for (hsize_t i = 0; i < n; ++i) {
    if (i > 0) DRC_RETURN_IF_ERROR(DecodeFrame(jpegs[i], where(i), rgb));
    if (static_cast<hsize_t>(rgb.rows) != h || static_cast<hsize_t>(rgb.cols) != w) {
      return absl::InvalidArgumentError(absl::StrCat(where(i), " has another size"));
    }
    const hsize_t start[4] = {i, 0, 0, 0};
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, one, nullptr);
    if (H5Dwrite(dataset.get(), H5T_NATIVE_UINT8, memory.get(), space.get(), H5P_DEFAULT,
                 rgb.data) < 0) {
      return Hdf5Error("write a frame of " + name);
    }
  }
  return absl::OkStatus();
}

}  // namespace

RobomimicWriter::RobomimicWriter(int64_t file, int64_t data_group, nlohmann::json env_args,
                                 bool images)
    : file_(file), data_(data_group), env_args_(std::move(env_args)), images_(images) {}

RobomimicWriter::~RobomimicWriter() {
  if (data_ >= 0) H5Gclose(data_);
  if (file_ >= 0) H5Fclose(file_);
}

absl::StatusOr<std::unique_ptr<RobomimicWriter>> RobomimicWriter::Create(const std::string& path,
                                                                         nlohmann::json env_args,
                                                                         bool images) {
  // HDF5 prints its own error stack to stderr; the caller gets a status instead.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // Each dataset is written once, whole: HDF5's 64 KiB sieve buffer (allocated and zeroed per
  // dataset) buys nothing here.
  H5Pset_sieve_buf_size(access.get(), 0);
  // The HDF5 1.8 file format (any h5py since 2.0 reads it): its groups index their links, so
  // adding the thousandth demo costs what the first did.
  H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_V18);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get());
  if (file < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot create ", path, " (does its directory exist and is it writable?)"));
  }
  const hid_t data = H5Gcreate2(file, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (data < 0) {
    H5Fclose(file);
    return Hdf5Error("create group data");
  }
  if (!env_args.is_object()) {
    H5Gclose(data);
    H5Fclose(file);
    return absl::InvalidArgumentError("env_args must be a JSON object");
  }
  return std::unique_ptr<RobomimicWriter>(
      new RobomimicWriter(file, data, std::move(env_args), images));
}

// One episode's arrays, filled step by step.
struct RobomimicWriter::Columns {
  v1::EpisodeSummary episode;
  int features = -1;
  int frame_dim = 0;
  std::vector<double> actions, policy_actions, offsets, decay;
  std::vector<double> positions, quaternions, rotvecs, openings;
  std::vector<float> frames, image_features;
  std::vector<uint8_t> pedal, policy_action_missing;
  std::vector<int8_t> segments, methods;
  std::vector<uint32_t> step_indices;
  std::vector<int64_t> stamps;
  std::vector<std::string> versions;
  // With images: each camera's name and JPEG frames, in the order of the first step.
  std::vector<std::string> cameras;
  std::vector<std::vector<std::string>> jpegs;

  size_t size() const { return stamps.size(); }
};

absl::Status RobomimicWriter::BeginEpisode(const v1::EpisodeSummary& episode) {
  if (data_ < 0) return absl::FailedPreconditionError("the export file is already closed");
  if (episode_) return absl::FailedPreconditionError("the previous episode was not ended");
  episode_ = std::make_unique<Columns>();
  episode_->episode = episode;
  return absl::OkStatus();
}

absl::Status RobomimicWriter::AddStep(const v1::StepRecord& step) {
  if (!episode_) return absl::FailedPreconditionError("no episode was begun");
  Columns& c = *episode_;
  const size_t i = c.size();
  const v1::Observation& o = step.observation();
  if (i == 0) {
    if (o.image_features_size() > core::kMaxImageFeatures) {
      return absl::InvalidArgumentError(absl::StrCat("episode ", c.episode.episode_id(), " has ",
                                                     o.image_features_size(),
                                                     " image features per step"));
    }
    c.features = o.image_features_size();
    c.frame_dim = policy::FrameDim(c.features);
    if (images_) {
      for (const v1::CameraFrame& frame : o.frames()) c.cameras.push_back(frame.camera());
      c.jpegs.resize(c.cameras.size());
    }
  }
  if (step.episode_id() != c.episode.episode_id() || step.step_index() != i ||
      o.image_features_size() != c.features) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode ", c.episode.episode_id(), ": step ", i,
                     " is missing, out of order or has another feature count (", step.episode_id(),
                     " #", step.step_index(), ")"));
  }
  AppendAction(step.executed_action(), c.actions);
  AppendAction(step.policy_action(), c.policy_actions);
  const v1::Offset6& v = step.offset();
  c.offsets.insert(c.offsets.end(),
                   {v.dx_m(), v.dy_m(), v.dz_m(), v.rx_rad(), v.ry_rad(), v.rz_rad()});
  c.decay.push_back(step.decay_factor());
  const core::Observation obs = ToObservation(o);
  c.frames.resize(c.frames.size() + c.frame_dim);
  policy::ObservationToVector(obs, c.features, &c.frames[i * c.frame_dim]);
  c.image_features.insert(c.image_features.end(), o.image_features().begin(),
                          o.image_features().end());
  const Eigen::Vector3d& p = obs.gripper_pose.translation_m;
  const Eigen::Quaterniond& q = obs.gripper_pose.rotation;
  const Eigen::Vector3d r = core::LogSO3(q);
  c.positions.insert(c.positions.end(), {p.x(), p.y(), p.z()});
  c.quaternions.insert(c.quaternions.end(), {q.x(), q.y(), q.z(), q.w()});
  c.rotvecs.insert(c.rotvecs.end(), {r.x(), r.y(), r.z()});
  c.openings.push_back(obs.gripper_opening);
  c.pedal.push_back(step.pedal_held() ? 1 : 0);
  c.policy_action_missing.push_back(step.policy_action_missing() ? 1 : 0);
  c.methods.push_back(static_cast<int8_t>(step.method()));
  c.segments.push_back(static_cast<int8_t>(core::ClassifyStep(
      step.pedal_held(), step.method() == v1::CORRECTION_METHOD_DRC, step.decay_factor())));
  c.step_indices.push_back(step.step_index());
  c.stamps.push_back(step.stamp_ns());
  c.versions.push_back(step.policy_version());
  if (images_) {
    if (static_cast<size_t>(o.frames_size()) != c.cameras.size()) {
      return absl::InvalidArgumentError(absl::StrCat("episode ", c.episode.episode_id(), ": step ",
                                                     i, " has another set of camera frames"));
    }
    for (int k = 0; k < o.frames_size(); ++k) {
      if (o.frames(k).camera() != c.cameras[k]) {
        return absl::InvalidArgumentError(
            absl::StrCat("episode ", c.episode.episode_id(), ": step ", i, " has camera ",
                         o.frames(k).camera(), " where ", c.cameras[k], " was"));
      }
      c.jpegs[k].push_back(o.frames(k).jpeg());
    }
  }
  return absl::OkStatus();
}

absl::Status RobomimicWriter::EndEpisode() {
  if (!episode_) return absl::FailedPreconditionError("no episode was begun");
  const std::unique_ptr<Columns> columns = std::move(episode_);
  Columns& c = *columns;
  const v1::EpisodeSummary& episode = c.episode;
  const size_t n = c.size();
  if (n == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode ", episode.episode_id(), " has no stored steps"));
  }
  if (feature_count_ < 0) feature_count_ = c.features;
  double period_s = 0.0;
  if (n >= 2) {
    std::vector<int64_t> intervals;
    for (size_t i = 1; i < n; ++i) intervals.push_back(c.stamps[i] - c.stamps[i - 1]);
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    period_s = intervals[intervals.size() / 2] * 1e-9;
    periods_s_.push_back(period_s);
  }
  std::vector<double> rewards(n, 0.0);
  std::vector<uint8_t> dones(n, 0);
  rewards.back() = episode.ended() ? episode.outcome_score() : 0.0;
  dones.back() = 1;

  const std::string name = absl::StrCat("demo_", episodes_);
  Handle demo(H5Gcreate2(data_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!demo.ok()) return Hdf5Error("create group " + name);
  Handle obs(H5Gcreate2(demo.get(), "obs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  Handle drc(H5Gcreate2(demo.get(), "drc", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!obs.ok() || !drc.ok()) return Hdf5Error("create the groups of " + name);
  const hsize_t rows = n;
  const hid_t f64 = H5T_NATIVE_DOUBLE;
  std::vector<absl::Status> written = {
      WriteDataset(demo.get(), "actions", f64, {rows, 7}, c.actions.data()),
      WriteDataset(demo.get(), "rewards", f64, {rows}, rewards.data()),
      WriteDataset(demo.get(), "dones", H5T_NATIVE_UINT8, {rows}, dones.data()),
      WriteDataset(obs.get(), "drc_frame", H5T_NATIVE_FLOAT,
                   {rows, static_cast<hsize_t>(c.frame_dim)}, c.frames.data()),
      WriteDataset(obs.get(), "image_features", H5T_NATIVE_FLOAT,
                   {rows, static_cast<hsize_t>(c.features)}, c.image_features.data()),
      WriteDataset(obs.get(), "eef_pos", f64, {rows, 3}, c.positions.data()),
      WriteDataset(obs.get(), "eef_quat", f64, {rows, 4}, c.quaternions.data()),
      WriteDataset(obs.get(), "eef_rotvec", f64, {rows, 3}, c.rotvecs.data()),
      WriteDataset(obs.get(), "gripper_opening", f64, {rows, 1}, c.openings.data()),
      WriteDataset(drc.get(), "policy_action", f64, {rows, 7}, c.policy_actions.data()),
      WriteDataset(drc.get(), "offset", f64, {rows, 6}, c.offsets.data()),
      WriteDataset(drc.get(), "decay_factor", f64, {rows}, c.decay.data()),
      WriteDataset(drc.get(), "segment", H5T_NATIVE_INT8, {rows}, c.segments.data()),
      WriteDataset(drc.get(), "pedal_held", H5T_NATIVE_UINT8, {rows}, c.pedal.data()),
      WriteDataset(drc.get(), "policy_action_missing", H5T_NATIVE_UINT8, {rows},
                   c.policy_action_missing.data()),
      WriteDataset(drc.get(), "method", H5T_NATIVE_INT8, {rows}, c.methods.data()),
      WriteDataset(drc.get(), "step_index", H5T_NATIVE_UINT32, {rows}, c.step_indices.data()),
      WriteDataset(drc.get(), "stamp_ns", H5T_NATIVE_INT64, {rows}, c.stamps.data()),
      WriteStrings(drc.get(), "policy_version", c.versions),
  };
  for (size_t k = 0; k < c.cameras.size(); ++k) {
    written.push_back(WriteCameraImages(obs.get(), episode.episode_id(), c.cameras[k], c.jpegs[k]));
  }
  const hid_t d = demo.get();
  written.insert(
      written.end(),
      {WriteScalarAttribute<int64_t>(d, "num_samples", H5T_NATIVE_INT64, static_cast<int64_t>(n)),
       WriteScalarAttribute<double>(d, "control_period_s", f64, period_s),
       WriteStringAttribute(d, "episode_id", episode.episode_id()),
       WriteStringAttribute(d, "arm_id", episode.arm_id()),
       WriteStringAttribute(d, "task", episode.task()),
       WriteStringAttribute(d, "object", episode.object()),
       WriteStringAttribute(d, "method", v1::CorrectionMethod_Name(episode.method())),
       WriteStringAttribute(d, "dataset_tag", v1::DatasetTag_Name(episode.dataset_tag())),
       WriteStringAttribute(d, "policy_version", episode.policy_version()),
       WriteStringAttribute(d, "label", episode.label()),
       WriteStringAttribute(d, "outcome", episode.outcome()),
       WriteStringAttribute(d, "operator_outcome", episode.operator_outcome()),
       WriteStringAttribute(d, "failure", episode.failure()),
       WriteScalarAttribute<double>(d, "score", f64, episode.score()),
       WriteScalarAttribute<double>(d, "outcome_score", f64, episode.outcome_score()),
       WriteScalarAttribute<double>(d, "decay_rate", f64, episode.decay_rate()),
       WriteScalarAttribute<int32_t>(d, "round", H5T_NATIVE_INT32, episode.round()),
       WriteScalarAttribute<uint64_t>(d, "scene_seed", H5T_NATIVE_UINT64, episode.seed()),
       WriteScalarAttribute<int64_t>(d, "start_ns", H5T_NATIVE_INT64, episode.start_ns()),
       WriteScalarAttribute<int64_t>(d, "end_ns", H5T_NATIVE_INT64, episode.end_ns())});
  for (const absl::Status& status : written) {
    if (!status.ok()) return status;
  }
  ++episodes_;
  steps_ += static_cast<int64_t>(n);
  return absl::OkStatus();
}

absl::Status RobomimicWriter::Finish() {
  if (data_ < 0) return absl::FailedPreconditionError("the export file is already closed");
  absl::Status status = WriteScalarAttribute<int64_t>(data_, "total", H5T_NATIVE_INT64, steps_);
  if (status.ok()) {
    status = WriteScalarAttribute<int32_t>(data_, "drc_format", H5T_NATIVE_INT32, 1);
  }
  double period_s = 0.0;
  if (!periods_s_.empty()) {
    std::nth_element(periods_s_.begin(), periods_s_.begin() + periods_s_.size() / 2,
                     periods_s_.end());
    period_s = periods_s_[periods_s_.size() / 2];
  }
  if (status.ok()) {
    status = WriteScalarAttribute<double>(data_, "control_period_s", H5T_NATIVE_DOUBLE, period_s);
  }
  if (status.ok()) {
    env_args_["env_kwargs"]["control_period_s"] = period_s;
    status = WriteStringAttribute(data_, "env_args", env_args_.dump());
  }
  if (status.ok()) {
    status = WriteScalarAttribute<int32_t>(data_, "image_feature_count", H5T_NATIVE_INT32,
                                           std::max(feature_count_, 0));
  }
  H5Gclose(data_);
  data_ = -1;
  if (H5Fclose(file_) < 0 && status.ok()) status = Hdf5Error("close the file");
  file_ = -1;
  return status;
}

}  // namespace drc::console
