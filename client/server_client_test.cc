#include "client/server_client.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "client/loopback_test_server.h"
#include "common/sha256.h"
#include "drc/v1/policies.grpc.pb.h"

namespace drc::client {
namespace {

// A Policies service on 127.0.0.1 that streams whatever chunks the test sets.
class ChunkServer final : public v1::Policies::Service {
 public:
  grpc::Status GetPolicyArtifact(grpc::ServerContext*, const v1::GetPolicyArtifactRequest*,
                                 grpc::ServerWriter<v1::ArtifactChunk>* writer) override {
    for (const v1::ArtifactChunk& chunk : chunks) writer->Write(chunk);
    return grpc::Status::OK;
  }
  std::vector<v1::ArtifactChunk> chunks;
};

v1::ArtifactChunk Chunk(uint64_t offset, const std::string& data, const std::string& sha,
                        bool last) {
  v1::ArtifactChunk chunk;
  chunk.set_offset(offset);
  chunk.set_data(data);
  chunk.set_sha256_hex(sha);
  chunk.set_last(last);
  return chunk;
}

class ServerClientArtifactTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.started());
    absl::StatusOr<std::unique_ptr<ServerClient>> client =
        ServerClient::Create(server_.Options("token"));
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = *std::move(client);
  }

  ChunkServer service_;
  LoopbackTestServer server_{&service_};
  std::unique_ptr<ServerClient> client_;
};

TEST_F(ServerClientArtifactTest, AssemblesCheckedChunksAndTellsTheCancelHook) {
  const std::string sha = common::Sha256Hex("weights");
  service_.chunks = {Chunk(0, "wei", sha, false), Chunk(3, "ghts", sha, true)};
  std::vector<bool> contexts;  // true: a context was given, false: the call ended
  StreamControl control{.timeout_s = 10.0, .on_context = [&](grpc::ClientContext* context) {
                          contexts.push_back(context != nullptr);
                        }};
  absl::StatusOr<std::string> bytes = client_->GetPolicyArtifact("v1", control);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(*bytes, "weights");
  EXPECT_EQ(contexts, (std::vector<bool>{true, false}));
}

TEST_F(ServerClientArtifactTest, AGapAMissingLastChunkOrAWrongDigestIsDataLoss) {
  const std::string sha = common::Sha256Hex("weights");
  const std::vector<std::vector<v1::ArtifactChunk>> broken = {
      {Chunk(0, "wei", sha, false), Chunk(4, "hts", sha, true)},    // a gap
      {Chunk(0, "wei", sha, false), Chunk(3, "ghts", sha, false)},  // no last chunk
      {Chunk(0, "weigh", sha, false), Chunk(5, "ts!", sha, true)},  // other bytes
  };
  for (const std::vector<v1::ArtifactChunk>& chunks : broken) {
    service_.chunks = chunks;
    const absl::Status status = client_->GetPolicyArtifact("v1").status();
    EXPECT_TRUE(absl::IsDataLoss(status)) << status;
  }
}

}  // namespace
}  // namespace drc::client
