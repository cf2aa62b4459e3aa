#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "client/loopback_test_server.h"
#include "client/server_client.h"
#include "operator_console/commands.h"

namespace drc::console {
namespace {

// An Episodes service that checks what every call carries and serves 250 episodes in pages.
class FakeEpisodes final : public v1::Episodes::Service {
 public:
  grpc::Status ListEpisodes(grpc::ServerContext* context, const v1::ListEpisodesRequest* request,
                            v1::ListEpisodesResponse* response) override {
    if (grpc::Status checked = Check(context); !checked.ok()) return checked;
    last_filter = request->filter();
    const int start =
        request->page().page_token().empty() ? 0 : std::stoi(request->page().page_token());
    const int size = std::min<int>(request->page().page_size(), 100);
    for (int i = start; i < std::min(start + size, kEpisodes); ++i) {
      response->add_episodes()->set_episode_id("e" + std::to_string(i));
    }
    if (start + size < kEpisodes) response->set_next_page_token(std::to_string(start + size));
    return grpc::Status::OK;
  }

  grpc::Status GetEpisode(grpc::ServerContext* context, const v1::GetEpisodeRequest* request,
                          v1::GetEpisodeResponse*) override {
    if (grpc::Status checked = Check(context); !checked.ok()) return checked;
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "no episode " + request->episode_id());
  }

  grpc::Status Check(grpc::ServerContext* context) {
    const auto& metadata = context->client_metadata();
    auto it = metadata.find("authorization");
    if (it == metadata.end() || std::string(it->second.data(), it->second.size()) != "Bearer tok") {
      return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "bad token");
    }
    const auto remaining = context->deadline() - std::chrono::system_clock::now();
    if (remaining > std::chrono::milliseconds(3500) || remaining <= std::chrono::seconds(0)) {
      return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "no 3 s deadline");
    }
    return grpc::Status::OK;
  }

  static constexpr int kEpisodes = 250;
  v1::EpisodeFilter last_filter;
};

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.started()); }

  client::ConnectionOptions Options(const std::string& token) const {
    client::ConnectionOptions options = server_.Options(token);
    options.deadline_s = 3.0;
    return options;
  }

  FakeEpisodes service_;
  client::LoopbackTestServer server_{&service_};
};

TEST_F(ClientTest, FollowsPagesWithTokenAndDeadline) {
  auto client = client::ServerClient::Create(Options("tok"));
  ASSERT_TRUE(client.ok());
  absl::StatusOr<std::vector<v1::EpisodeSummary>> all = (*client)->ListEpisodes({}, 0);
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->size(), 250u);
  EXPECT_EQ(all->back().episode_id(), "e249");
  absl::StatusOr<std::vector<v1::EpisodeSummary>> some = (*client)->ListEpisodes({}, 120);
  ASSERT_TRUE(some.ok());
  EXPECT_EQ(some->size(), 120u);
}

TEST_F(ClientTest, ErrorsKeepTheirCodeAndMessage) {
  auto client = client::ServerClient::Create(Options("wrong"));
  ASSERT_TRUE(client.ok());
  absl::StatusOr<std::vector<v1::EpisodeSummary>> rows = (*client)->ListEpisodes({}, 0);
  EXPECT_EQ(rows.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(client::DescribeError(rows.status()), "UNAUTHENTICATED: bad token");
}

TEST_F(ClientTest, CommandsPrintTheCodeNameAndExitNonZero) {
  std::ostringstream err;
  const int code = RunCommand(
      Options("tok"),
      [](const client::ServerClient& c) {
        std::ostringstream out;
        return RunEpisodesShow(c, "missing", false, false, false, out);
      },
      err);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(err.str(), "error: NOT_FOUND: no episode missing\n");
}

TEST_F(ClientTest, FiltersReachTheServer) {
  auto client = client::ServerClient::Create(Options("tok"));
  ASSERT_TRUE(client.ok());
  EpisodeFilterFlags flags;
  flags.arm = "a3";
  flags.method = "absolute";
  flags.tag = "demo";
  flags.round = 2;
  flags.min_score = 0.5;
  std::ostringstream out;
  ASSERT_TRUE(RunEpisodesList(**client, flags, 5, true, out).ok());
  EXPECT_EQ(service_.last_filter.arm_id(), "a3");
  EXPECT_EQ(service_.last_filter.method(), v1::CORRECTION_METHOD_ABSOLUTE);
  EXPECT_EQ(service_.last_filter.dataset_tag(), v1::DATASET_TAG_DEMO);
  EXPECT_TRUE(service_.last_filter.has_round());
  EXPECT_EQ(service_.last_filter.round(), 2);
  EXPECT_EQ(service_.last_filter.min_score(), 0.5);
  EXPECT_FALSE(service_.last_filter.has_max_score());
  const nlohmann::json json = nlohmann::json::parse(out.str());
  EXPECT_EQ(json.size(), 5u);
}

TEST(ClientFilterTest, RejectsUnknownWordsAndInvertedScores) {
  EpisodeFilterFlags flags;
  flags.method = "sideways";
  EXPECT_EQ(BuildFilter(flags).status().code(), absl::StatusCode::kInvalidArgument);
  flags = EpisodeFilterFlags();
  flags.min_score = 1.0;
  flags.max_score = 0.5;
  EXPECT_FALSE(BuildFilter(flags).ok());
}

TEST(ClientCreateTest, RefusesAnEmptyAddressAndAMissingCa) {
  client::ConnectionOptions options;
  options.server = "";
  EXPECT_FALSE(client::ServerClient::Create(options).ok());
  options.server = "127.0.0.1:1";
  options.tls_ca_file = "/nonexistent/ca.pem";
  EXPECT_EQ(client::ServerClient::Create(options).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace drc::console
