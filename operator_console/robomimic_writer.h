#ifndef DRC_OPERATOR_CONSOLE_ROBOMIMIC_WRITER_H_
#define DRC_OPERATOR_CONSOLE_ROBOMIMIC_WRITER_H_

// Writes recorded episodes to an HDF5 file in the layout robomimic reads (docs/export.md):
//
//   data                      attrs: total (steps), env_args (JSON, with the control period),
//                             control_period_s, image_feature_count, drc_format (1)
//   data/demo_N               attrs: num_samples, control_period_s, episode_id, task, method,
//                             outcome, ...
//     actions      [n, 7]     float64  executed action a'_t: position m, rotation vector rad,
//                                      gripper opening 0..1 (what drc's trainer learns)
//     rewards      [n]        float64  0, the episode's outcome score on the last step
//     dones        [n]        uint8    1 on the last step
//     obs/drc_frame       [n, F + 7] float32  the policy's input frame, in drc's order
//     obs/image_features  [n, F]     float32
//     obs/eef_pos         [n, 3]     float64  measured gripper position, m
//     obs/eef_quat        [n, 4]     float64  measured orientation, x y z w
//     obs/eef_rotvec      [n, 3]     float64  the same as a rotation vector, rad
//     obs/gripper_opening [n, 1]     float64
//     obs/<camera>_image  [n, H, W, 3] uint8 RGB, when written with images (a chunk per
//                                   frame, gzip level 1)
//     drc/policy_action   [n, 7]     float64  the policy's a_t (same layout as actions)
//     drc/offset          [n, 6]     float64  the offset v applied: translation m, rotation rad
//     drc/decay_factor    [n]        float64
//     drc/segment         [n]        int8     drc.v1.StepSegment (1 autonomous ... 4 takeover)
//     drc/pedal_held      [n]        uint8
//     drc/policy_action_missing [n]  uint8    1: no policy drove the step (policy_action
//                                   then repeats the executed action)
//     drc/method          [n]        int8     drc.v1.CorrectionMethod
//     drc/step_index      [n]        uint32
//     drc/stamp_ns        [n]        int64
//     drc/policy_version  [n]        UTF-8 strings
//
// Memory: one episode's arrays (and JPEG frames) at a time, and one decoded camera frame.
// Thread-safety: none; one writer per file, one thread.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "drc/v1/arm_link.pb.h"
#include "drc/v1/episodes.pb.h"

namespace drc::console {

class RobomimicWriter {
 public:
  // Creates (truncates) `path`. `env_args` (a JSON object) is stored as
  // data.attrs["env_args"] at Finish, with env_kwargs.control_period_s added: the median over
  // the episodes of each one's median step interval.
  // INVALID_ARGUMENT naming the path when it cannot be created (e.g. a missing directory).
  static absl::StatusOr<std::unique_ptr<RobomimicWriter>> Create(const std::string& path,
                                                                 nlohmann::json env_args,
                                                                 bool images);
  ~RobomimicWriter();
  RobomimicWriter(const RobomimicWriter&) = delete;
  RobomimicWriter& operator=(const RobomimicWriter&) = delete;

  // One episode at a time, its steps in order: BeginEpisode, AddStep for each, then EndEpisode
  // writes it as the next demo_N. Only the episode's arrays (and, with images, its JPEG
  // frames) are kept until then. INVALID_ARGUMENT for a step of another episode, out of order,
  // with another feature count or set of cameras, an unreadable frame, or an episode without
  // steps; FAILED_PRECONDITION out of this order; INTERNAL on an HDF5 failure.
  absl::Status BeginEpisode(const v1::EpisodeSummary& episode);
  absl::Status AddStep(const v1::StepRecord& step);
  absl::Status EndEpisode();

  // Writes the totals and closes the file. The writer is unusable afterwards.
  absl::Status Finish();

  int64_t episodes() const { return episodes_; }
  int64_t steps() const { return steps_; }

 private:
  RobomimicWriter(int64_t file, int64_t data_group, nlohmann::json env_args, bool images);

  // HDF5 identifiers (hid_t), kept as int64_t so this header needs no HDF5.
  int64_t file_ = -1;
  int64_t data_ = -1;
  nlohmann::json env_args_;
  bool images_ = false;
  // Median step interval of each episode written, seconds.
  std::vector<double> periods_s_;
  int64_t episodes_ = 0;
  int64_t steps_ = 0;
  int feature_count_ = -1;
  struct Columns;
  std::unique_ptr<Columns> episode_;
};

}  // namespace drc::console

#endif  // DRC_OPERATOR_CONSOLE_ROBOMIMIC_WRITER_H_
