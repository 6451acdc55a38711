// RefinementStage: the level chain's contract (lower levels drained first, vetoes with
// retry/drop, own rejection policy, counters), with fake levels that insert nothing.
#include "sharpmesh/modules/refinement_stage.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/pipeline.hpp"

#include <doctest/doctest.h>

#include <deque>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace sharpmesh;

namespace {

struct Log {
  std::vector<std::string> events;
};

// A level whose elements are numbers; each popped element is "refined" with no points.
class FakeLevel : public RefinementLevel {
 public:
  FakeLevel(std::string name, std::vector<int> initial, Log& log)
      : name_(std::move(name)), initial_(std::move(initial)), log_(log) {}
  std::string_view name() const override { return name_; }
  void initialize(const MeshStore&) override { queue_.assign(initial_.begin(), initial_.end()); }
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore&) override {
    last_ = queue_.front();
    queue_.pop_front();
    log_.events.push_back(name_ + " pops " + std::to_string(last_));
    if (last_ < 0) return std::nullopt;  // a stale element
    return Refinement{};
  }
  Conflict screen(const MeshStore&, const Refinement&) override {
    return screen_ ? screen_(last_) : Conflict::none;
  }
  void defer() override {
    log_.events.push_back(name_ + " defers " + std::to_string(last_));
    queue_.push_back(last_);
  }
  void dropped() override { log_.events.push_back(name_ + " drops " + std::to_string(last_)); }
  Conflict veto(const MeshStore&, const Refinement&) override {
    return veto_ ? veto_(*this) : Conflict::none;
  }
  void inserted(const MeshStore&, const Insertion&) override {}
  void push(int x) { queue_.push_back(x); }

  std::function<Conflict(int)> screen_;
  std::function<Conflict(FakeLevel&)> veto_;

 private:
  std::string name_;
  std::vector<int> initial_;
  Log& log_;
  std::deque<int> queue_;
  int last_ = 0;
};

}  // namespace

TEST_CASE("levels before a level are drained first; stale pops are skipped") {
  Log log;
  auto lo = std::make_unique<FakeLevel>("lo", std::vector<int>{1, -1}, log);
  auto hi = std::make_unique<FakeLevel>("hi", std::vector<int>{10, 11}, log);
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(lo));
  levels.push_back(std::move(hi));
  RefinementStage stage("t", std::move(levels));
  MeshStore store{Plc{}};
  PipelineOptions o;
  const StageReport r = stage.run(store, RunContext("t", o));
  CHECK(log.events == std::vector<std::string>{"lo pops 1", "lo pops -1", "hi pops 10", "hi pops 11"});
  CHECK(r.counter("lo splits") == 1);
  CHECK(r.counter("hi splits") == 2);
  CHECK(r.rejected == 0);
}

TEST_CASE("a retry veto defers the proposer's element until the lower level is drained") {
  Log log;
  auto lo_owned = std::make_unique<FakeLevel>("lo", std::vector<int>{}, log);
  auto hi_owned = std::make_unique<FakeLevel>("hi", std::vector<int>{10, 11}, log);
  FakeLevel* lo = lo_owned.get();
  int vetoes = 0;
  lo->veto_ = [&](FakeLevel& self) {
    if (vetoes++ == 0) {  // first proposal: split a lower element first
      self.push(5);
      return Conflict::retry;
    }
    if (vetoes == 3) return Conflict::drop;  // third proposal: dropped
    return Conflict::none;
  };
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(lo_owned));
  levels.push_back(std::move(hi_owned));
  RefinementStage stage("t", std::move(levels));
  MeshStore store{Plc{}};
  PipelineOptions o;
  const StageReport r = stage.run(store, RunContext("t", o));
  CHECK(log.events == std::vector<std::string>{"hi pops 10", "hi defers 10", "lo pops 5",
                                               "hi pops 11", "hi pops 10", "hi drops 10"});
  CHECK(r.counter("hi retries") == 1);
  CHECK(r.counter("hi rejected") == 1);
  CHECK(r.counter("hi splits") == 1);
  CHECK(r.counter("lo splits") == 1);
  CHECK(r.rejected == 1);
}

TEST_CASE("a level's own rejection policy drops its proposal and counts it") {
  Log log;
  auto only = std::make_unique<FakeLevel>("only", std::vector<int>{1, 2, 3}, log);
  only->screen_ = [](int x) { return x == 2 ? Conflict::drop : Conflict::none; };
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(only));
  RefinementStage stage("t", std::move(levels));
  MeshStore store{Plc{}};
  PipelineOptions o;
  const StageReport r = stage.run(store, RunContext("t", o));
  CHECK(r.rejected == 1);
  CHECK(r.counter("only splits") == 2);
  CHECK(log.events == std::vector<std::string>{"only pops 1", "only pops 2", "only drops 2",
                                               "only pops 3"});
}

TEST_CASE("a retry veto that queues nothing is a logic error, not an endless loop") {
  Log log;
  auto lo = std::make_unique<FakeLevel>("lo", std::vector<int>{}, log);
  lo->veto_ = [](FakeLevel&) { return Conflict::retry; };
  auto hi = std::make_unique<FakeLevel>("hi", std::vector<int>{1}, log);
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(lo));
  levels.push_back(std::move(hi));
  RefinementStage stage("t", std::move(levels));
  MeshStore store{Plc{}};
  PipelineOptions o;
  CHECK_THROWS_AS(stage.run(store, RunContext("t", o)), std::logic_error);
}

TEST_CASE("a RefinementStage needs at least one level") {
  CHECK_THROWS_AS(RefinementStage("t", {}), std::invalid_argument);
}

TEST_CASE("a stage that throws keeps its counters so far: partial_report, and the Pipeline's report") {
  auto make = [](Log& log) {
    auto only = std::make_unique<FakeLevel>("only", std::vector<int>{1, 2, 3, 4}, log);
    only->screen_ = [](int x) {
      if (x == 3) throw MeshingError("stop at 3");  // e.g. the vertex limit
      return x == 2 ? Conflict::drop : Conflict::none;
    };
    std::vector<std::unique_ptr<RefinementLevel>> levels;
    levels.push_back(std::move(only));
    return std::make_unique<RefinementStage>("t", std::move(levels));
  };
  Log log;
  auto stage = make(log);
  CHECK(stage->partial_report().counters.empty());
  MeshStore store{Plc{}};
  PipelineOptions o;
  CHECK_THROWS_AS(stage->run(store, RunContext("t", o)), MeshingError);
  const StageReport partial = stage->partial_report();
  CHECK(partial.counter("only splits") == 1);
  CHECK(partial.counter("only rejected") == 1);
  CHECK(partial.rejected == 1);

  Log log2;
  Pipeline p(Plc{}, o);
  p.add(make(log2));
  CHECK_THROWS_AS(p.run(), MeshingError);
  REQUIRE(p.reports().size() == 1);
  const StageReport& r = p.reports().back();
  CHECK_FALSE(r.completed);
  CHECK(r.error == "stop at 3");
  CHECK(r.counter("only splits") == 1);
  CHECK(r.counter("only rejected") == 1);
}
