// Prometheus metrics: a histogram with fixed bounds and a writer of the text exposition
// format 0.0.4 (https://prometheus.io/docs/instrumenting/exposition_formats/). Counters and
// gauges are plain values the caller reads from its own stats (atomics or a snapshot taken
// under its lock) at scrape time, so instrumented code keeps no registry.
#pragma once

#include <atomic>
#include <cstdint>
#include <initializer_list>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace bpmcal::metrics {

// Cumulative histogram of observations (e.g. seconds). Bounds are upper bucket limits in
// increasing order; +Inf is implicit. Observe is thread-safe (a short mutex: it is called
// at most once per commit / dispatch, far from any inner loop).
class Histogram {
 public:
  explicit Histogram(std::vector<double> upper_bounds);

  // Adds one observation. NaN is ignored (counted nowhere).
  void Observe(double value);

  struct Snapshot {
    std::vector<double> upper_bounds;
    std::vector<uint64_t> cumulative;  // per bound, observations <= bound
    uint64_t count = 0;                // all observations (the +Inf bucket)
    double sum = 0;
  };
  Snapshot Read() const;

 private:
  const std::vector<double> bounds_;
  mutable std::mutex mu_;
  std::vector<uint64_t> counts_;  // per bucket (not cumulative), guarded by mu_
  uint64_t count_ = 0;            // guarded by mu_
  double sum_ = 0;                // guarded by mu_
};

// Bounds in seconds from 100 µs to 60 s, roughly ×2.5 apart: wide enough for an fsync on a
// quiet disk (0.2 ms) and a dispatch that waited for a busy cluster (minutes land in +Inf).
std::vector<double> LatencyBoundsSeconds();

using Labels = std::vector<std::pair<std::string, std::string>>;

// Builds one exposition. Each family (name) must be announced once with its samples
// directly after it. Names must match [a-zA-Z_:][a-zA-Z0-9_:]*; label values are escaped.
// Not thread-safe (one writer per scrape).
class TextWriter {
 public:
  // "# HELP" and "# TYPE" lines; type is counter, gauge or histogram.
  void Family(const std::string& name, const std::string& type, const std::string& help);
  void Sample(const std::string& name, double value, const Labels& labels = {});
  // The _bucket/_sum/_count samples of a histogram family already announced.
  void HistogramSamples(const std::string& name, const Histogram::Snapshot& h,
                        const Labels& labels = {});

  // Shorthands: Family + one Sample.
  void Counter(const std::string& name, const std::string& help, double value);
  void Gauge(const std::string& name, const std::string& help, double value);

  const std::string& text() const { return out_; }

 private:
  std::string out_;
};

// A sample value as Prometheus writes it: shortest round-trip decimal, "+Inf", "NaN".
std::string FormatValue(double v);

}  // namespace bpmcal::metrics
