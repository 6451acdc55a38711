// Pipeline runner: stage order, step()/done(), reports, observers, failures, threads.
#include "sharpmesh/modules/pipeline.hpp"

#include "sharpmesh/modules/errors.hpp"

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace sharpmesh;

namespace {

struct Log {
  std::vector<std::string> events;
};

class FakeStage : public Stage {
 public:
  FakeStage(std::string name, Log& log, bool fail = false, int progress_calls = 0)
      : name_(std::move(name)), log_(log), fail_(fail), progress_calls_(progress_calls) {}
  std::string_view name() const override { return name_; }
  StageReport run(MeshStore& store, const RunContext& context) override {
    log_.events.push_back("run " + name_ + " as " + std::string(store.current_stage()) +
                          " threads " + std::to_string(tbb::this_task_arena::max_concurrency()));
    for (int i = 0; i < progress_calls_; ++i) context.progress(store, 7);
    if (fail_) throw MeshingError("fake failure in " + name_);
    StageReport r;
    r.inserted = 3;
    r.rejected = 1;
    r.add_counter("fake", 42);
    return r;
  }

 private:
  std::string name_;
  Log& log_;
  bool fail_;
  int progress_calls_;
};

PipelineOptions quiet() {
  PipelineOptions o;
  o.log_progress = false;
  return o;
}

}  // namespace

TEST_CASE("stages run in order, one per step(), and the runner fills the reports") {
  Log log;
  Pipeline p(Plc{}, quiet());
  p.add(std::make_unique<FakeStage>("a", log)).add(std::make_unique<FakeStage>("b", log));
  CHECK(p.num_stages() == 2);
  CHECK(p.find_stage("b") == 1);
  CHECK(p.find_stage("zzz") == 2);
  CHECK_FALSE(p.done());
  const StageReport& r = p.step();
  CHECK(r.stage == "a");
  CHECK(r.completed);
  CHECK(r.inserted == 3);
  CHECK(r.rejected == 1);
  CHECK(r.counter("fake") == 42);
  CHECK(r.counter("missing") == 0);
  CHECK(r.seconds >= 0);
  CHECK(r.vertices == 0);
  CHECK_FALSE(p.done());
  p.run();
  CHECK(p.done());
  REQUIRE(p.reports().size() == 2);
  CHECK(p.reports()[1].stage == "b");
  REQUIRE(log.events.size() == 2);
  CHECK(log.events[0].rfind("run a as a", 0) == 0);
  CHECK(log.events[1].rfind("run b as b", 0) == 0);
  CHECK_THROWS_AS(p.step(), std::logic_error);
  // The store names the stages in its vertex-record table.
  REQUIRE(p.store().stage_names().size() == 3);
  CHECK(p.store().stage_names()[1] == "a");
}

TEST_CASE("stage names are unique") {
  Log log;
  Pipeline p(Plc{}, quiet());
  p.add(std::make_unique<FakeStage>("a", log));
  CHECK_THROWS_AS(p.add(std::make_unique<FakeStage>("a", log)), std::invalid_argument);
  CHECK_THROWS_AS(p.add(nullptr), std::invalid_argument);
}

TEST_CASE("run_until stops after the named stage") {
  Log log;
  Pipeline p(Plc{}, quiet());
  for (const char* n : {"x", "y", "z"}) p.add(std::make_unique<FakeStage>(n, log));
  p.run_until("y");
  CHECK(p.reports().size() == 2);
  CHECK_FALSE(p.done());
  CHECK_THROWS_AS(p.run_until("x"), std::invalid_argument);
  CHECK_THROWS_AS(p.run_until("nope"), std::invalid_argument);
  p.run_until("z");
  CHECK(p.done());
}

TEST_CASE("snapshot observers see every completed stage, progress observers get samples") {
  Log log;
  PipelineOptions o = quiet();
  o.progress_interval = 0;
  Pipeline p(Plc{}, o);
  p.add(std::make_unique<FakeStage>("a", log, false, 200));
  p.add(std::make_unique<FakeStage>("b", log));
  std::vector<std::string> snaps;
  p.add_snapshot_observer([&](const MeshStore&, const StageReport& r) { snaps.push_back(r.stage); });
  std::vector<ProgressInfo> samples;
  std::vector<std::string> sample_stages;
  p.add_progress_observer([&](const ProgressInfo& i) {
    samples.push_back(i);
    sample_stages.emplace_back(i.stage);
  });
  p.run();
  CHECK(snaps == std::vector<std::string>{"a", "b"});
  // Throttled: the clock is read every 64 calls, so 200 calls give 4 samples.
  REQUIRE(samples.size() == 4);
  CHECK(sample_stages[0] == "a");
  CHECK(samples[0].queue == 7);
}

TEST_CASE("a failing stage leaves an incomplete report, rethrows, and ends the pipeline") {
  Log log;
  Pipeline p(Plc{}, quiet());
  p.add(std::make_unique<FakeStage>("a", log));
  p.add(std::make_unique<FakeStage>("bad", log, true));
  p.add(std::make_unique<FakeStage>("never", log));
  std::vector<std::string> snaps;
  p.add_snapshot_observer([&](const MeshStore&, const StageReport& r) { snaps.push_back(r.stage); });
  CHECK_THROWS_AS(p.run(), MeshingError);
  CHECK(p.done());
  REQUIRE(p.reports().size() == 2);
  CHECK_FALSE(p.reports()[1].completed);
  CHECK(p.reports()[1].error == "fake failure in bad");
  CHECK(snaps == std::vector<std::string>{"a"});
  CHECK(log.events.size() == 2);
}

TEST_CASE("PipelineOptions::threads sets the stage's task arena") {
  Log log;
  PipelineOptions o = quiet();
  o.threads = 1;
  Pipeline p(Plc{}, o);
  p.add(std::make_unique<FakeStage>("a", log));
  p.run();
  REQUIRE(log.events.size() == 1);
  CHECK(log.events[0] == "run a as a threads 1");
}

TEST_CASE("bad options are refused with InputError") {
  PipelineOptions o = quiet();
  o.threads = -1;
  CHECK_THROWS_AS(Pipeline(Plc{}, o), InputError);
  MeshOptions m;
  m.split_parts = 3;
  CHECK_THROWS_AS(validate(m), InputError);
  m.split_parts = 2;
  CHECK_NOTHROW(validate(m));
  m.box_margin = 0;
  CHECK_THROWS_AS(validate(m), InputError);
}
