#include "operator_console/robomimic_writer.h"

#include <hdf5.h>

#include <algorithm>
#include <nlohmann/json.hpp>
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
  if (!dataset.ok() || H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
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

// The frame of `camera` at position `index` of a step, decoded to RGB in `rgb`.
absl::Status DecodeFrame(const v1::StepRecord& step, int index, const std::string& camera,
                         cv::Mat& rgb) {
  const v1::CameraFrame& frame = step.observation().frames(index);
  if (frame.camera() != camera) {
    return absl::InvalidArgumentError(absl::StrCat("episode ", step.episode_id(), ": step ",
                                                   step.step_index(), " has camera ",
                                                   frame.camera(), " where ", camera, " was"));
  }
  const cv::Mat bytes(1, static_cast<int>(frame.jpeg().size()), CV_8UC1,
                      const_cast<char*>(frame.jpeg().data()));
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("episode ", step.episode_id(), ": step ",
                                                   step.step_index(), " has an unreadable ", camera,
                                                   " frame"));
  }
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return absl::OkStatus();
}

// obs/<camera>_image [n, H, W, 3] written one frame at a time (one chunk per frame, deflate),
// so an episode's frames are never all in memory.
absl::Status WriteCameraImages(hid_t obs, const std::vector<v1::StepRecord>& steps, int index) {
  const std::string camera = steps.front().observation().frames(index).camera();
  cv::Mat rgb;
  DRC_RETURN_IF_ERROR(DecodeFrame(steps.front(), index, camera, rgb));
  const hsize_t n = steps.size(), h = rgb.rows, w = rgb.cols;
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
    if (i > 0) DRC_RETURN_IF_ERROR(DecodeFrame(steps[i], index, camera, rgb));
    if (static_cast<hsize_t>(rgb.rows) != h || static_cast<hsize_t>(rgb.cols) != w) {
      return absl::InvalidArgumentError(absl::StrCat("episode ", steps[i].episode_id(), ": the ",
                                                     camera, " frame size changes at step ", i));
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

RobomimicWriter::RobomimicWriter(int64_t file, int64_t data_group, std::string env_args_json,
                                 bool images)
    : file_(file), data_(data_group), env_args_json_(std::move(env_args_json)), images_(images) {}

RobomimicWriter::~RobomimicWriter() {
  if (data_ >= 0) H5Gclose(data_);
  if (file_ >= 0) H5Fclose(file_);
}

absl::StatusOr<std::unique_ptr<RobomimicWriter>> RobomimicWriter::Create(
    const std::string& path, const std::string& env_args_json, bool images) {
  // HDF5 prints its own error stack to stderr; the caller gets a status instead.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // Each dataset is written once, whole: HDF5's 64 KiB sieve buffer (allocated and zeroed per
  // dataset) buys nothing here.
  H5Pset_sieve_buf_size(access.get(), 0);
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
  if (!nlohmann::json::accept(env_args_json)) {
    H5Gclose(data);
    H5Fclose(file);
    return absl::InvalidArgumentError("env_args is not JSON");
  }
  return std::unique_ptr<RobomimicWriter>(new RobomimicWriter(file, data, env_args_json, images));
}

absl::Status RobomimicWriter::AddEpisode(const v1::EpisodeSummary& episode,
                                         const std::vector<v1::StepRecord>& steps) {
  if (data_ < 0) return absl::FailedPreconditionError("the export file is already closed");
  if (steps.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("episode ", episode.episode_id(), " has no stored steps"));
  }
  const size_t n = steps.size();
  const int features = steps.front().observation().image_features_size();
  if (features > core::kMaxImageFeatures) {
    return absl::InvalidArgumentError(absl::StrCat("episode ", episode.episode_id(), " has ",
                                                   features, " image features per step"));
  }
  if (feature_count_ < 0) feature_count_ = features;
  const int frame_dim = policy::FrameDim(features);

  std::vector<double> actions, policy_actions, offsets, decay, rewards(n, 0.0);
  std::vector<double> positions, quaternions, rotvecs, openings;
  std::vector<float> frames, image_features;
  std::vector<uint8_t> dones(n, 0), pedal(n);
  std::vector<int8_t> segments(n), methods(n);
  std::vector<uint32_t> step_indices(n);
  std::vector<int64_t> stamps(n);
  std::vector<std::string> versions(n);
  actions.reserve(7 * n);
  policy_actions.reserve(7 * n);
  offsets.reserve(6 * n);
  frames.resize(n * frame_dim);
  image_features.reserve(n * features);

  for (size_t i = 0; i < n; ++i) {
    const v1::StepRecord& step = steps[i];
    if (step.episode_id() != episode.episode_id() || step.step_index() != i ||
        step.observation().image_features_size() != features) {
      return absl::InvalidArgumentError(
          absl::StrCat("episode ", episode.episode_id(), ": step ", i,
                       " is missing, out of order or has another feature count (",
                       step.episode_id(), " #", step.step_index(), ")"));
    }
    AppendAction(step.executed_action(), actions);
    AppendAction(step.policy_action(), policy_actions);
    const v1::Offset6& v = step.offset();
    offsets.insert(offsets.end(),
                   {v.dx_m(), v.dy_m(), v.dz_m(), v.rx_rad(), v.ry_rad(), v.rz_rad()});
    decay.push_back(step.decay_factor());
    const core::Observation obs = ToObservation(step.observation());
    policy::ObservationToVector(obs, features, &frames[i * frame_dim]);
    for (int f = 0; f < features; ++f)
      image_features.push_back(step.observation().image_features(f));
    const Eigen::Vector3d& p = obs.gripper_pose.translation_m;
    const Eigen::Quaterniond& q = obs.gripper_pose.rotation;
    const Eigen::Vector3d r = core::LogSO3(q);
    positions.insert(positions.end(), {p.x(), p.y(), p.z()});
    quaternions.insert(quaternions.end(), {q.x(), q.y(), q.z(), q.w()});
    rotvecs.insert(rotvecs.end(), {r.x(), r.y(), r.z()});
    openings.push_back(obs.gripper_opening);
    pedal[i] = step.pedal_held() ? 1 : 0;
    methods[i] = static_cast<int8_t>(step.method());
    segments[i] = static_cast<int8_t>(core::ClassifyStep(
        step.pedal_held(), step.method() == v1::CORRECTION_METHOD_DRC, step.decay_factor()));
    step_indices[i] = step.step_index();
    stamps[i] = step.stamp_ns();
    versions[i] = step.policy_version();

    if (images_ && step.observation().frames_size() != steps.front().observation().frames_size()) {
      return absl::InvalidArgumentError(absl::StrCat("episode ", episode.episode_id(), ": step ", i,
                                                     " has another set of camera frames"));
    }
  }
  double period_s = 0.0;
  if (n >= 2) {
    std::vector<int64_t> intervals;
    for (size_t i = 1; i < n; ++i) intervals.push_back(stamps[i] - stamps[i - 1]);
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    period_s = intervals[intervals.size() / 2] * 1e-9;
    periods_s_.push_back(period_s);
  }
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
      WriteDataset(demo.get(), "actions", f64, {rows, 7}, actions.data()),
      WriteDataset(demo.get(), "rewards", f64, {rows}, rewards.data()),
      WriteDataset(demo.get(), "dones", H5T_NATIVE_UINT8, {rows}, dones.data()),
      WriteDataset(obs.get(), "drc_frame", H5T_NATIVE_FLOAT,
                   {rows, static_cast<hsize_t>(frame_dim)}, frames.data()),
      WriteDataset(obs.get(), "image_features", H5T_NATIVE_FLOAT,
                   {rows, static_cast<hsize_t>(features)}, image_features.data()),
      WriteDataset(obs.get(), "eef_pos", f64, {rows, 3}, positions.data()),
      WriteDataset(obs.get(), "eef_quat", f64, {rows, 4}, quaternions.data()),
      WriteDataset(obs.get(), "eef_rotvec", f64, {rows, 3}, rotvecs.data()),
      WriteDataset(obs.get(), "gripper_opening", f64, {rows, 1}, openings.data()),
      WriteDataset(drc.get(), "policy_action", f64, {rows, 7}, policy_actions.data()),
      WriteDataset(drc.get(), "offset", f64, {rows, 6}, offsets.data()),
      WriteDataset(drc.get(), "decay_factor", f64, {rows}, decay.data()),
      WriteDataset(drc.get(), "segment", H5T_NATIVE_INT8, {rows}, segments.data()),
      WriteDataset(drc.get(), "pedal_held", H5T_NATIVE_UINT8, {rows}, pedal.data()),
      WriteDataset(drc.get(), "method", H5T_NATIVE_INT8, {rows}, methods.data()),
      WriteDataset(drc.get(), "step_index", H5T_NATIVE_UINT32, {rows}, step_indices.data()),
      WriteDataset(drc.get(), "stamp_ns", H5T_NATIVE_INT64, {rows}, stamps.data()),
      WriteStrings(drc.get(), "policy_version", versions),
  };
  const int cameras = images_ ? steps.front().observation().frames_size() : 0;
  for (int c = 0; c < cameras; ++c) written.push_back(WriteCameraImages(obs.get(), steps, c));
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
    nlohmann::json env = nlohmann::json::parse(env_args_json_);
    env["env_kwargs"]["control_period_s"] = period_s;
    status = WriteStringAttribute(data_, "env_args", env.dump());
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
