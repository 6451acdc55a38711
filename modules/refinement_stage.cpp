#include "sharpmesh/modules/refinement_stage.hpp"

#include <stdexcept>

namespace sharpmesh {

RefinementStage::RefinementStage(std::string name,
                                 std::vector<std::unique_ptr<RefinementLevel>> levels)
    : name_(std::move(name)), levels_(std::move(levels)) {
  if (levels_.empty()) throw std::invalid_argument("RefinementStage " + name_ + ": no levels");
  for (const auto& l : levels_)
    if (!l) throw std::invalid_argument("RefinementStage " + name_ + ": null level");
}

StageReport RefinementStage::run(MeshStore& store, const RunContext& context) {
  const std::size_t n = levels_.size();
  struct Counts {
    std::uint64_t splits = 0, rejected = 0, retries = 0;
  };
  std::vector<Counts> counts(n);
  StageReport report;
  partial_ = {};
  // The report's counters: per level, then the levels' own.
  auto add_counters = [&](StageReport& out) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::string ln(levels_[i]->name());
      out.add_counter(ln + " splits", counts[i].splits);
      out.add_counter(ln + " rejected", counts[i].rejected);
      out.add_counter(ln + " retries", counts[i].retries);
    }
    for (const auto& l : levels_) l->report(out);
  };
  try {
    for (auto& l : levels_) l->initialize(store);

    auto total_queue = [&] {
      std::size_t q = 0;
      for (const auto& l : levels_) q += l->queue_size();
      return q;
    };

    for (;;) {
      std::size_t i = 0;
      while (i < n && levels_[i]->queue_size() == 0) ++i;
      if (i == n) break;
      RefinementLevel& level = *levels_[i];
      std::optional<Refinement> r = level.next(store);
      if (!r) continue;  // only stale elements were left in this level's queue

      Conflict c = level.screen(store, *r);
      std::size_t vetoer = i;
      for (std::size_t j = 0; c == Conflict::none && j < i; ++j) {
        c = levels_[j]->veto(store, *r);
        vetoer = j;
      }
      if (c == Conflict::drop) {
        level.dropped();
        ++counts[i].rejected;
        ++report.rejected;
        continue;
      }
      if (c == Conflict::retry) {
        if (vetoer == i)
          throw std::logic_error("RefinementStage " + name_ + ": level " +
                                 std::string(level.name()) +
                                 " screened its own proposal with retry");
        if (levels_[vetoer]->queue_size() == 0)
          throw std::logic_error("RefinementStage " + name_ + ": level " +
                                 std::string(levels_[vetoer]->name()) +
                                 " vetoed with retry but queued nothing");
        level.defer();
        ++counts[i].retries;
        continue;
      }

      for (const PointRequest& p : r->points) {
        const Insertion ins = level.apply(store, p);
        ++report.inserted;
        for (auto& l : levels_) l->inserted(store, ins);
      }
      ++counts[i].splits;
      context.progress(store, total_queue());
    }
  } catch (...) {
    partial_ = report;
    add_counters(partial_);
    throw;
  }
  add_counters(report);
  return report;
}

}  // namespace sharpmesh
