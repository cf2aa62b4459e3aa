#ifndef DRC_PROTO_LIMITS_H_
#define DRC_PROTO_LIMITS_H_

// Message sizes every drc process agrees on: the server refuses what is larger, and the
// senders never make it larger (docs/deployment.md, "Message limits").

#include <cstddef>

namespace drc::limits {

// A camera frame and how many a step or telemetry message carries (server/convert.cc checks).
inline constexpr int kMaxFramesPerStep = 4;
inline constexpr size_t kMaxJpegBytes = 4u << 20;

// The largest message drc-server receives on any method. The largest legitimate one is an arm's
// step with four full-size frames (16 MiB) and its observation; every other message is far
// smaller, and ImportPolicy streams its artifact in kArtifactChunkBytes pieces. gRPC C++ has one
// receive limit per server, so each method's largest message is made to fit under this one.
inline constexpr size_t kMaxServerReceiveBytes = 20u << 20;

// An arm closes a StepBatch before it passes this size (one step larger than this goes alone).
inline constexpr size_t kMaxArmBatchBytes = 8u << 20;

// A policy artifact travels in pieces of this size either way (GetPolicyArtifact, ImportPolicy).
inline constexpr size_t kArtifactChunkBytes = 1u << 20;
// The whole artifact ImportPolicy accepts: the server refuses a stream that declares or sends more
// before it reads the rest.
inline constexpr size_t kMaxImportedArtifactBytes = 512u << 20;

}  // namespace drc::limits

#endif  // DRC_PROTO_LIMITS_H_
